"""The real ROS 2 environment the rclpy tests run the nodes in (``make ros-venv``).

``$BOOMSTAB_ROS_PYTHON`` (a Python with ROS 2 Jazzy rclpy from the PyPI wheels) and
``$BOOMSTAB_ROS_MSGS_PREFIX`` (the CMake install prefix of boomstab_msgs built by rosidl for it),
as ``make`` sets them once ``.venv-ros`` is built. Where they are missing the rclpy tests skip
with the reason (``$BOOMSTAB_ROS_UNAVAILABLE``, set by ``make`` when the venv could not be
built, says why); under ``CI=true`` they fail instead: CI must run them.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ci_env import in_ci  # type: ignore[import-not-found]

__all__ = ['MSGS_PREFIX', 'ROS_PYTHON', 'in_ci', 'missing_reason', 'require_ros', 'ros_site']

ROS_PYTHON = os.environ.get('BOOMSTAB_ROS_PYTHON', '')
MSGS_PREFIX = os.environ.get('BOOMSTAB_ROS_MSGS_PREFIX', '')


@functools.cache
def ros_site() -> tuple[str, ...]:
    """site-packages of ``$BOOMSTAB_ROS_PYTHON`` when it imports rclpy and boomstab_msgs and
    is this Python's version (the cores' compiled packages must fit both); else ()."""
    if not ROS_PYTHON or not MSGS_PREFIX:
        return ()
    env = {**os.environ, 'AMENT_PREFIX_PATH': MSGS_PREFIX, 'PYTHONPATH': os.pathsep.join(
        str(p) for p in Path(MSGS_PREFIX).glob('lib/python3*/site-packages')),
        'LD_LIBRARY_PATH': os.pathsep.join(filter(None, [
            f'{MSGS_PREFIX}/lib', os.environ.get('LD_LIBRARY_PATH', '')]))}
    try:
        result = subprocess.run(
            [ROS_PYTHON, '-c', 'import rclpy, boomstab_msgs.msg, sys, site; '
                               'print(sys.version_info[:2]); '
                               'print("\\n".join(site.getsitepackages()))'],
            check=False, capture_output=True, text=True, timeout=120, env=env)
    except (OSError, subprocess.TimeoutExpired):
        return ()
    if result.returncode != 0:
        return ()
    version, *sites = result.stdout.splitlines()
    return tuple(sites) if version == str(sys.version_info[:2]) else ()


@functools.cache
def missing_reason() -> str:
    """Why the rclpy tests cannot run here ('' when they can)."""
    if ros_site():
        return ''
    why = os.environ.get('BOOMSTAB_ROS_UNAVAILABLE', '').strip()
    if not ROS_PYTHON or not MSGS_PREFIX:
        return ('no ROS 2 environment: BOOMSTAB_ROS_PYTHON / BOOMSTAB_ROS_MSGS_PREFIX unset '
                f'({why or "run the tests with make test, which builds .venv-ros"})')
    return (f'{ROS_PYTHON} does not import rclpy and boomstab_msgs (or is not Python '
            f'{sys.version_info[0]}.{sys.version_info[1]}); rebuild with make ros-venv')


@pytest.fixture
def require_ros() -> None:
    """Skip with the reason where ROS 2 is missing; under CI=true fail instead."""
    reason = missing_reason()
    if reason:
        if in_ci():
            pytest.fail(f'CI=true and the rclpy tests cannot run: {reason}', pytrace=False)
        pytest.skip(reason)
