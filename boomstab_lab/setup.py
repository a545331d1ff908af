"""ament_python package boomstab_lab."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'boomstab_lab'
# The research subcommands of ``boomstab`` (boomstab_bringup.cli finds them by this group).
commands = ['calibrate', 'compare', 'demo', 'estimator_study', 'poles', 'ranges', 'sim', 'sweep',
            'tune']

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
    description='The in-process lab: closed-loop runs, tuning, comparison, poles, sweeps, studies',
    license='Apache-2.0',
    entry_points={
        'boomstab.commands': [f'{name} = boomstab_lab.commands.{name}' for name in commands],
    },
)
