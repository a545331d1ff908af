"""ament_python package boomstab_bringup."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_bringup'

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
    maintainer='boomstab developers',
    maintainer_email='boomstab@example.com',
    description='Bringup, recording, replay, reports and the boomstab command line',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'boomstab = boomstab_bringup.cli:main',
            'bringup = boomstab_bringup.bringup:main',
            'replay = boomstab_bringup.replay:main',
            'recorder_node = boomstab_bringup.recorder_node:main',
            'rig_driver = boomstab_bringup.rig_driver:main',
        ],
    },
)
