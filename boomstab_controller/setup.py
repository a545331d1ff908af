"""ament_python package boomstab_controller."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_controller'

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
    description='Fuzzy gain-scheduled PD controller for boom stabilisation (seed Sec. 5)',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller_node = boomstab_controller.controller_node:main',
        ],
    },
)
