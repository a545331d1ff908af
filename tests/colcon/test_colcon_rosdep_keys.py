"""Every dependency in our package.xml files resolves for `rosdep install` on Jazzy.

A dependency is one of our own packages, a rosdep key of rosdistro's rosdep/*.yaml, or a ROS
package released for Jazzy; the last two come from tests/colcon/rosdep_keys.yaml, vendored from
ros/rosdistro with its commit. An unknown key makes `rosdep install` in docker/Dockerfile fail
("Cannot locate rosdep definition"), which only a ROS machine would otherwise show.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

REPO_ROOT = Path(__file__).resolve().parents[2]
KEYS = yaml.safe_load((Path(__file__).with_name('rosdep_keys.yaml')).read_text(encoding='utf-8'))
DEPENDENCY_TAGS = ('depend', 'build_depend', 'build_export_depend', 'buildtool_depend',
                   'buildtool_export_depend', 'exec_depend', 'test_depend', 'doc_depend')
MANIFESTS = sorted(REPO_ROOT.glob('*/package.xml'))
OURS = {ET.parse(path).getroot().findtext('name') for path in MANIFESTS}


def dependencies(manifest: Path) -> list[tuple[str, str]]:
    """(tag, key) of every dependency element of a package.xml."""
    root = ET.parse(manifest).getroot()
    return [(tag, (element.text or '').strip()) for tag in DEPENDENCY_TAGS
            for element in root.iter(tag)]


def test_manifests_are_format_3_and_named_as_their_folder() -> None:
    assert len(MANIFESTS) == 7
    for manifest in MANIFESTS:
        root = ET.parse(manifest).getroot()
        assert root.get('format') == '3', manifest
        assert root.findtext('name') == manifest.parent.name


def test_vendored_list_names_its_source() -> None:
    assert KEYS['source']['repository'] == 'ros/rosdistro'
    assert len(KEYS['source']['commit']) == 40
    for key, origin in KEYS['system_keys'].items():
        assert origin['file'].startswith('rosdep/') and origin['file'].endswith('.yaml'), key
        assert origin['ubuntu'].split()[0] in ('apt', 'pip'), key


@pytest.mark.parametrize('manifest', MANIFESTS, ids=lambda path: path.parent.name)
def test_every_dependency_is_ours_or_a_known_rosdep_key(manifest: Path) -> None:
    known = OURS | set(KEYS['system_keys']) | set(KEYS['jazzy_packages'])
    found = dependencies(manifest)
    assert found, f'{manifest} declares no dependencies'
    unknown = [f'<{tag}>{key}</{tag}>' for tag, key in found if key not in known]
    assert not unknown, (
        f'{manifest.relative_to(REPO_ROOT)}: {unknown} resolve to no rosdep key; look the key '
        'up in rosdistro rosdep/python.yaml, base.yaml or jazzy/distribution.yaml and add it '
        'to tests/colcon/rosdep_keys.yaml')

