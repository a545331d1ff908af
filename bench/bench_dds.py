"""Round-trip latency of a lockstep-style ping-pong between two processes on loopback.

Three ways, all in one run on the same machine, with the same message (ValveCommand):

- raw:     plain cyclonedds DataWriter/DataReader + WaitSet in both processes (baseline);
- seam:    boomstab_middleware's DDS backend (DdsNode publish / spin_once) in both processes;
- ring3:   the seam around a ring of three processes (a -> b -> c -> a), one lockstep
           step's hops (plant -> estimator -> controller -> plant);

One round trip = publish a command, the peer answers on another topic, the answer is taken.
That is one lockstep control step's worth of middleware (plant -> controller -> plant).
Prints median and 99th percentile in microseconds and the ratio seam / raw.

Usage: python bench/bench_dds.py [--rounds N]
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader

from boomstab_middleware import DEFAULT_QOS, message_type
from boomstab_middleware.dds_backend import DdsContext, DdsNode, dds_qos
from boomstab_middleware.waiting import publish_until

ValveCommand = message_type('boomstab_msgs/msg/ValveCommand')


def raw_endpoints(context: DdsContext, out_topic: str, in_topic: str) -> tuple[Any, Any, Any]:
    qos = dds_qos(DEFAULT_QOS, user_data=b'')
    writer = DataWriter(context.publisher, context.topic(out_topic, ValveCommand), qos=qos)
    reader = DataReader(context.subscriber, context.topic(in_topic, ValveCommand), qos=qos)
    waitset = WaitSet(context.participant)
    waitset.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))
    return writer, reader, waitset


def raw_echo(domain_id: int) -> None:
    context = DdsContext(domain_id=domain_id)
    writer, reader, waitset = raw_endpoints(context, 'rt/raw_pong', 'rt/raw_ping')
    while True:
        waitset.wait(1_000_000_000)
        for sample in reader.take(N=16):
            if isinstance(sample, ValveCommand):
                if sample.source == 255:
                    return
                writer.write(sample)


def seam_echo(domain_id: int, in_topic: str = '/ping', out_topic: str = '/pong') -> None:
    node = DdsNode('echo', context=DdsContext(domain_id=domain_id))
    pub = node.create_publisher(ValveCommand, out_topic, DEFAULT_QOS)
    done: list[bool] = []

    def on_ping(msg: Any) -> None:
        pub.publish(msg)  # the stop marker too, so the next process in a ring stops
        if msg.source == 255:
            done.append(True)

    node.create_subscription(ValveCommand, in_topic, on_ping, DEFAULT_QOS)
    while not done:
        node.spin_once(1.0)
    time.sleep(0.2)  # let the reliable writer deliver the stop marker


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


def bench_raw(context: DdsContext, rounds: int) -> list[float]:
    writer, reader, waitset = raw_endpoints(context, 'rt/raw_ping', 'rt/raw_pong')
    while not writer.get_matched_subscriptions() or not reader.get_matched_publications():
        time.sleep(0.01)
    times = []
    for k in range(rounds + 1):
        start = time.perf_counter()
        writer.write(ValveCommand(command=k / rounds, source=1))
        got: list[Any] = []
        while not got:
            waitset.wait(1_000_000_000)
            got = [s for s in reader.take(N=16) if isinstance(s, ValveCommand)]
        times.append(time.perf_counter() - start)
    writer.write(ValveCommand(source=255))
    return times[1:]


def bench_seam(node: DdsNode, rounds: int, ping: str, pong: str) -> list[float]:
    pub = node.create_publisher(ValveCommand, ping, DEFAULT_QOS)
    answers: list[Any] = []
    node.create_subscription(ValveCommand, pong, answers.append, DEFAULT_QOS)
    node.spin_until(lambda: pub.get_subscription_count() > 0 and node.count_publishers(pong) > 0,
                    timeout_sec=20.0)
    def answered(count: int) -> Callable[[], bool]:
        return lambda: len(answers) >= count

    # Warm-up (not timed), resent until answered: in a ring, the relays' own link may not have
    # matched yet when this one has, and a sample sent before is lost (every later round
    # would then wait for the answer one behind, 5 s each).
    publish_until(node, pub, ValveCommand(command=0.0, source=1), answered(1),
                  resend_sec=0.5, timeout_sec=20.0)
    node.spin_until(lambda: False, timeout_sec=0.5)  # the answers of any resend, dropped
    answers.clear()
    times = []
    for k in range(rounds + 1):
        start = time.perf_counter()
        pub.publish(ValveCommand(command=k / rounds, source=1))
        node.spin_until(answered(k + 1), timeout_sec=5.0)
        times.append(time.perf_counter() - start)
    pub.publish(ValveCommand(source=255))
    return times[1:]


def measure_latencies(rounds: int, domain: int, *,
                      kinds: tuple[str, ...] = ('raw', 'seam', 'ring3')) -> dict[str, list[float]]:
    """Round-trip times (s) of each kind (raw, seam, ring3), measured now in this process.

    raw and seam are two hops (ping, pong); ring3 is three one-hop latencies of the seam around
    three processes (a lockstep step's plant -> estimator -> controller -> plant).
    Importable: ``bench_lockstep.py`` measures its baseline with it in the same run.
    """
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain)}
    context = DdsContext(domain_id=domain)
    results: dict[str, list[float]] = {}
    for kind in ('raw', 'seam'):
        if kind not in kinds:
            continue
        echo = subprocess.Popen([sys.executable, __file__, '--echo', kind, '--domain',
                                 str(domain)], env=env)
        if kind == 'raw':
            results[kind] = bench_raw(context, rounds)
        else:
            results[kind] = bench_seam(DdsNode('pinger', context=context), rounds,
                                       '/ping', '/pong')
        echo.wait(timeout=30)
    if 'ring3' in kinds:
        # three processes in a ring, as a lockstep step: plant -> estimator -> controller -> plant
        relays = [subprocess.Popen([sys.executable, __file__, '--echo', 'seam', '--domain',
                                    str(domain), '--topics', src, dst], env=env)
                  for src, dst in (('/ring_a', '/ring_b'), ('/ring_b', '/ring_c'))]
        results['ring3'] = bench_seam(DdsNode('ring_plant', context=context), rounds,
                                      '/ring_a', '/ring_c')
        for relay in relays:
            relay.wait(timeout=30)
    context.close()
    return results


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--rounds', type=int, default=2000)
    parser.add_argument('--echo', choices=['raw', 'seam'])
    parser.add_argument('--topics', nargs=2, default=['/ping', '/pong'])
    parser.add_argument('--domain', type=int, default=random.randint(1, 230))
    options = parser.parse_args()
    if options.echo == 'raw':
        raw_echo(options.domain)
        return 0
    if options.echo == 'seam':
        seam_echo(options.domain, *options.topics)
        return 0

    results = measure_latencies(options.rounds, options.domain)
    print(f'ping-pong round trip, {options.rounds} rounds, ValveCommand, loopback')
    for kind, times in results.items():
        micro = [t * 1e6 for t in times]
        print(f'  {kind:7s} median {statistics.median(micro):8.1f} us   '
              f'p99 {percentile(micro, 0.99):8.1f} us   '
              f'max rate {1.0 / statistics.median(times):8.0f} round trips/s')
    ratio = statistics.median(results['seam']) / statistics.median(results['raw'])
    print(f'  ratio seam/raw (median): {ratio:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
