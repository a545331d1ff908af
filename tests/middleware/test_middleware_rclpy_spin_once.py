"""RclpyNode.spin_once on the node's own executor: callbacks run, one executor is kept.

Runs in the ROS 2 environment (``make ros-venv``; skipped with the reason elsewhere, a failure
under ``CI=true``, tests/middleware/ros_env.py).
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

MIDDLEWARE_SRC = Path(__file__).resolve().parents[2] / 'boomstab_middleware'
pytestmark = pytest.mark.usefixtures('require_ros')

SCRIPT = """
import json, rclpy
from std_msgs.msg import Int32
from boomstab_middleware.rclpy_backend import create_node
from boomstab_middleware.qos import DEFAULT_QOS
node = create_node([], 'spin_once_probe')
got = []
pub = node.create_publisher(Int32, 'probe', DEFAULT_QOS)
node.create_subscription(Int32, 'probe', lambda msg: got.append(msg.data), DEFAULT_QOS)
def publish_and_spin(value, spin):
    pub.publish(Int32(data=value))
    for _ in range(200):
        spin()
        if value in got:
            return True
    return False
executors = set()
first = publish_and_spin(1, lambda: node.spin_once(0.01))
executors.add(id(node.executor))
second = publish_and_spin(2, lambda: node.spin_once(0.01))
executors.add(id(node.executor))
# rclpy's own spin_once takes the node to the global executor; ours takes it back
global_spin = publish_and_spin(3, lambda: rclpy.spin_once(node, timeout_sec=0.01))
again = publish_and_spin(4, lambda: node.spin_once(0.01))
executors.add(id(node.executor))
print(json.dumps({'received': [first, second, global_spin, again], 'got': got,
                  'executors': len(executors), 'own': node.executor is node._own_executor}))
node.destroy_node()
rclpy.shutdown()
"""


def test_spin_once_runs_callbacks_on_one_executor_kept_by_the_node(domain_id: int) -> None:
    python = os.environ['BOOMSTAB_ROS_PYTHON']
    prefix = os.environ['BOOMSTAB_ROS_MSGS_PREFIX']
    env = {k: v for k, v in os.environ.items() if k != 'BOOMSTAB_MIDDLEWARE'}
    sites = [str(p) for p in Path(prefix).glob('lib/python3*/site-packages')]
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(MIDDLEWARE_SRC), *sites]),
               LD_LIBRARY_PATH=os.pathsep.join(filter(None, [f'{prefix}/lib',
                                                             env.get('LD_LIBRARY_PATH', '')])))
    done = subprocess.run([python, '-c', SCRIPT], env=env, capture_output=True, text=True,
                          timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result['received'] == [True, True, True, True]
    assert result['got'] == [1, 2, 3, 4]
    assert result['executors'] == 1
    assert result['own'] is True
