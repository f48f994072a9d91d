from glob import glob

from setuptools import find_packages, setup

package_name = 'perception_node'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hallucinated Humans maintainers',
    maintainer_email='maintainers@hallucinated-humans.org',
    description='Segments RGB-D point clouds into surface segments and computes the Cornell segment features (thesis Sec. 2.1).',
    license='BSD-3-Clause',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'perception_node = perception_node.node:main',
        ],
    },
)
