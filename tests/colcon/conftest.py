"""Fixtures for the colcon tests: the colcon of this venv, and one workspace build per session.

colcon-core alone knows neither package.xml nor `list`/`--packages-*`: the tests need
colcon-ros (ament_cmake / ament_python identification and build tasks, pulls catkin_pkg,
colcon-cmake, colcon-python-setup-py, colcon-recursive-crawl), colcon-package-information
(`colcon list`) and colcon-package-selection (`--packages-skip/-ignore/-select`). Where they are
missing the tests skip and say which.

The workspace is a copy of this repository at <tmp>/ws/src/boomstab (a user's clone), so the
build never writes into the checkout. boomstab_msgs (ament_cmake + rosidl) cannot build without
ROS 2, so the build here leaves it out with `--packages-ignore`: `--packages-skip` would make
colcon-ros demand boomstab_msgs' install (share/boomstab_msgs/package.sh) for its dependents.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
COLCON = Path(sys.executable).with_name('colcon')
EXTENSIONS = {
    'colcon_ros': 'colcon-ros==0.5.0',
    'colcon_package_information': 'colcon-package-information==0.4.1',
    'colcon_package_selection': 'colcon-package-selection==0.2.10',
}
# What a user's clone holds: everything but the venv, git data and build products.
NOT_IN_A_CLONE = shutil.ignore_patterns(
    '.git', '.venv', 'build', 'install', 'log', 'out', '__pycache__', '*.egg-info',
    '.mypy_cache', '.ruff_cache', '.pytest_cache', '.hypothesis',
)
BUILD_COMMAND = ['build', '--packages-ignore', 'boomstab_msgs', '--event-handlers',
                 'console_direct-']


def colcon_or_skip() -> Path:
    """This venv's colcon with the extensions the tests need, or skip saying what is missing."""
    missing = [pin for module, pin in EXTENSIONS.items()
               if importlib.util.find_spec(module) is None]
    if not COLCON.is_file():
        missing.insert(0, 'colcon-core==0.21.3')
    if missing:
        pytest.skip(f'pip install {" ".join(missing)}')
    return COLCON


@pytest.fixture(scope='session')
def colcon() -> Path:
    """Path of the colcon executable."""
    return colcon_or_skip()


def run_colcon(colcon: Path, args: list[str], *, cwd: Path,
               log_base: str | Path = os.devnull) -> subprocess.CompletedProcess[str]:
    """Run colcon (logs to `log_base`, never into the checkout) and return the result."""
    return subprocess.run(
        [str(colcon), '--log-base', str(log_base), *args], cwd=cwd, capture_output=True,
        text=True, timeout=300, check=False, stdin=subprocess.DEVNULL,
    )


@pytest.fixture(scope='session')
def clone(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """<tmp>/ws/src/boomstab: this checkout as a user's clone in a workspace's src/."""
    workspace = tmp_path_factory.mktemp('ws')
    target = workspace / 'src' / 'boomstab'
    shutil.copytree(REPO_ROOT, target, ignore=NOT_IN_A_CLONE, symlinks=True)
    return target


@dataclass(frozen=True, kw_only=True)
class WorkspaceBuild:
    """A finished `colcon build` of the clone's workspace."""

    workspace: Path
    install: Path
    result: subprocess.CompletedProcess[str]


@pytest.fixture(scope='session')
def workspace_build(colcon: Path, clone: Path) -> WorkspaceBuild:
    """`colcon build --packages-ignore boomstab_msgs` in the clone's workspace (once)."""
    workspace = clone.parents[1]
    result = run_colcon(colcon, BUILD_COMMAND, cwd=workspace, log_base=workspace / 'log')
    return WorkspaceBuild(workspace=workspace, install=workspace / 'install', result=result)


def installed_env(install: Path) -> dict[str, str]:
    """The environment `source install/setup.sh` gives Python packages (no shell needed)."""
    prefixes = sorted(p for p in install.iterdir() if (p / 'share').is_dir())
    site = [str(p) for prefix in prefixes for p in (prefix / 'lib').glob('python3*/site-packages')]
    env = {**os.environ, 'PYTHONUNBUFFERED': '1'}
    env['PYTHONPATH'] = os.pathsep.join([*site, env.get('PYTHONPATH', '')]).rstrip(os.pathsep)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(str(p) for p in prefixes)
    return env


@pytest.fixture(scope='session')
def colcon_runner(colcon: Path) -> Any:
    """run_colcon bound to this venv's colcon."""
    return lambda args, *, cwd, log_base=os.devnull: run_colcon(
        colcon, args, cwd=cwd, log_base=log_base)


@pytest.fixture(scope='session')
def install_env(workspace_build: WorkspaceBuild) -> dict[str, str]:
    """installed_env of the session's workspace build (fails if the build failed)."""
    assert workspace_build.result.returncode == 0, (
        workspace_build.result.stdout[-3000:] + workspace_build.result.stderr[-3000:])
    return installed_env(workspace_build.install)
