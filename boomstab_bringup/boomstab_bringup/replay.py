"""``boomstab replay BAG --out DIR``: feed a recorded bag through the estimator core offline.

The bag's work-port pressures and commands go through :class:`boomstab_estimator.core.Estimator`
as fast as it runs (no middleware, no clock). The result is ``DIR/bag``, a copy of every
message of the input plus the replayed estimates (``/boom/replay/estimate``,
boomstab_msgs/msg/Estimate), and, where the bag has the truth topics, ``DIR/accuracy.json``
with the estimator block (``p_chamber_piston_rmse_pa``, ``p_chamber_rod_rmse_pa``,
``position_rmse_m``, ``position_final_error_m``) from the estimator's own accuracy function.

Timing follows the lockstep loop, so a bag recorded by the bringup replays to the estimates
the estimator node published (``recorded_estimate_max_abs_diff`` in accuracy.json): messages
are taken in bag-time order, grouped by time stamp; for each group holding a work-port
pressure the estimator gets the newest pressures and operator command up to and including that
time and the newest valve command *before* it (the valve answers the estimate, not the reverse).

Bags recorded by others: ``--topics FILE`` maps each input to a topic, a field and a unit
conversion (see ``boomstab_bringup/config/replay_topics.yaml``). A bag without any command is
an error that says so; a truncated or corrupt bag is replayed as far as it can be read, and
then reported as an error naming the file and the damage (exit status 1).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_bringup.recording import BagRecorder, qos_profile
from boomstab_bringup.recording.bagread import BagContents, BagReadError, read_bag
from boomstab_bringup.standalone import standalone_main
from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_estimator.core.accuracy import estimator_accuracy
from boomstab_middleware.paramfile import ConfigError, read_yaml
from boomstab_middleware.timeutil import (
    header_stamp_nanoseconds,
    nanoseconds_to_seconds,
    split_nanoseconds,
)
from boomstab_middleware.typestore import get_typestore

__all__ = [
    'DEFAULT_TOPIC_MAP',
    'ReplayError',
    'ReplayResult',
    'SignalSource',
    'TopicMap',
    'add_arguments',
    'load_topic_map',
    'main',
    'replay_bag',
    'run',
]

ESTIMATE_TYPE = 'boomstab_msgs/msg/Estimate'
INPUTS = ('p_work_extend', 'p_work_retract', 'u_operator', 'u_valve')
TRUTH = ('p_chamber_piston', 'p_chamber_rod', 'position')
# Field read when a map entry names none, by message type.
DEFAULT_FIELDS = {
    'sensor_msgs/msg/FluidPressure': 'fluid_pressure',
    'boomstab_msgs/msg/ValveCommand': 'command',
    'boomstab_msgs/msg/BoomState': 'position',
    'std_msgs/msg/Float64': 'data',
    'std_msgs/msg/Float32': 'data',
}
# Estimate fields compared with a recorded live estimate at the same stamps.
COMPARED = ('p_chamber_piston', 'p_chamber_rod', 'x_hat', 'x_error', 'dx_error')


class ReplayError(RuntimeError):
    """The bag cannot be replayed (or only partly: ``result`` then holds what was done)."""

    def __init__(self, message: str, result: ReplayResult | None = None) -> None:
        super().__init__(message)
        self.result = result


@dataclass(frozen=True, kw_only=True)
class SignalSource:
    """Where one signal lives in a bag: value = field * scale + offset (SI units after that).

    Attributes:
        topic: Fully qualified topic name.
        field: Dotted attribute path in the message; '' = by type (:data:`DEFAULT_FIELDS`).
        type: Expected message type; '' = whatever the bag has.
        scale: Multiplier to SI (e.g. 1e5 for bar).
        offset: Added after scaling (e.g. 101325 Pa to turn gauge into absolute).
    """

    topic: str
    field: str = ''
    type: str = ''
    scale: float = 1.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        if not self.topic.startswith('/'):
            raise ValueError(f'topic: must be a fully qualified name, got {self.topic!r}')
        if not (math.isfinite(self.scale) and math.isfinite(self.offset)) or self.scale == 0:
            raise ValueError(f'scale: must be finite and non-zero (offset finite), got '
                             f'{self.scale!r}, {self.offset!r}')


@dataclass(frozen=True, kw_only=True)
class TopicMap:
    """Inputs, truth and the output topic of a replay."""

    inputs: dict[str, SignalSource]
    truth: dict[str, SignalSource]
    estimate_topic: str = '/boom/replay/estimate'
    recorded_estimate_topic: str = '/boom/estimate'


def _default_map(namespace: str = '/boom') -> TopicMap:
    def src(topic: str, field_name: str = '') -> SignalSource:
        return SignalSource(topic=f'{namespace}/{topic}', field=field_name)

    return TopicMap(
        inputs={'p_work_extend': src('work_port/extend/pressure'),
                'p_work_retract': src('work_port/retract/pressure'),
                'u_operator': src('operator/command'),
                'u_valve': src('valve/command')},
        truth={'p_chamber_piston': src('truth/chamber/piston/pressure'),
               'p_chamber_rod': src('truth/chamber/rod/pressure'),
               'position': src('truth/boom_state', 'position')},
        estimate_topic=f'{namespace}/replay/estimate',
        recorded_estimate_topic=f'{namespace}/estimate')


DEFAULT_TOPIC_MAP = _default_map()


def load_topic_map(path: str | Path | None) -> TopicMap:
    """The default map, with the entries of a ``--topics`` YAML file replacing its own.

    File layout (every key optional)::

        inputs:   {p_work_extend: {topic: /rig/pwe, field: fluid_pressure}, ...}
        truth:    {position: {topic: /rig/stroke, type: std_msgs/msg/Float64, scale: 0.001}}
        output:   {estimate: /boom/replay/estimate, recorded_estimate: /boom/estimate}

    Raises:
        ConfigError: Unreadable file, unknown key, or a bad entry (names file and key).
    """
    if path is None:
        return DEFAULT_TOPIC_MAP
    document = read_yaml(path) or {}
    if not isinstance(document, dict):
        raise ConfigError(path, None, 'expected a mapping with inputs/truth/output')
    unknown = set(document) - {'inputs', 'truth', 'output'}
    if unknown:
        raise ConfigError(path, sorted(unknown)[0], 'unknown section (inputs, truth, output)')
    tables: dict[str, dict[str, SignalSource]] = {
        'inputs': dict(DEFAULT_TOPIC_MAP.inputs), 'truth': dict(DEFAULT_TOPIC_MAP.truth)}
    for section, names in (('inputs', INPUTS), ('truth', TRUTH)):
        entries = document.get(section) or {}
        if not isinstance(entries, dict):
            raise ConfigError(path, section, 'expected a mapping of signal -> entry')
        for name, entry in entries.items():
            key = f'{section}.{name}'
            if name not in names:
                raise ConfigError(path, key,
                                  f'unknown signal (expected one of {", ".join(names)})')
            spec = {'topic': entry} if isinstance(entry, str) else entry
            if not isinstance(spec, dict):
                raise ConfigError(path, key, 'expected a topic name or {topic, field, type, '
                                  'scale, offset}')
            try:
                tables[section][name] = SignalSource(**spec)
            except TypeError as exc:
                raise ConfigError(path, key, f'unknown entry field ({exc})') from exc
            except ValueError as exc:
                raise ConfigError(path, key, str(exc)) from exc
    output = document.get('output') or {}
    if not isinstance(output, dict) or set(output) - {'estimate', 'recorded_estimate'}:
        raise ConfigError(path, 'output', 'expected {estimate: TOPIC, recorded_estimate: TOPIC}')
    return TopicMap(inputs=tables['inputs'], truth=tables['truth'],
                    estimate_topic=str(output.get('estimate', DEFAULT_TOPIC_MAP.estimate_topic)),
                    recorded_estimate_topic=str(output.get(
                        'recorded_estimate', DEFAULT_TOPIC_MAP.recorded_estimate_topic)))


@dataclass
class ReplayResult:
    """What a replay did."""

    out_bag: Path
    estimates: int = 0
    copied: int = 0
    accuracy: dict[str, Any] | None = None
    accuracy_path: Path | None = None
    notes: list[str] = field(default_factory=list)
    problem: str = ''


def _field(msg: Any, path: str) -> float:
    value = msg
    for part in path.split('.'):
        value = getattr(value, part)
    return float(value)


def _register_estimate(typestore: Any) -> None:
    """Add boomstab_msgs/msg/Estimate and its dependencies to a bag's typestore."""
    ours = get_typestore()
    pending = [ESTIMATE_TYPE]
    needed: dict[str, Any] = {}
    while pending:
        name = pending.pop()
        if name in needed or name in typestore.fielddefs:
            continue
        needed[name] = ours.fielddefs[name]
        for _field_name, (node_type, spec) in ours.fielddefs[name][1]:
            if node_type == 2:  # Nodetype.NAME: a nested message
                pending.append(spec)
    typestore.register(needed)


def _resolve(contents: BagContents, topic_map: TopicMap, bag: Path) -> dict[str, tuple[str, str]]:
    """Signal -> (topic, field) for every mapped signal present in the bag."""
    topics = contents.topics()
    resolved: dict[str, tuple[str, str]] = {}
    for name, source in {**topic_map.inputs, **topic_map.truth}.items():
        msgtype = topics.get(source.topic)
        if msgtype is None:
            continue
        if source.type and source.type != msgtype:
            raise ReplayError(f'{bag}: {source.topic} is {msgtype} in the bag, the topic map '
                              f'says {source.type}')
        field_name = source.field or DEFAULT_FIELDS.get(msgtype, '')
        if not field_name:
            raise ReplayError(f'{bag}: {source.topic} ({msgtype}): no default field for this '
                              f'type; name one for {name} in --topics')
        resolved[name] = (source.topic, field_name)
    missing_pressure = [topic_map.inputs[n].topic for n in ('p_work_extend', 'p_work_retract')
                        if n not in resolved]
    if missing_pressure:
        raise ReplayError(f'{bag}: no work-port pressure on {", ".join(missing_pressure)}; map '
                          'the topics with --topics')
    if 'u_operator' not in resolved and 'u_valve' not in resolved:
        raise ReplayError(
            f'{bag}: the bag has no commands (looked for {topic_map.inputs["u_operator"].topic} '
            f'and {topic_map.inputs["u_valve"].topic}); the estimator needs the operator or '
            'valve command: map a command topic with --topics')
    return resolved


def _prepare_out(out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    out_bag = out_dir / 'bag'
    if out_bag.exists():
        leftovers = [p for p in out_bag.iterdir()
                     if p.suffix not in ('.mcap', '.yaml', '.damaged')]
        if leftovers:
            raise ReplayError(f'{out_bag}: exists and holds files that are not a bag '
                              f'({leftovers[0].name}); not overwriting it')
        shutil.rmtree(out_bag)
    return out_bag


def _estimate_message(typestore: Any, estimate: Any, t_ns: int) -> Any:
    types = typestore.types
    sec, nanosec = split_nanoseconds(t_ns)
    stamp = types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec)
    return types[ESTIMATE_TYPE](
        header=types['std_msgs/msg/Header'](stamp=stamp, frame_id=''),
        mode=int(estimate.mode), p_chamber_piston=float(estimate.p_chamber_piston),
        p_chamber_rod=float(estimate.p_chamber_rod), x_hat=float(estimate.x_hat),
        v_hat=float(estimate.v_hat), x_ideal=float(estimate.x_ideal),
        x_error=float(estimate.x_error), dx_error=float(estimate.dx_error),
        x_error_norm=float(estimate.x_error_norm), dx_error_norm=float(estimate.dx_error_norm),
        degraded=bool(estimate.degraded), rejected_samples=int(estimate.rejected_samples))


class _Replayer:
    """One replay: newest inputs and truth, the pending valve command, the output bag."""

    def __init__(self, *, estimator: Any, topic_map: TopicMap, writer: BagRecorder,
                 typestore: Any, result: ReplayResult) -> None:
        self.estimator = estimator
        self.topic_map = topic_map
        self.writer = writer
        self.typestore = typestore
        self.result = result
        self.latest: dict[str, float] = {}
        self.valve_before: float | None = None
        self.valve_now: float | None = None
        self.operator_before = 0.0
        self.rows: list[dict[str, float]] = []
        self.recorded: dict[int, dict[str, float]] = {}
        self.replayed: dict[int, dict[str, float]] = {}

    def take(self, name: str, value: float) -> bool:
        """Note a new input or truth value; True if it is a work-port pressure."""
        if name == 'u_valve':
            self.valve_now = value  # applies from the next sample on
            return False
        self.latest[name] = value
        return name in ('p_work_extend', 'p_work_retract')

    def close_group(self, t_ns: int, *, has_pressure: bool) -> None:
        """End of the messages stamped ``t_ns``: estimate if a pressure came, then move on."""
        if has_pressure:
            estimate = self._step(t_ns)
            if estimate is not None:
                self.writer.write(self.topic_map.estimate_topic, t_ns, bytes(
                    self.typestore.serialize_cdr(
                        _estimate_message(self.typestore, estimate, t_ns), ESTIMATE_TYPE)))
                self.result.estimates += 1
        if self.valve_now is not None:
            self.valve_before = self.valve_now
        self.operator_before = self.latest.get('u_operator', self.operator_before)

    def _step(self, t_ns: int) -> Any | None:
        p_we = self.latest.get('p_work_extend')
        p_wr = self.latest.get('p_work_retract')
        u_valve = self.valve_before
        u_operator = self.latest.get('u_operator', u_valve)
        if u_valve is None:
            # No valve command before this sample: a loop without a controller sends the
            # operator's command of the previous step (none yet: 0, as the live loop starts).
            u_valve = self.operator_before
        if p_we is None or p_wr is None or u_operator is None:
            return None
        estimate = self.estimator.update(nanoseconds_to_seconds(t_ns), p_we, p_wr, u_operator,
                                         u_valve)
        row = {name: float(getattr(estimate, name)) for name in COMPARED}
        self.replayed[t_ns] = row
        if all(name in self.latest for name in TRUTH):
            self.rows.append({**row, **{f'true_{n}': self.latest[n] for n in TRUTH}})
        return estimate

    def write_accuracy(self, out_dir: Path, bag: Path, problem: str) -> None:
        """accuracy.json: the estimator block where truth exists, and the live comparison."""
        result = self.result
        report: dict[str, Any] = {'source_bag': str(bag), 'estimates': result.estimates,
                                  'estimate_topic': self.topic_map.estimate_topic}
        if problem:
            report['problem'] = problem
        if result.notes:
            report['notes'] = list(result.notes)
        common = sorted(set(self.recorded) & set(self.replayed))
        if common:
            report['recorded_estimate_max_abs_diff'] = {
                name: max(abs(self.recorded[t][name] - self.replayed[t][name]) for t in common)
                for name in COMPARED}
            report['recorded_estimate_samples_compared'] = len(common)
        if not self.rows:
            result.notes.append('no truth topics in the bag: accuracy.json not written')
            return
        columns = {key: np.array([row[key] for row in self.rows]) for key in self.rows[0]}
        try:
            block = estimator_accuracy(
                p_chamber_piston_estimate=columns['p_chamber_piston'],
                p_chamber_piston_true=columns['true_p_chamber_piston'],
                p_chamber_rod_estimate=columns['p_chamber_rod'],
                p_chamber_rod_true=columns['true_p_chamber_rod'],
                position_estimate=columns['x_hat'], position_true=columns['true_position'])
        except ValueError as exc:
            result.notes.append(f'accuracy not computed: {exc}')
            return
        result.accuracy = {'estimator': block, **report, 'truth_samples': len(self.rows)}
        result.accuracy_path = out_dir / 'accuracy.json'
        result.accuracy_path.write_text(json.dumps(result.accuracy, indent=2) + '\n',
                                        encoding='utf-8')


def replay_bag(
    bag: str | Path,
    out_dir: str | Path,
    *,
    topic_map: TopicMap = DEFAULT_TOPIC_MAP,
    estimator_params: str | Path | None = None,
) -> ReplayResult:
    """Replay a bag through the estimator core; see the module docstring.

    Raises:
        ReplayError: Unreadable bag, no pressures, no commands (nothing written), or a
            damaged bag (``.result`` holds the partial replay, which was written).
        ConfigError: Bad estimator parameter file.
    """
    bag = Path(bag)
    out_dir = Path(out_dir)
    try:
        contents = read_bag(bag)
    except BagReadError as exc:
        raise ReplayError(str(exc)) from exc
    resolved = _resolve(contents, topic_map, bag)
    estimator = Estimator(load_estimator_params(estimator_params))
    out_bag = _prepare_out(out_dir)
    result = ReplayResult(out_bag=out_bag)
    if 'u_operator' not in resolved:
        result.notes.append('no operator command in the bag: the valve command stands in')
    if 'u_valve' not in resolved:
        result.notes.append('no valve command in the bag: the operator command stands in')
    typestore = contents.typestore
    _register_estimate(typestore)
    by_topic = {topic: name for name, (topic, _f) in resolved.items()}
    fields = dict(resolved.values())
    scales = {name: (src.scale, src.offset) for name, src in
              {**topic_map.inputs, **topic_map.truth}.items()}
    problem = contents.problem
    recorded_topic = topic_map.recorded_estimate_topic
    with BagRecorder(out_bag, typestore=typestore) as writer:
        replayer = _Replayer(estimator=estimator, topic_map=topic_map, writer=writer,
                             typestore=typestore, result=result)
        for conn in contents.connections.values():
            if conn.topic != topic_map.estimate_topic:
                writer.add_topic(conn.topic, conn.msgtype,
                                 qos=list(conn.offered_qos) or [qos_profile()])
        writer.add_topic(topic_map.estimate_topic, ESTIMATE_TYPE)
        group_t: int | None = None
        has_pressure = False
        for conn, t_ns, raw in contents.iter_messages():
            if group_t is not None and t_ns != group_t:
                replayer.close_group(group_t, has_pressure=has_pressure)
                has_pressure = False
            group_t = t_ns
            if conn.topic == topic_map.estimate_topic:
                continue  # replaced by this replay's estimates
            writer.write(conn.topic, t_ns, raw)
            result.copied += 1
            name = by_topic.get(conn.topic)
            if name is None and conn.topic != recorded_topic:
                continue
            try:
                msg = typestore.deserialize_cdr(raw, conn.msgtype)
                if conn.topic == recorded_topic and conn.msgtype == ESTIMATE_TYPE:
                    replayer.recorded[header_stamp_nanoseconds(msg, t_ns)] = {
                        n: float(getattr(msg, n)) for n in COMPARED}
                if name is None:
                    continue
                scale, offset = scales[name]
                value = _field(msg, fields[conn.topic]) * scale + offset
            except Exception as exc:  # garbled CDR: rosbags raises several kinds
                problem = (f'corrupt: a {conn.msgtype} message on {conn.topic} at '
                           f'{t_ns * 1e-9:.6f} s does not decode ({exc})')
                break
            has_pressure = replayer.take(name, value) or has_pressure
        if group_t is not None:
            replayer.close_group(group_t, has_pressure=has_pressure)
    replayer.write_accuracy(out_dir, bag, problem)
    if problem:
        result.problem = f'{contents.file}: {problem}'
        raise ReplayError(f'{result.problem}; replayed what could be read: {result.estimates} '
                          f'estimates into {out_bag}', result)
    return result


# -- command line --------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab replay`` / ``ros2 run boomstab_bringup replay``."""
    parser.add_argument('bag', type=Path, help='bag folder (or one .mcap file)')
    parser.add_argument('--out', type=Path, required=True,
                        help='output folder: DIR/bag (replayed copy) and DIR/accuracy.json')
    parser.add_argument('--topics', type=Path, default=None,
                        help='YAML topic map for bags with other topic names or types '
                             '(see boomstab_bringup/config/replay_topics.yaml)')
    parser.add_argument('--estimator-params', type=Path, default=None,
                        help='estimator parameter file (default: the shipped estimator_node.yaml)')


def run(args: argparse.Namespace) -> int:
    """Replay and print a summary; 1 on a bag problem, 2 on a bad --topics file."""
    topic_map = load_topic_map(args.topics)
    try:
        result = replay_bag(args.bag, args.out, topic_map=topic_map,
                            estimator_params=args.estimator_params)
    except ReplayError as exc:
        if exc.result is not None:
            _print_summary(exc.result)
        print(f'replay: error: {exc}', file=sys.stderr)
        return 1
    _print_summary(result)
    return 0


def _print_summary(result: ReplayResult) -> None:
    print(f'replayed {result.estimates} estimates, copied {result.copied} messages into '
          f'{result.out_bag}')
    for note in result.notes:
        print(f'note: {note}')
    if result.accuracy is not None and result.accuracy_path is not None:
        block = result.accuracy['estimator']
        print(f'estimator accuracy: P1 RMSE {block["p_chamber_piston_rmse_pa"] / 1e5:.2f} bar, '
              f'P2 RMSE {block["p_chamber_rod_rmse_pa"] / 1e5:.2f} bar, position RMSE '
              f'{block["position_rmse_m"] * 1e3:.2f} mm, final position error '
              f'{block["position_final_error_m"] * 1e3:.2f} mm -> {result.accuracy_path}')
        diff = result.accuracy.get('recorded_estimate_max_abs_diff')
        if diff:
            print('replay vs recorded estimate, max |difference|: ' + ', '.join(
                f'{name} {value:.3g}' for name, value in diff.items()))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``replay`` executable (``ros2 run boomstab_bringup replay``)."""
    return standalone_main('replay', __doc__.split('\n')[0], add_arguments, run, argv)


if __name__ == '__main__':
    sys.exit(main())

