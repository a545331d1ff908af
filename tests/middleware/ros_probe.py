"""Runs under a Python with a real ROS 2 Jazzy rclpy: reports what the ROS graph shows.

Usage: python ros_probe.py NODE_FQN TOPIC [TIMEOUT_S]
Waits until NODE_FQN is in the graph (what `ros2 node list` reads from ros_discovery_info)
and TOPIC has a publisher, then prints one JSON line: the node list, and per publisher of
TOPIC its node, type and type hash (what `ros2 topic info -v` shows).
"""

from __future__ import annotations

import json
import sys
import time

import rclpy


def main(argv: list[str]) -> int:
    node_fqn, topic = argv[0], argv[1]
    timeout = float(argv[2]) if len(argv) > 2 else 20.0
    rclpy.init()
    node = rclpy.create_node('ros_probe')
    deadline = time.monotonic() + timeout
    nodes: list[str] = []
    publishers: list[dict[str, str]] = []
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
        nodes = sorted(('' if ns == '/' else ns) + '/' + name
                       for name, ns in node.get_node_names_and_namespaces())
        publishers = [
            {'node': ('' if info.node_namespace == '/' else info.node_namespace) + '/'
             + info.node_name, 'type': info.topic_type, 'type_hash': str(info.topic_type_hash)}
            for info in node.get_publishers_info_by_topic(topic)]
        if node_fqn in nodes and publishers:
            break
    print(json.dumps({'nodes': nodes, 'publishers': publishers,
                      'rmw': rclpy.utilities.get_rmw_implementation_identifier()}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
