"""ament_python package boomstab_estimator."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_estimator'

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
    description='Chamber pressure, position and x_error from work-port pressures (seed Sec. 4)',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'estimator_node = boomstab_estimator.estimator_node:main',
        ],
    },
)
