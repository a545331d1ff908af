"""A stand-in for plant_node in recorder tests: publishes N lockstep steps on several topics.

Before step k it waits until the recorder's progress has reached step k - window (as the
plant's ``recorder_window_steps`` does), and at the end until the recorder has written the
last step; then it prints ``published <topic> <count>`` per topic and exits 0.

    python lockstep_publisher.py STEPS WINDOW --ros-args -r __ns:=/boom
"""

from __future__ import annotations

import sys
import time

from boomstab_middleware import (
    DEFAULT_QOS,
    message_type,
    run_node,
    set_stamp,
    stamp_to_nanoseconds,
    wait_for_subscribers,
)

DT_NS = 1_000_000  # 1 ms control period, as the plant's
Clock = message_type('rosgraph_msgs/msg/Clock')
FluidPressure = message_type('sensor_msgs/msg/FluidPressure')
ValveCommand = message_type('boomstab_msgs/msg/ValveCommand')
DiagnosticArray = message_type('diagnostic_msgs/msg/DiagnosticArray')
DiagnosticStatus = message_type('diagnostic_msgs/msg/DiagnosticStatus')


class Publisher:
    def __init__(self, node):
        self.node = node
        self.steps = int(sys.argv[1])
        self.window = int(sys.argv[2])
        self.progress_ns = None
        self.pubs = {
            '/clock': node.create_publisher(Clock, '/clock', DEFAULT_QOS),
            'extend': node.create_publisher(FluidPressure, 'work_port/extend/pressure',
                                            DEFAULT_QOS),
            'retract': node.create_publisher(FluidPressure, 'work_port/retract/pressure',
                                             DEFAULT_QOS),
            'valve': node.create_publisher(ValveCommand, 'valve/command', DEFAULT_QOS),
            'diag': node.create_publisher(DiagnosticArray, '/diagnostics', DEFAULT_QOS),
        }
        self.counts = dict.fromkeys(self.pubs, 0)
        node.create_subscription(Clock, 'recorder/progress', self.on_progress, DEFAULT_QOS)

    def on_progress(self, msg):
        self.progress_ns = stamp_to_nanoseconds(msg.clock)

    def wait_progress(self, at_least_ns):
        while self.node.ok() and (self.progress_ns is None or self.progress_ns < at_least_ns):
            self.node.spin_once(0.01)

    def publish(self, key, msg):
        self.pubs[key].publish(msg)
        self.counts[key] += 1

    def run(self):
        try:
            return self.loop()
        finally:
            for key, pub in self.pubs.items():
                print(f'published {pub.topic_name} {self.counts[key]}', flush=True)

    def loop(self):
        if not wait_for_subscribers(self.node, list(self.pubs.values()), timeout_sec=90):
            print('subscribers did not match', flush=True)
            return 1
        self.wait_progress(-1)
        for k in range(self.steps):
            self.wait_progress((k - self.window) * DT_NS)
            if not self.node.ok():
                return 1
            if k % 100 == 0:
                print(f'step {k}', flush=True)
            t = k * DT_NS * 1e-9
            clock = Clock()
            set_stamp(clock.clock, t)
            self.publish('/clock', clock)
            for key, value in (('extend', 1e5 + k), ('retract', 2e5 - k)):
                msg = FluidPressure(fluid_pressure=value)
                set_stamp(msg.header.stamp, t)
                self.publish(key, msg)
            command = ValveCommand(command=(k % 200) / 200.0, source=1)
            set_stamp(command.header.stamp, t)
            self.publish('valve', command)
            if k % 100 == 0:
                diag = DiagnosticArray(status=[DiagnosticStatus(name='test', message=str(k))])
                set_stamp(diag.header.stamp, t)
                self.publish('diag', diag)
            self.node.spin_once(0.0)
        self.wait_progress((self.steps - 1) * DT_NS)
        time.sleep(0.2)  # the last diagnostics message is not a step topic
        return 0


if __name__ == '__main__':
    sys.exit(run_node(Publisher, sys.argv[3:], node_name='lockstep_publisher'))
