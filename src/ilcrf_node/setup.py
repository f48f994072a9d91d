from glob import glob

from setuptools import find_packages, setup

package_name = 'ilcrf_node'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    # the six UTKinect pose types and the default model (pickle-free .npz)
    package_data={package_name: ['data/*.npz']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hallucinated Humans maintainers',
    maintainer_email='maintainers@hallucinated-humans.org',
    description='Infinite Latent CRF: hallucinated humans, object affordances, scene labelling and arrangement (thesis Ch. 3-5).',
    license='BSD-3-Clause',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'ilcrf_node = ilcrf_node.node:main',
            'ilcrf_arrangement_eval = ilcrf_node.evaluation.arrangement:main',
        ],
    },
)
