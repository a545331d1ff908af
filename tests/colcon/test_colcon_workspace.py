"""colcon finds, builds and installs the packages as a ROS 2 workspace would.

`colcon list` at the repository root, and in a workspace that holds the repository as
src/boomstab, must find exactly our six packages with their build types (a package at the root
would hide them). `colcon build` of the Python packages must install every console script where
`ros2 run <pkg> <executable>` looks (lib/<pkg>/, set by setup.cfg), package.xml and the ament
index marker, and the installed programs must run from the install space.
"""

from __future__ import annotations

import configparser
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGES = {
    'boomstab_msgs': 'ros.ament_cmake',
    'boomstab_middleware': 'ros.ament_python',
    'boomstab_sim': 'ros.ament_python',
    'boomstab_estimator': 'ros.ament_python',
    'boomstab_controller': 'ros.ament_python',
    'boomstab_bringup': 'ros.ament_python',
    'boomstab_lab': 'ros.ament_python',
}
PYTHON_PACKAGES = sorted(name for name, kind in PACKAGES.items() if kind == 'ros.ament_python')
# The executables the issues name (`ros2 run <pkg> <executable>`).
NODE_EXECUTABLES = {
    'boomstab_sim': {'plant_node'},
    'boomstab_estimator': {'estimator_node'},
    'boomstab_controller': {'controller_node'},
    'boomstab_bringup': {'boomstab', 'bringup', 'replay'},
}


def listed(output: str) -> dict[str, tuple[str, str]]:
    """`colcon list` lines 'name<TAB>path<TAB>(type)' as {name: (path, type)}."""
    packages = {}
    for line in output.splitlines():
        name, path, kind = line.split('\t')
        packages[name] = (path, kind.strip('()'))
    return packages


def test_colcon_list_at_repository_root(colcon_runner: Any) -> None:
    result = colcon_runner(['list'], cwd=REPO_ROOT)
    assert result.returncode == 0, result.stderr
    assert listed(result.stdout) == {name: (name, kind) for name, kind in PACKAGES.items()}


def test_colcon_list_in_a_workspace(colcon_runner: Any, clone: Path) -> None:
    workspace = clone.parents[1]
    result = colcon_runner(['list'], cwd=workspace)
    assert result.returncode == 0, result.stderr
    assert listed(result.stdout) == {
        name: (f'src/boomstab/{name}', kind) for name, kind in PACKAGES.items()}
    # dependency order: messages and middleware before the nodes, bringup, then the lab last
    order = colcon_runner(['list', '--topological-order', '--names-only'], cwd=workspace)
    names = order.stdout.split()
    assert names.index('boomstab_middleware') < names.index('boomstab_sim')
    assert names.index('boomstab_msgs') < names.index('boomstab_controller')
    assert names[-2:] == ['boomstab_bringup', 'boomstab_lab']


def test_setup_cfg_puts_scripts_where_ros2_run_looks() -> None:
    for package in PYTHON_PACKAGES:
        config = configparser.ConfigParser(interpolation=None)
        config.read(REPO_ROOT / package / 'setup.cfg')
        assert config['develop']['script_dir'] == f'$base/lib/{package}'
        assert config['install']['install_scripts'] == f'$base/lib/{package}'


def test_colcon_build_installs_every_executable(workspace_build: Any, clone: Path) -> None:
    # compared with the clone that was built (the checkout may change meanwhile)
    result = workspace_build.result
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    install = workspace_build.install
    for package in PYTHON_PACKAGES:
        prefix = install / package
        # ros2 pkg list / ros2 run find packages through AMENT_PREFIX_PATH's resource index
        marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
        assert marker.read_bytes() == (clone / package / 'resource' / package).read_bytes()
        assert (prefix / 'share' / package / 'package.xml').read_bytes() == (
            clone / package / 'package.xml').read_bytes()
        for config in (clone / package / 'config').glob('*.yaml'):
            assert (prefix / 'share' / package / 'config' / config.name).is_file()
        # every console script of the package, from its installed entry points
        entry_points = configparser.ConfigParser(interpolation=None)
        entry_points.read(next(prefix.glob('lib/python3*/site-packages/*.egg-info/'
                                           'entry_points.txt'), os.devnull))
        scripts = set(entry_points['console_scripts']) if entry_points.has_section(
            'console_scripts') else set()
        assert NODE_EXECUTABLES.get(package, set()) <= scripts
        for script in scripts:
            executable = prefix / 'lib' / package / script
            assert executable.is_file(), executable
            assert os.access(executable, os.X_OK), executable
    assert not (install / 'boomstab_msgs').exists()  # ignored: needs rosidl (ROS 2 only)


def test_installed_cli_runs_from_the_install_space(workspace_build: Any, installed: Any) -> None:
    install = workspace_build.install
    boomstab = install / 'boomstab_bringup' / 'lib' / 'boomstab_bringup' / 'boomstab'
    # one command's help (the CLI discovers the command modules in the installed package)
    result = subprocess.run(installed([str(boomstab), 'reindex', '--help']),
                            capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 0, result.stderr
    assert 'usage: boomstab reindex' in result.stdout
    # a lab command, found through boomstab_lab's installed boomstab.commands entry point
    result = subprocess.run(installed([str(boomstab), 'sim', '--help']),
                            capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 0, result.stderr
    assert 'usage: boomstab sim' in result.stdout
    where = subprocess.run(
        installed([sys.executable, '-c',
                   'import boomstab_bringup, boomstab_middleware; '
                   'print(boomstab_bringup.__file__); print(boomstab_middleware.__file__)']),
        capture_output=True, text=True, timeout=60, check=False)
    assert where.returncode == 0, where.stderr
    for module_file in where.stdout.split():
        assert Path(module_file).is_relative_to(install), module_file

