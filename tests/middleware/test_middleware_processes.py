"""Real processes exchanging messages through the DDS backend on loopback."""

from __future__ import annotations

from typing import Any

from boomstab_middleware import DEFAULT_QOS, message_type, publish_until
from boomstab_middleware.dds_backend import DdsContext, DdsNode


def test_two_processes_exchange_all_samples_in_order(peers: Any) -> None:
    listener = peers(['listener', '--count', '10', '--ros-args', '-r', '__ns:=/boom'])
    assert listener.next() == {'ready': '/boom/listener'}
    talker = peers(['talker', '--count', '10', '--settle', '0.3', '--ros-args',
                    '-r', '__ns:=/boom'])
    assert talker.next() == {'ready': '/boom/pressure', 'backend': 'dds'}
    samples = listener.collect(10)
    assert [s['fluid_pressure'] for s in samples] == [1000.0 * k for k in range(10)]
    assert [s['stamp_ns'] for s in samples] == [k * 1_000_000 for k in range(10)]
    assert {s['frame_id'] for s in samples} == {'work_port_extend'}
    assert listener.wait() == 0
    assert talker.wait() == 0


def test_three_processes_chain_through_a_relay_with_remaps(peers: Any) -> None:
    # listener reads 'pressure', remapped onto the relay's output topic
    listener = peers(['listener', '--count', '5', '--ros-args', '-r', '__ns:=/boom',
                      '-r', 'pressure:=relayed'])
    listener.next()
    relay = peers(['relay', '--ros-args', '-r', '__ns:=/boom', '-r', '__node:=relay_a'])
    assert relay.next() == {'ready': '/boom/relay_a'}
    talker = peers(['talker', '--count', '5', '--settle', '0.3', '--ros-args',
                    '-r', '__ns:=/boom'])
    samples = listener.collect(5)
    assert [s['fluid_pressure'] for s in samples] == [1000.0 * k + 1.0 for k in range(5)]
    assert talker.wait() == 0


def test_namespaces_separate_topics(peers: Any) -> None:
    other = peers(['listener', '--count', '1', '--ros-args', '-r', '__ns:=/other'])
    listener = peers(['listener', '--count', '3', '--ros-args', '-r', '__ns:=/boom'])
    other.next()
    listener.next()
    talker = peers(['talker', '--count', '3', '--settle', '0.3', '--ros-args',
                    '-r', '__ns:=/boom'])
    assert len(listener.collect(3)) == 3
    assert talker.wait() == 0
    assert other.lines.empty()
    assert other.process.poll() is None  # still waiting: it saw nothing


def test_ros_domain_id_isolates(peers: Any, domain_id: int) -> None:
    other_domain = domain_id + 1 if domain_id < 230 else domain_id - 1
    FluidPressure = message_type('sensor_msgs/msg/FluidPressure')
    same = DdsContext(domain_id=domain_id)
    different = DdsContext(domain_id=other_domain)
    try:
        received: dict[str, list[Any]] = {'same': [], 'different': []}
        node_same = DdsNode('probe', context=same)
        node_different = DdsNode('probe', context=different)
        sub_same = node_same.create_subscription(
            FluidPressure, '/pressure', received['same'].append, DEFAULT_QOS)
        sub_different = node_different.create_subscription(
            FluidPressure, '/pressure', received['different'].append, DEFAULT_QOS)
        talker = peers(['talker', '--count', '100', '--period', '0.02'])
        assert node_same.spin_until(lambda: len(received['same']) >= 5, timeout_sec=20.0)
        for _ in range(10):  # the talker keeps streaming meanwhile
            node_different.spin_once(0.05)
        assert received['different'] == []
        assert sub_different.get_publisher_count() == 0
        assert sub_same.get_publisher_count() == 1
        talker.stop()
    finally:
        same.close()
        different.close()


def test_ping_pong_round_trips_between_processes(peers: Any, domain_id: int) -> None:
    ValveCommand = message_type('boomstab_msgs/msg/ValveCommand')
    context = DdsContext(domain_id=domain_id)
    try:
        node = DdsNode('pinger', context=context)
        pongs: list[Any] = []
        pub = node.create_publisher(ValveCommand, '/ping', DEFAULT_QOS)
        node.create_subscription(ValveCommand, '/pong', pongs.append, DEFAULT_QOS)
        assert peers(['echo']).next() == {'ready': '/echo'}
        assert node.spin_until(
            lambda: pub.get_subscription_count() == 1 and node.count_publishers('/pong') == 1,
            timeout_sec=20.0)
        for k in range(50):
            pub.publish(ValveCommand(command=k / 50.0, source=ValveCommand.CONTROLLER))
            assert node.spin_until(lambda k=k: len(pongs) == k + 1, timeout_sec=5.0)
        assert [p.command for p in pongs] == [k / 50.0 for k in range(50)]
        assert {p.source for p in pongs} == {ValveCommand.CONTROLLER}
    finally:
        context.close()


def test_publish_until_resends_until_answered(peers: Any, domain_id: int) -> None:
    ValveCommand = message_type('boomstab_msgs/msg/ValveCommand')
    context = DdsContext(domain_id=domain_id)
    try:
        node = DdsNode('starter', context=context)
        pongs: list[Any] = []
        pub = node.create_publisher(ValveCommand, '/ping', DEFAULT_QOS)
        node.create_subscription(ValveCommand, '/pong', pongs.append, DEFAULT_QOS)
        # Sent before any echo exists: the first copies reach nobody; resending gets through.
        first = ValveCommand(command=0.25, source=ValveCommand.OPERATOR)
        echo = peers(['echo'])
        assert publish_until(node, pub, first, lambda: bool(pongs), resend_sec=0.2,
                             timeout_sec=20.0)
        assert echo.next() == {'ready': '/echo'}
        assert pongs[0].command == 0.25
        assert not publish_until(node, pub, first, lambda: False, resend_sec=0.05,
                                 timeout_sec=0.2)
    finally:
        context.close()


def test_graph_lists_nodes_of_other_processes_while_they_run(peers: Any, domain_id: int) -> None:
    context = DdsContext(domain_id=domain_id)
    try:
        node = DdsNode('observer', ['--ros-args', '-r', '__ns:=/tools'], context=context)
        relay = peers(['relay', '--ros-args', '-r', '__ns:=/boom', '-r', '__node:=estimator'])
        listener = peers(['listener', '--count', '1000', '--ros-args', '-r', '__ns:=/boom'])
        relay.next()
        listener.next()
        expected = [('estimator', '/boom'), ('listener', '/boom'), ('observer', '/tools')]
        assert node.spin_until(lambda: node.get_node_names_and_namespaces() == expected,
                               timeout_sec=20.0), node.get_node_names_and_namespaces()
        assert listener.stop() == 0  # its participant leaves: its nodes leave the graph
        assert node.spin_until(
            lambda: node.get_node_names() == ['estimator', 'observer'], timeout_sec=20.0)
    finally:
        context.close()
