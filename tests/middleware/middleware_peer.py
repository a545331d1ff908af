"""A small node program the middleware tests start as separate processes.

Usage: python middleware_peer.py ROLE [role options] [--ros-args ...]

Roles (all written against the seam only, as the boomstab nodes are):
  talker    publish --count FluidPressure samples on 'pressure' (fluid_pressure = 1000 * k,
            stamp = k ms) after --subscribers readers matched and --settle s more, then
            linger --linger s;
            with --period it streams at that period instead of waiting for readers.
  listener  print one JSON line per sample received on 'pressure'; exit after --count.
  relay     republish every 'pressure' sample on 'relayed' with fluid_pressure + 1.
  echo      answer every ValveCommand on 'ping' with the same command on 'pong'.
  params    declare a few parameters and print their values as one JSON line.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from boomstab_middleware import (
    DEFAULT_QOS,
    backend_name,
    message_type,
    run_node,
    set_stamp,
    stamp_to_nanoseconds,
    wait_for_subscribers,
)

FluidPressure = message_type('sensor_msgs/msg/FluidPressure')


def emit(record: dict[str, Any]) -> None:
    print(json.dumps(record), flush=True)


class Talker:
    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        self.node = node
        self.options = options
        self.pub = node.create_publisher(FluidPressure, 'pressure', DEFAULT_QOS)

    def run(self) -> int:
        if self.options.period <= 0 and not wait_for_subscribers(
                self.node, self.pub, count=self.options.subscribers, timeout_sec=20.0):
            emit({'error': 'no subscribers'})
            return 3
        settle_end = time.monotonic() + self.options.settle
        while time.monotonic() < settle_end and self.node.ok():
            self.node.spin_once(0.05)
        emit({'ready': self.pub.topic_name, 'backend': backend_name()})
        for k in range(self.options.count):
            msg = FluidPressure(fluid_pressure=1000.0 * k, variance=0.5)
            set_stamp(msg.header.stamp, k * 1e-3)
            msg.header.frame_id = 'work_port_extend'
            self.pub.publish(msg)
            if self.options.period > 0:
                self.node.spin_once(self.options.period)
        end = time.monotonic() + self.options.linger
        while time.monotonic() < end and self.node.ok():
            self.node.spin_once(0.05)
        return 0


class Listener:
    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        self.node = node
        self.options = options
        self.received = 0
        node.create_subscription(FluidPressure, 'pressure', self.on_pressure, DEFAULT_QOS)
        emit({'ready': node.get_fully_qualified_name()})

    def on_pressure(self, msg: Any) -> None:
        self.received += 1
        emit({'fluid_pressure': msg.fluid_pressure, 'variance': msg.variance,
              'stamp_ns': stamp_to_nanoseconds(msg.header.stamp),
              'frame_id': msg.header.frame_id})

    def run(self) -> int:
        deadline = time.monotonic() + 30.0
        while self.received < self.options.count and self.node.ok():
            if time.monotonic() > deadline:
                return 4
            self.node.spin_once(0.1)
        return 0


class Relay:
    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        self.pub = node.create_publisher(FluidPressure, 'relayed', DEFAULT_QOS)
        node.create_subscription(FluidPressure, 'pressure', self.on_pressure, DEFAULT_QOS)
        emit({'ready': node.get_fully_qualified_name()})

    def on_pressure(self, msg: Any) -> None:
        msg.fluid_pressure += 1.0
        self.pub.publish(msg)


class Echo:
    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        valve_command = message_type('boomstab_msgs/msg/ValveCommand')  # not built for rclpy here
        self.pub = node.create_publisher(valve_command, 'pong', DEFAULT_QOS)
        node.create_subscription(valve_command, 'ping', self.pub.publish, DEFAULT_QOS)
        emit({'ready': node.get_fully_qualified_name()})


class Params:
    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        values = {
            'pump_flow': node.declare_parameter('pump_flow', 4.5e-4, 'pump flow [m^3/s]').value,
            'steps': node.declare_parameter('steps', 10, 'number of steps [-]').value,
            'mode': node.declare_parameter('mode', 'off', 'controller mode').value,
            'lockstep': node.declare_parameter('lockstep', True, 'wait for commands').value,
            'gains': node.declare_parameter('gains', [1.0, 2.0], 'gains [1]').value,
            'use_sim_time': node.get_parameter('use_sim_time').value,
            'name': node.get_name(),
            'namespace': node.get_namespace(),
        }
        emit(values)

    def run(self) -> int:
        return 0


ROLES = {'talker': Talker, 'listener': Listener, 'relay': Relay, 'echo': Echo,
         'params': Params}


def main(argv: list[str]) -> int:
    split = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    parser = argparse.ArgumentParser()
    parser.add_argument('role', choices=sorted(ROLES))
    parser.add_argument('--count', type=int, default=10)
    parser.add_argument('--subscribers', type=int, default=1)
    parser.add_argument('--period', type=float, default=0.0)
    parser.add_argument('--linger', type=float, default=0.5)
    parser.add_argument('--settle', type=float, default=0.0)
    options = parser.parse_args(argv[:split])
    role = ROLES[options.role]
    return run_node(lambda node: role(node, options), argv[split:], node_name=options.role)


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
