from glob import glob

from setuptools import find_packages, setup

package_name = 'sim_bridge'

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
    description='PyBullet world: procedural rooms, a simulated Kinect with ground truth, and simulated arms (stands in for the robot).',
    license='BSD-3-Clause',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'sim_bridge = sim_bridge.node:main',
            'sim_bridge_export = sim_bridge.dataset_export:main',
        ],
    },
)
