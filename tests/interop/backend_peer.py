"""A node on OUR ROS-free DDS backend (boomstab_middleware) for one topic.

    BOOMSTAB_MIDDLEWARE=dds ROS_DOMAIN_ID=D python backend_peer.py publish \
        --topic /ns/valve/command --type boomstab_msgs/msg/ValveCommand --samples FILE.json
    BOOMSTAB_MIDDLEWARE=dds ROS_DOMAIN_ID=D python backend_peer.py subscribe \
        --topic /ns/valve/command --type boomstab_msgs/msg/ValveCommand --count N

Written against the middleware seam only, as the boomstab nodes are: ``run_node``,
``message_type``, ``create_publisher`` / ``create_subscription`` with ``DEFAULT_QOS`` and
``wait_for_subscribers``. Messages travel as their flat leaf values (tests/interop/ros_leaves.py).
publish: waits for a subscriber, publishes every sample, prints ``WROTE n``, and stays until the
subscriber has gone (so it has every acknowledgement). subscribe: prints ``READY``, ``MATCHED n``
once its reader has matched a writer, then
``SAMPLE <json leaf values>`` per message, exits after N (once the publisher has gone, or 5 s).
Exit status 3: no match or too few samples in time.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from ros_leaves import build, flatten, jazzy_typestore

from boomstab_middleware import DEFAULT_QOS, message_type, run_node, wait_for_subscribers

TIMEOUT_S = 20.0  # [s] for all samples after the match (subscribe)
START_TIMEOUT_S = 120.0  # [s] for a match: the other side's node may still be starting up


def say(line: str) -> None:
    """Print one protocol line."""
    print(line, flush=True)


class Publish:
    """Publish the samples once a subscriber has matched."""

    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        self.node = node
        self.options = options
        self.typestore = jazzy_typestore()
        self.publisher = node.create_publisher(
            message_type(options.type), options.topic, DEFAULT_QOS)
        say(f'READY {self.publisher.topic_name}')

    def run(self) -> int:
        """Wait for the match, publish, wait for the subscriber to leave."""
        if not wait_for_subscribers(self.node, self.publisher, timeout_sec=START_TIMEOUT_S):
            return 3
        with open(self.options.samples, encoding='utf-8') as sample_file:
            rows = json.load(sample_file)
        for row in rows:
            self.publisher.publish(build(self.typestore, self.options.type, row,
                                         lambda name, fields: message_type(name)(**fields)))
        say(f'WROTE {len(rows)}')
        deadline = time.monotonic() + TIMEOUT_S
        while self.publisher.get_subscription_count() > 0 and time.monotonic() < deadline:
            self.node.spin_once(0.02)
        return 0


class Subscribe:
    """Print every message received."""

    def __init__(self, node: Any, options: argparse.Namespace) -> None:
        self.node = node
        self.options = options
        self.typestore = jazzy_typestore()
        self.received = 0
        self.subscription = node.create_subscription(
            message_type(options.type), options.topic, self.on_message, DEFAULT_QOS)
        say('READY')

    def on_message(self, message: Any) -> None:
        """One SAMPLE line with the message's leaf values."""
        self.received += 1
        say('SAMPLE ' + json.dumps(flatten(self.typestore, self.options.type, message)))

    def run(self) -> int:
        """Spin until --count messages arrived and the publisher has gone."""
        # Until the reader's side of the match, the node under test may still be starting (its
        # start-up, compiled kernels included, is not what is measured): the samples' deadline
        # counts from the match.
        deadline = time.monotonic() + START_TIMEOUT_S
        matched = False
        while self.received < self.options.count and time.monotonic() < deadline:
            if not matched and self.subscription.get_publisher_count() > 0:
                # the reader's side of the match: from now on nothing the writer sends is
                # acknowledged unseen as 'before this reader joined' (volatile)
                matched = True
                deadline = time.monotonic() + TIMEOUT_S
                say(f'MATCHED {self.subscription.get_publisher_count()}')
            self.node.spin_once(0.02)
        linger_until = min(deadline, time.monotonic() + 5.0)
        topic = self.subscription.topic_name
        while self.node.count_publishers(topic) > 0 and time.monotonic() < linger_until:
            self.node.spin_once(0.02)
        return 0 if self.received >= self.options.count else 3


def main(argv: list[str]) -> int:
    """Parse the options before --ros-args and run the node."""
    split = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    parser = argparse.ArgumentParser()
    parser.add_argument('role', choices=['publish', 'subscribe'])
    parser.add_argument('--topic', required=True)
    parser.add_argument('--type', required=True)
    parser.add_argument('--samples', default='')
    parser.add_argument('--count', type=int, default=0)
    options = parser.parse_args(argv[:split])
    role = Publish if options.role == 'publish' else Subscribe
    return run_node(lambda node: role(node, options), argv[split:],
                    node_name=f'interop_{options.role}')


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
