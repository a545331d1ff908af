"""ament_python package boomstab_middleware."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_middleware'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        # boomstab_msgs' definitions, read at run time by the DDS backend (found here when
        # boomstab_msgs itself is not built, e.g. colcon build --packages-skip boomstab_msgs)
        ('share/' + package_name + '/boomstab_msgs/msg',
         sorted(glob('../boomstab_msgs/msg/*.msg'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='boomstab developers',
    maintainer_email='boomstab@example.com',
    description='Middleware seam: rclpy, or ROS-free Cyclone DDS on the Jazzy wire format',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
