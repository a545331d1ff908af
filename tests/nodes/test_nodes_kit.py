"""boomstab_middleware.nodekit without DDS: joining inputs by stamp, periodic diagnostics,
parameter descriptions from the shipped files, counted warnings, node option validation."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from boomstab_controller.controller_node import ControllerNodeOptions
from boomstab_estimator.estimator_node import EstimatorNodeOptions
from boomstab_middleware.nodekit import Periodic, StampJoin, warn_counted, yaml_value_comments
from boomstab_middleware.paramfile import ConfigError, dataclass_from_parameters
from boomstab_sim.plant_node import PlantNodeOptions


def test_stamp_join_releases_complete_groups_in_stamp_order() -> None:
    join = StampJoin(('extend', 'retract'))
    join.add('extend', 2000, 2.0)
    join.add('extend', 1000, 1.0)
    assert join.complete() is None
    join.add('retract', 2000, -2.0)
    join.add('retract', 1000, -1.0)
    ready = join.complete()
    assert ready is not None and ready[0] == 1000
    assert join.take(1000) == {'extend': 1.0, 'retract': -1.0}
    assert join.take(2000) == {'extend': 2.0, 'retract': -2.0}
    assert len(join) == 0 and join.dropped == 0


def test_stamp_join_drops_older_incomplete_groups_and_counts_late_inputs() -> None:
    join = StampJoin(('operator', 'estimate'))
    join.add('operator', 1000, 0.5)  # its estimate never comes
    join.add('operator', 2000, 0.6)
    join.add('estimate', 2000, 'e2')
    ready = join.complete()
    assert ready is not None and ready[0] == 2000
    join.take(2000)
    assert join.dropped == 1
    join.add('estimate', 1000, 'e1')  # older than what was taken: ignored
    assert join.late == 1 and len(join) == 0


def test_stamp_join_bounds_what_waits_and_rejects_unknown_inputs() -> None:
    join = StampJoin(('a', 'b'), max_pending=3)
    for stamp in range(5):
        join.add('a', stamp, stamp)
    assert len(join) == 3 and join.dropped == 2
    oldest = join.oldest()
    assert oldest is not None and oldest[0] == 2 and oldest[2] >= 0.0
    with pytest.raises(KeyError, match='c'):
        join.add('c', 9, 0)


def test_periodic_is_due_at_the_first_stamp_of_each_period() -> None:
    every_100 = Periodic(100)
    due = [stamp for stamp in range(0, 450, 30) if every_100.due(stamp)]
    assert due == [0, 120, 210, 300, 420]
    with pytest.raises(ValueError, match='period_ns'):
        Periodic(0)


def test_yaml_value_comments_become_descriptions(tmp_path: Path) -> None:
    path = tmp_path / 'node.yaml'
    path.write_text('# header comment\nnode:\n  ros__parameters:\n'
                    '    gain: 2.0   # 1/m, seed Table 3\n    flag: true\n'
                    "    name: 'a#b'  # -, a string with a hash\n", encoding='utf-8')
    comments = yaml_value_comments(path)
    assert comments['gain'] == '1/m, seed Table 3'
    assert 'flag' not in comments
    assert comments['name'] == '-, a string with a hash'
    assert yaml_value_comments(tmp_path / 'missing.yaml') == {}


def test_warn_counted_logs_the_1st_10th_100th_occurrence() -> None:
    class Recorder:
        def __init__(self) -> None:
            self.lines: list[str] = []

        def warning(self, message: str) -> None:
            self.lines.append(message)

    logger = Recorder()
    for count in range(1, 1001):
        warn_counted(logger, count, 'problem')
    assert logger.lines == [f'problem (occurrence {n})' for n in (1, 10, 100, 1000)]


@pytest.mark.parametrize(('options', 'key', 'value'), [
    (PlantNodeOptions, 'step_timeout_s', 0.0),
    (PlantNodeOptions, 'control_period_s', 1.5e-10),
    (PlantNodeOptions, 'recorder_window_steps', -1),
    (EstimatorNodeOptions, 'valve_command_timeout_s', float('inf')),
    (EstimatorNodeOptions, 'pressure_qos', 'fast'),
    (ControllerNodeOptions, 'estimate_timeout_s', -1.0),
    (ControllerNodeOptions, 'valve_command_subscribers', -2),
])
def test_node_options_reject_bad_values_naming_the_key(
        options: type, key: str, value: object) -> None:
    with pytest.raises(ConfigError) as error:
        dataclass_from_parameters(options, {key: value}, path='/boom/node parameters')
    assert error.value.key == key


def test_node_option_defaults_are_valid() -> None:
    for options in (PlantNodeOptions, EstimatorNodeOptions, ControllerNodeOptions):
        instance = options()
        assert dataclasses.asdict(instance)
