"""docker/: what of the ROS 2 Jazzy image can be checked without Docker or ROS.

The image's steps, and where each is exercised here:
- COPY of the build context into /ws/src/boomstab: the `clone` fixture copies the repository
  with the same ignore list, and the colcon tests build that workspace;
- rosdep install of the package.xml dependencies: test_colcon_rosdep_keys.py;
- pip install of docker/requirements-pip.txt: pinned to what the test suite runs with (below),
  and together with the rosdep keys and ROS base covering every third-party import;
- colcon build: the `workspace_build` fixture runs the Dockerfile's own colcon line;
- the entry point and compose.yaml: the executables and parameter files they name exist in the
  installed layout, and the entry point's shell is valid.
Only a ROS 2 machine shows the rest (rosidl for boomstab_msgs, rclpy, the image build itself).
"""

from __future__ import annotations

import argparse
import ast
import importlib.metadata
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import yaml

from boomstab_bringup import bringup

REPO_ROOT = Path(__file__).resolve().parents[2]
DOCKER = REPO_ROOT / 'docker'
OUR_PACKAGES = sorted(path.parent.name for path in REPO_ROOT.glob('boomstab_*/package.xml'))
# Where the image gets each third-party module our packages import.
ROSDEP = 'rosdep'  # a key in a package.xml: apt on the image
PIP = 'pip'  # docker/requirements-pip.txt
ROS_BASE = 'ros-base'  # part of ros:jazzy-ros-base itself
MODULE_SOURCES: dict[str, tuple[str, str]] = {
    'numpy': (ROSDEP, 'python3-numpy'),
    'scipy': (ROSDEP, 'python3-scipy'),
    'yaml': (ROSDEP, 'python3-yaml'),
    'matplotlib': (ROSDEP, 'python3-matplotlib'),
    'numba': (PIP, 'numba'),
    'rosbags': (PIP, 'rosbags'),
    'mcap': (PIP, 'mcap'),  # single .mcap files with LZ4 chunks (recording/bagread.py)
    'cyclonedds': (PIP, 'cyclonedds'),
    'distributed': (PIP, 'distributed'),  # boomstab sweep --scheduler (lab/sweep.py)
    'cma': (PIP, 'cma'),  # boomstab tune's CMA-ES (boomstab_lab/search.py)
    'rclpy': (ROS_BASE, 'rclpy'),
    'rcl_interfaces': (ROS_BASE, 'rcl_interfaces'),
    'ament_index_python': (ROS_BASE, 'ament_index_python'),
    'builtin_interfaces': (ROS_BASE, 'builtin_interfaces'),
    'std_msgs': (ROS_BASE, 'std_msgs'),
    'sensor_msgs': (ROS_BASE, 'sensor_msgs'),
    'rosgraph_msgs': (ROS_BASE, 'rosgraph_msgs'),
    'diagnostic_msgs': (ROS_BASE, 'diagnostic_msgs'),
    'rmw_dds_common': (ROS_BASE, 'rmw_dds_common'),
}


def pins(path: Path) -> dict[str, str]:
    """{normalised name: version} of a requirements file's `name==version` lines."""
    found = {}
    for raw in path.read_text(encoding='utf-8').splitlines():
        requirement = raw.split('#', 1)[0].strip()
        if requirement:
            name, _, version = requirement.partition('==')
            found[re.sub(r'[-_.]+', '-', name).lower()] = version
    return found


def third_party_imports(package: str) -> set[str]:
    """Top-level modules imported by a package's code, without stdlib and our own."""
    modules: set[str] = set()
    for source in (REPO_ROOT / package / package).rglob('*.py'):
        for node in ast.walk(ast.parse(source.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                modules.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules.add(node.module.split('.')[0])
    return {m for m in modules - set(sys.stdlib_module_names) if m not in OUR_PACKAGES}


def declared_keys() -> set[str]:
    """Every dependency key of our package.xml files (what `rosdep install` installs)."""
    return {(element.text or '').strip()
            for manifest in REPO_ROOT.glob('*/package.xml')
            for element in ET.parse(manifest).getroot() if element.tag.endswith('depend')}


def test_image_is_jazzy_ros_base_with_the_workspace_at_ws_src(dockerfile: Any) -> None:
    instructions = dockerfile.instructions
    assert instructions[0] == ('FROM', 'ros:jazzy-ros-base')
    assert ('WORKDIR', '/ws') in instructions
    assert ('COPY', '. /ws/src/boomstab') in instructions
    for ignored in ('.git', '.venv', 'build', 'install', 'log'):
        assert ignored in dockerfile.ignored


def test_rosdep_installs_every_package_xml_dependency(dockerfile: Any) -> None:
    (install,) = (words for words in dockerfile.commands('rosdep') if words[1] == 'install')
    assert install[2:4] == ['--from-paths', 'src']  # every package.xml of the workspace
    assert '--ignore-src' in install  # our own packages are built, not looked up as keys
    assert '-y' in install
    assert ['rosdep', 'update', '--rosdistro', '$ROS_DISTRO'] in dockerfile.commands('rosdep')


def test_pip_list_is_what_the_test_suite_runs_with(dockerfile: Any) -> None:
    (pip,) = dockerfile.commands('python3')
    assert pip[1:5] == ['-m', 'pip', 'install', '-r']
    listed = pins(REPO_ROOT / Path(pip[5]).relative_to('src/boomstab'))  # run in /ws
    suite = pins(REPO_ROOT / 'requirements.txt')
    assert listed
    for name, version in listed.items():
        assert suite.get(name) == version, f'{name}: {version} here, {suite.get(name)} in tests'
        assert importlib.metadata.version(name) == version


def test_every_imported_module_has_a_source_in_the_image() -> None:
    pip_names = set(pins(DOCKER / 'requirements-pip.txt'))
    keys = declared_keys()
    for package in OUR_PACKAGES:
        for module in sorted(third_party_imports(package)):
            assert module in MODULE_SOURCES, (
                f'{package} imports {module}: give it a rosdep key in package.xml or a pin in '
                'docker/requirements-pip.txt, and add it to MODULE_SOURCES')
            source, name = MODULE_SOURCES[module]
            if source == ROSDEP:
                assert name in keys, f'{package} imports {module}: no package.xml has {name}'
            elif source == PIP:
                assert name in pip_names, f'{package} imports {module}: {name} not pip-installed'


def test_colcon_build_line_builds_everything(dockerfile: Any, workspace_build: Any) -> None:
    (build,) = (words for words in dockerfile.commands('colcon') if words[1] == 'build')
    assert not any(word.startswith('--packages-') for word in build)  # msgs included there
    assert workspace_build.result.returncode == 0, workspace_build.result.stderr[-3000:]


def test_entrypoint_sources_ros_and_the_workspace(dockerfile: Any, workspace_build: Any) -> None:
    entrypoint = DOCKER / 'entrypoint.sh'
    assert ('ENTRYPOINT', '["/ws/src/boomstab/docker/entrypoint.sh"]') in dockerfile.instructions
    assert entrypoint.stat().st_mode & 0o111
    subprocess.run(['bash', '-n', str(entrypoint)], check=True)
    text = entrypoint.read_text(encoding='utf-8')
    assert 'source "/opt/ros/${ROS_DISTRO:-jazzy}/setup.bash"' in text
    assert 'source /ws/install/setup.bash' in text
    assert text.rstrip().endswith('exec "$@"')
    # colcon writes the setup script the entry point sources (setup.bash needs colcon-bash,
    # which the ROS image has; colcon-core's setup.sh is its POSIX twin)
    assert (workspace_build.install / 'setup.sh').is_file()


def ros2_run_targets(command: list[str]) -> tuple[str, str]:
    """(package, executable) of a `ros2 run PKG EXE ...` command."""
    assert command[:2] == ['ros2', 'run'], command
    return command[2], command[3]


def test_compose_runs_the_three_nodes_on_one_domain(workspace_build: Any) -> None:
    compose = yaml.safe_load((DOCKER / 'compose.yaml').read_text(encoding='utf-8'))
    services = compose['services']
    assert set(services) == {'plant', 'estimator', 'controller'}
    expected = {'plant': ('boomstab_sim', 'plant_node'),
                'estimator': ('boomstab_estimator', 'estimator_node'),
                'controller': ('boomstab_controller', 'controller_node')}
    domains = {service['environment']['ROS_DOMAIN_ID'] for service in services.values()}
    assert len(domains) == 1
    for name, service in services.items():
        assert service['image'] == 'boomstab:jazzy'
        assert service['build'] == {'context': '..', 'dockerfile': 'docker/Dockerfile'}
        package, executable = ros2_run_targets(service['command'])
        assert (package, executable) == expected[name]
        install = workspace_build.install
        assert (install / package / 'lib' / package / executable).is_file()
        command = service['command']
        assert command[command.index('-r') + 1] == '__ns:=/boom'
        params = Path(command[command.index('--params-file') + 1])
        installed = install / params.relative_to('/ws/install')
        assert installed.is_file(), f'{name}: {params} is not installed by colcon build'
        # The file must apply to the node in /boom as rcl matches keys (a bare key would not).
        keys = set(yaml.safe_load(installed.read_text(encoding='utf-8')))
        assert keys & {f'/**/{executable}', f'/boom/{executable}', '/**'}, keys


def test_default_command_runs_the_bringup_on_rclpy(dockerfile: Any, workspace_build: Any) -> None:
    (cmd,) = (args for keyword, args in dockerfile.instructions if keyword == 'CMD')
    command = yaml.safe_load(cmd)  # the JSON form
    package, executable = ros2_run_targets(command)
    assert (package, executable) == ('boomstab_bringup', 'bringup')
    assert (workspace_build.install / package / 'lib' / package / executable).is_file()
    # the bringup's own command line accepts the arguments and runs the nodes on rclpy
    parser = argparse.ArgumentParser()
    bringup.add_arguments(parser)
    options = bringup.options_from_args(parser.parse_args(command[4:]))
    assert options.backend == 'rclpy'
    assert options.out == Path('/out')
