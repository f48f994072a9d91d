from glob import glob

from setuptools import find_packages, setup

package_name = 'placing_node'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/models', glob('models/*.npz')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hallucinated Humans maintainers',
    maintainer_email='maintainers@hallucinated-humans.org',
    description='Learning to place: stability features, SVMs and the multi-object placing ILP (thesis Ch. 7).',
    license='BSD-3-Clause',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'placing_node = placing_node.node:main',
        ],
    },
)
