"""--ros-args parsing, parameter files and overrides, clocks and timers on the DDS backend."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from boomstab_middleware import CLOCK_QOS, DEFAULT_QOS, message_type, set_stamp
from boomstab_middleware.args import RosArgsError, parse_parameter_value, parse_ros_args
from boomstab_middleware.dds_backend import DdsContext, DdsNode
from boomstab_middleware.parameters import ParameterError
from boomstab_middleware.paramfile import ConfigError

PARAMS_YAML = """\
/**:
  ros__parameters:
    steps: 7            # [-] applies to every node
/**/params:
  ros__parameters:
    pump_flow: 3.0e-4   # [m^3/s]
    mode: fuzzy_pd
    gains: [0.5, 1.5]   # [1]
    not_declared: 1     # ignored, as rclpy does
"""


@pytest.fixture
def context(domain_id: int) -> Iterator[DdsContext]:
    ctx = DdsContext(domain_id=domain_id)
    yield ctx
    ctx.close()


@pytest.fixture
def params_file(tmp_path: Path) -> Path:
    path = tmp_path / 'params.yaml'
    path.write_text(PARAMS_YAML)
    return path


def test_parse_full_command_line(params_file: Path) -> None:
    args = parse_ros_args([
        'extra', '--ros-args', '--params-file', str(params_file), '-p', 'steps:=3',
        '--param', 'ratio:=1e-3', '-r', '__ns:=/boom', '-r', '__node:=plant', '-r',
        'a/b:=/c', '--log-level', 'debug', '--', 'tail', '--ros-args', '-p', 'flag:=true',
    ], node_name='plant_node')
    assert args.namespace == '/boom'
    assert args.node_name == 'plant'
    assert args.remaps == (('a/b', '/c'),)
    assert args.params_files == (params_file,)
    assert [(o.name, o.value) for o in args.parameter_overrides] == [
        ('steps', 3), ('ratio', 1e-3), ('flag', True)]
    assert args.log_level == 'debug'
    assert args.non_ros_args == ('extra', 'tail')


def test_rcl_logging_and_enclave_options_are_accepted() -> None:
    args = parse_ros_args(['--ros-args', '--disable-rosout-logs', '--enable-stdout-logs',
                           '--log-config-file', 'log.cfg', '-e', '/boom', '-p', 'a:=1'])
    assert [(o.name, o.value) for o in args.parameter_overrides] == [('a', 1)]
    with pytest.raises(RosArgsError, match="'--enclave' needs a value"):
        parse_ros_args(['--ros-args', '--enclave'])


@pytest.mark.parametrize(('text', 'value'), [
    ('1', 1), ('1.0', 1.0), ('1e-3', 1e-3), ('-2.5E+4', -2.5e4), ('true', True),
    ('False', False), ('fuzzy_pd', 'fuzzy_pd'), ('[1.0, 2.0]', [1.0, 2.0]), ("'1'", '1'),
    ('a:b', 'a:b'), ('0x10', 16), ('.5', 0.5), ('yes', True),
])
def test_parameter_values_parse_like_rcl(text: str, value: Any) -> None:
    parsed = parse_parameter_value(text)
    assert parsed == value
    assert type(parsed) is type(value)


def test_node_targeted_arguments_apply_to_that_node_only() -> None:
    args = parse_ros_args(['--ros-args', '-p', 'plant_node:steps:=1', '-p', 'other:steps:=2',
                           '-r', 'other:__ns:=/x'], node_name='plant_node')
    assert [(o.name, o.value) for o in args.parameter_overrides] == [('steps', 1)]
    assert args.namespace is None


@pytest.mark.parametrize(('argv', 'message'), [
    (['--ros-args', '--bogus'], "unknown ROS argument '--bogus'"),
    (['--ros-args', '-p'], "'-p' needs an argument"),
    (['--ros-args', '-p', 'steps'], "expected 'name:=value'"),
    (['--ros-args', '-p', ':=3'], 'empty name'),
    (['--ros-args', '-p', 'mode:='], 'empty value'),
    (['--ros-args', '-r', '__ns:=/9bad'], '__ns'),
    (['--ros-args', '-r', '__ns:=relative'], 'absolute'),
    (['--ros-args', '-r', '__node:=a/b'], '__node'),
    (['--ros-args', '--params-file', '/nonexistent/x.yaml'], 'no such file'),
    (['--ros-args', '--params-file'], 'needs a file name'),
    (['--ros-args', '--log-level', 'loud'], 'level must be one of'),
])
def test_bad_command_lines_give_clear_errors(argv: list[str], message: str) -> None:
    with pytest.raises(RosArgsError, match=message.replace('(', r'\(').replace(')', r'\)')):
        parse_ros_args(argv, node_name='n')


def test_parameters_file_then_command_line(context: DdsContext, params_file: Path) -> None:
    node = DdsNode('params', ['--ros-args', '--params-file', str(params_file), '-p',
                              'mode:=pd'], context=context)
    assert node.declare_parameter('pump_flow', 4.5e-4, 'pump flow [m^3/s]').value == 3.0e-4
    assert node.declare_parameter('steps', 10, 'steps').value == 7
    assert node.declare_parameter('mode', 'off', 'mode').value == 'pd'
    assert node.declare_parameter('gains', [1.0, 2.0], 'gains').value == [0.5, 1.5]
    assert node.declare_parameter('lockstep', True, 'lockstep').value is True
    assert node.get_parameter('use_sim_time').value is False
    with pytest.raises(ParameterError, match="'not_declared' is not declared"):
        node.get_parameter('not_declared')
    with pytest.raises(ParameterError, match='already declared'):
        node.declare_parameter('steps', 1)


def test_parameter_type_mismatch_is_an_error_as_in_rclpy(context: DdsContext) -> None:
    node = DdsNode('n', ['--ros-args', '-p', 'pump_flow:=1', '-p', 'steps:=x'],
                   context=context)
    with pytest.raises(ParameterError, match=r"'pump_flow' from -p: expected double, got "
                                             r'integer 1 \(write it with a decimal point'):
        node.declare_parameter('pump_flow', 4.5e-4)
    with pytest.raises(ParameterError, match='expected integer, got string'):
        node.declare_parameter('steps', 10)


def test_broken_parameter_file_is_a_config_error(context: DdsContext, tmp_path: Path) -> None:
    broken = tmp_path / 'broken.yaml'
    broken.write_text('params:\n  ros__parameters: [unclosed\n')
    with pytest.raises(ConfigError, match='malformed YAML'):
        DdsNode('params', ['--ros-args', '--params-file', str(broken)], context=context)


def test_remaps_and_namespace_resolve_topics(context: DdsContext) -> None:
    node = DdsNode('plant_node', ['--ros-args', '-r', '__ns:=/boom', '-r',
                                  'work_port/extend/pressure:=/rig/p_extend'], context=context)
    assert node.get_fully_qualified_name() == '/boom/plant_node'
    FluidPressure = message_type('sensor_msgs/msg/FluidPressure')
    remapped = node.create_publisher(FluidPressure, 'work_port/extend/pressure', DEFAULT_QOS)
    plain = node.create_publisher(FluidPressure, 'work_port/retract/pressure', DEFAULT_QOS)
    assert remapped.topic_name == '/rig/p_extend'
    assert plain.topic_name == '/boom/work_port/retract/pressure'


def test_peer_process_reads_params_file_and_overrides(peers: Any, params_file: Path) -> None:
    peer = peers(['params', '--ros-args', '--params-file', str(params_file), '-p',
                  'lockstep:=false', '-r', '__ns:=/boom'])
    assert peer.next() == {
        'pump_flow': 3.0e-4, 'steps': 7, 'mode': 'fuzzy_pd', 'lockstep': False,
        'gains': [0.5, 1.5], 'use_sim_time': False, 'name': 'params', 'namespace': '/boom'}
    assert peer.wait() == 0


@pytest.mark.parametrize(('argv', 'message'), [
    (['--ros-args', '--bogus'], "unknown ROS argument '--bogus'"),
    (['--ros-args', '-p', 'steps:=1.5'], "parameter 'steps' from -p: expected integer"),
])
def test_peer_process_exits_2_with_one_line_error(
        peers: Any, argv: list[str], message: str) -> None:
    peer = peers(['params', *argv])
    assert peer.wait() == 2
    lines = peer.stderr().strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith('params: error: ')
    assert message in lines[0]


def test_sim_time_clock_and_timers_follow_clock(context: DdsContext) -> None:
    Clock = message_type('rosgraph_msgs/msg/Clock')
    plant = DdsNode('plant', context=context)
    clock_pub = plant.create_publisher(Clock, '/clock', DEFAULT_QOS)
    node = DdsNode('follower', ['--ros-args', '-p', 'use_sim_time:=true'], context=context)
    assert node.get_clock().now().nanoseconds == 0
    ticks: list[int] = []
    node.create_timer(0.01, lambda: ticks.append(node.get_clock().now().nanoseconds))
    assert plant.spin_until(lambda: clock_pub.get_subscription_count() == 1, timeout_sec=5.0)
    for k in range(1, 6):
        msg = Clock()
        set_stamp(msg.clock, k * 0.01)
        clock_pub.publish(msg)
        assert node.spin_until(
            lambda k=k: node.get_clock().now().nanoseconds == k * 10_000_000, timeout_sec=5.0)
    assert ticks == [k * 10_000_000 for k in range(1, 6)]
    assert CLOCK_QOS.depth == 1


def test_wall_timer_fires_and_cancels(context: DdsContext) -> None:
    node = DdsNode('timed', context=context)
    ticks: list[int] = []
    timer = node.create_timer(0.005, lambda: ticks.append(1))
    assert node.spin_until(lambda: len(ticks) >= 3, timeout_sec=5.0)
    timer.cancel()
    count = len(ticks)
    node.spin_once(0.05)
    assert len(ticks) == count
    with pytest.raises(ValueError, match='timer_period_sec'):
        node.create_timer(0.0, lambda: None)


def test_publish_wrong_type_is_rejected(context: DdsContext) -> None:
    node = DdsNode('typed', context=context)
    pub = node.create_publisher(message_type('boomstab_msgs/msg/ValveCommand'), 'cmd', 10)
    with pytest.raises(TypeError, match='sends boomstab_msgs/msg/ValveCommand'):
        pub.publish(message_type('sensor_msgs/msg/FluidPressure')())
    with pytest.raises(TypeError, match='not a message class'):
        node.create_publisher(dict, 'cmd2', 10)
    ValveCommand = message_type('boomstab_msgs/msg/ValveCommand')
    with pytest.raises(ValueError, match=r"cannot publish .* on '/cmd'.*member source"):
        pub.publish(ValveCommand(source=300))
    with pytest.raises(ValueError, match='member command'):
        pub.publish(ValveCommand(command='full'))


def test_bare_node_key_applies_only_in_the_root_namespace_as_in_rcl(
        context: DdsContext, tmp_path: Path) -> None:
    path = tmp_path / 'bare.yaml'
    path.write_text('params:\n  ros__parameters:\n    mode: from_file\n')
    root = DdsNode('params', ['--ros-args', '--params-file', str(path)], context=context)
    assert root.declare_parameter('mode', 'off').value == 'from_file'
    namespaced = DdsNode('params', ['--ros-args', '--params-file', str(path), '-r',
                                    '__ns:=/boom'], context=context)
    # rcl: `params:` means /params; /boom/params needs `/boom/params:`, `/**/params:` or `/**:`
    assert namespaced.declare_parameter('mode', 'off').value == 'off'
