"""Fixtures for the colcon tests: the colcon of this venv, and one workspace build per session.

colcon-core alone knows neither package.xml nor `list`/`--packages-*`: the tests need
colcon-ros (ament_cmake / ament_python identification and build tasks, pulls catkin_pkg,
colcon-cmake, colcon-python-setup-py, colcon-recursive-crawl), colcon-package-information
(`colcon list`) and colcon-package-selection (`--packages-skip/-ignore/-select`). Where they are
missing the tests skip and say which.

The workspace is a copy of this repository at <tmp>/ws/src/boomstab (a user's clone), so the
build never writes into the checkout. The build runs docker/Dockerfile's colcon line; as
boomstab_msgs (ament_cmake + rosidl) cannot build without ROS 2, it adds
`--packages-ignore boomstab_msgs` (`--packages-skip` would make colcon-ros demand boomstab_msgs'
install, share/boomstab_msgs/package.sh, for its dependents).
"""

from __future__ import annotations

import importlib.util
import os
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
COLCON = Path(sys.executable).with_name('colcon')
EXTENSIONS = {
    'colcon_ros': 'colcon-ros==0.5.0',
    'colcon_package_information': 'colcon-package-information==0.4.1',
    'colcon_package_selection': 'colcon-package-selection==0.2.10',
}
DOCKERFILE = REPO_ROOT / 'docker' / 'Dockerfile'
DOCKERIGNORE = REPO_ROOT / 'docker' / 'Dockerfile.dockerignore'
# What the build here adds to the Dockerfile's colcon line: no rosidl without ROS 2.
WITHOUT_ROS = ['--packages-ignore', 'boomstab_msgs']


def dockerfile_instructions(path: Path = DOCKERFILE) -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) of a Dockerfile, continuation lines joined, comments dropped."""
    instructions: list[tuple[str, str]] = []
    pending = ''
    for raw in path.read_text(encoding='utf-8').splitlines():
        line = raw.strip()
        if not line or line.startswith('#'):
            continue
        pending = f'{pending} {line[:-1].strip()}' if line.endswith('\\') else f'{pending} {line}'
        if not line.endswith('\\'):
            keyword, _, arguments = pending.strip().partition(' ')
            instructions.append((keyword.upper(), ' '.join(arguments.split())))
            pending = ''
    return instructions


def dockerfile_commands(program: str) -> list[list[str]]:
    """The `program ...` commands of the Dockerfile's RUN lines, split into words."""
    commands = []
    for keyword, arguments in dockerfile_instructions():
        if keyword != 'RUN':
            continue
        for command in arguments.split('&&'):
            words = shlex.split(command)
            if words and words[0] == program:
                commands.append(words)
    return commands


def dockerignore_patterns(path: Path = DOCKERIGNORE) -> list[str]:
    """The name patterns the image's build context leaves out ('**/build' -> 'build')."""
    lines = (line.strip() for line in path.read_text(encoding='utf-8').splitlines())
    return [line.removeprefix('**/') for line in lines if line and not line.startswith('#')]


@pytest.fixture(scope='session')
def dockerfile() -> Any:
    """docker/Dockerfile: `.instructions` and `.commands(program)`."""
    return SimpleNamespace(instructions=dockerfile_instructions(), commands=dockerfile_commands,
                           ignored=dockerignore_patterns())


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
    """<tmp>/ws/src/boomstab: this checkout as the image's build context copies it.

    What docker/Dockerfile.dockerignore leaves out is left out here too (the venv, git data,
    build products), so the clone is what `COPY . /ws/src/boomstab` puts into the image.
    """
    workspace = tmp_path_factory.mktemp('ws')
    target = workspace / 'src' / 'boomstab'
    shutil.copytree(REPO_ROOT, target, symlinks=True,
                    ignore=shutil.ignore_patterns(*dockerignore_patterns()))
    return target


@dataclass(frozen=True, kw_only=True)
class WorkspaceBuild:
    """A finished `colcon build` of the clone's workspace."""

    workspace: Path
    install: Path
    result: subprocess.CompletedProcess[str]


@pytest.fixture(scope='session')
def workspace_build(colcon: Path, clone: Path) -> WorkspaceBuild:
    """The Dockerfile's `colcon build`, plus WITHOUT_ROS, in the clone's workspace (once)."""
    workspace = clone.parents[1]
    (build,) = (words for words in dockerfile_commands('colcon') if words[1] == 'build')
    result = run_colcon(colcon, [*build[1:], *WITHOUT_ROS], cwd=workspace,
                        log_base=workspace / 'log')
    return WorkspaceBuild(workspace=workspace, install=workspace / 'install', result=result)


def in_install_space(install: Path, command: list[str]) -> list[str]:
    """`command` run after `. install/setup.sh` (colcon's own environment script)."""
    return ['sh', '-c', '. "$0/setup.sh" && exec "$@"', str(install), *command]


@pytest.fixture(scope='session')
def colcon_runner(colcon: Path) -> Any:
    """run_colcon bound to this venv's colcon."""
    return lambda args, *, cwd, log_base=os.devnull: run_colcon(
        colcon, args, cwd=cwd, log_base=log_base)


@pytest.fixture(scope='session')
def installed(workspace_build: WorkspaceBuild) -> Any:
    """in_install_space for the session's workspace build (fails if the build failed)."""
    assert workspace_build.result.returncode == 0, (
        workspace_build.result.stdout[-3000:] + workspace_build.result.stderr[-3000:])
    # The install space holds its own copy of the sources, so numba's cache beside them starts
    # empty: compile the kernels there once, as a bringup does before it starts its nodes, so
    # that a node started by a test does not compile them inside its start-up.
    warm = subprocess.run(
        in_install_space(workspace_build.install, [
            sys.executable, '-c',
            'from boomstab_bringup.kernels import warm_kernels; warm_kernels()']),
        capture_output=True, text=True, timeout=900, check=False)
    assert warm.returncode == 0, warm.stdout[-3000:] + warm.stderr[-3000:]
    return lambda command: in_install_space(workspace_build.install, command)
