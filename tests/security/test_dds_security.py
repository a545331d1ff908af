"""DDS Security: what the middleware builds used here offer (checked, not assumed).

DDS Security (authentication, access control with governance and permissions that let only
the controller publish valve/command) needs the security plugins in the DDS build. Checked:

- the PyPI ``cyclonedds`` wheel (the DDS backend): its ``libddsc`` rejects a ``<Security>``
  configuration element as unknown (built without ENABLE_SECURITY) and it ships no
  ``dds_security_*`` plugin library;
- the ROS venv's Fast DDS (``libfastrtps`` from the ``ros-jazzy-rclpy[fastrtps]`` wheels), when
  present: none of the builtin plugin names (``builtin.PKI-DH``, ``builtin.Access-Permissions``,
  ``builtin.AES-GCM-GMAC``) are in the library.

These tests fail as soon as a build with security appears, so that the secured-valve test can be
written against it; until then the valve's protection is the plant's one-writer rule
(tests/security/test_rogue_publisher.py) and localhost-only discovery.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from ci_env import cannot_run_here  # type: ignore[import-not-found]

SECURITY_CONFIG = (
    '<CycloneDDS><Domain id="any"><Security><Authentication>'
    '<Library path="dds_security_auth" initFunction="init_authentication" '
    'finalizeFunction="finalize_authentication"/>'
    '<IdentityCA>file:ca.pem</IdentityCA><IdentityCertificate>file:id.pem'
    '</IdentityCertificate><PrivateKey>file:key.pem</PrivateKey></Authentication>'
    '</Security></Domain></CycloneDDS>')
PLUGIN_NAMES = (b'builtin.PKI-DH', b'builtin.Access-Permissions', b'builtin.AES-GCM-GMAC')


def test_pypi_cyclonedds_is_built_without_dds_security() -> None:
    import cyclonedds  # noqa: PLC0415

    libs = Path(cyclonedds.__file__).resolve().parent.parent / 'cyclonedds.libs'
    assert not [p.name for p in libs.glob('*') if 'security' in p.name]
    code = ('from cyclonedds.domain import DomainParticipant\n'
            'try:\n    DomainParticipant(0)\nexcept Exception as exc:\n'
            '    print(type(exc).__name__)\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60, check=False,
                            env={**os.environ, 'CYCLONEDDS_URI': SECURITY_CONFIG})
    assert 'Security: unknown element' in result.stderr
    assert 'DDSException' in result.stdout


def test_ros_venv_fast_dds_has_no_security_plugins() -> None:
    repo = Path(__file__).resolve().parents[2]
    candidates = sorted((repo / '.venv-ros' / 'lib').glob('libfastrtps.so.*'))
    prefix = os.environ.get('BOOMSTAB_ROS_PYTHON')
    if prefix:
        candidates += sorted(Path(prefix).absolute().parents[1].glob('lib/libfastrtps.so.*'))
    if not candidates:
        cannot_run_here('no ROS venv with Fast DDS here (make ros-venv builds one)')
    data = candidates[0].read_bytes()
    assert not [name for name in PLUGIN_NAMES if name in data]
