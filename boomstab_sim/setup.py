"""ament_python package boomstab_sim."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/scenarios', glob('config/scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='boomstab developers',
    maintainer_email='boomstab@example.com',
    description='Hydraulic excavator boom plant and the paper scenario (Jose et al. 2025)',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant_node = boomstab_sim.plant_node:main',
            'fault_injector_node = boomstab_sim.fault_injector_node:main',
        ],
    },
)
