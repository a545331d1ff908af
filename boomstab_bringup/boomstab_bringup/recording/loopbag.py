"""The closed loop's bag layout: read a bringup bag into arrays, or write one from a run record.

Topics (relative to the namespace, ``/boom`` in the bringup; /clock and /diagnostics absolute):

==================================  ==================================  =====================
topic                               type                                fields used here
==================================  ==================================  =====================
work_port/extend/pressure           sensor_msgs/msg/FluidPressure       p_work_extend
work_port/retract/pressure          sensor_msgs/msg/FluidPressure       p_work_retract
truth/chamber/piston/pressure       sensor_msgs/msg/FluidPressure       p_chamber_piston
truth/chamber/rod/pressure          sensor_msgs/msg/FluidPressure       p_chamber_rod
truth/boom_state                    boomstab_msgs/msg/BoomState         position, velocity,
                                                                        spool_position
operator/command                    boomstab_msgs/msg/ValveCommand      u_operator
valve/command                       boomstab_msgs/msg/ValveCommand      u_valve
estimate                            boomstab_msgs/msg/Estimate          every field
controller/state                    boomstab_msgs/msg/ControllerState   every field
==================================  ==================================  =====================

:func:`write_run_bag` writes the same layout from an in-process
:class:`~boomstab_sim.core.run_record.RunRecord` (for tests and for bags without middleware).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boomstab_bringup.recording.bag_writer import BagRecorder
from boomstab_bringup.recording.bagread import read_bag
from boomstab_middleware.timeutil import (
    header_stamp_nanoseconds,
    seconds_to_nanoseconds,
    split_nanoseconds,
)
from boomstab_middleware.typestore import get_typestore
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import Scenario

__all__ = ['LoopBag', 'read_loop_bag', 'run_record_from_bag', 'write_run_bag']

Array = npt.NDArray[np.float64]
FLUID = 'sensor_msgs/msg/FluidPressure'
VALVE = 'boomstab_msgs/msg/ValveCommand'
# signal name -> (relative topic, type, field)
PLANT_SIGNALS: dict[str, tuple[str, str, str]] = {
    'p_work_extend': ('work_port/extend/pressure', FLUID, 'fluid_pressure'),
    'p_work_retract': ('work_port/retract/pressure', FLUID, 'fluid_pressure'),
    'p_chamber_piston': ('truth/chamber/piston/pressure', FLUID, 'fluid_pressure'),
    'p_chamber_rod': ('truth/chamber/rod/pressure', FLUID, 'fluid_pressure'),
    'position': ('truth/boom_state', 'boomstab_msgs/msg/BoomState', 'position'),
    'velocity': ('truth/boom_state', 'boomstab_msgs/msg/BoomState', 'velocity'),
    'spool_position': ('truth/boom_state', 'boomstab_msgs/msg/BoomState', 'spool_position'),
    'p_pump': ('truth/boom_state', 'boomstab_msgs/msg/BoomState', 'pump_pressure'),
    'cbv_piston_opening': ('truth/boom_state', 'boomstab_msgs/msg/BoomState',
                           'cbv_piston_opening'),
    'cbv_rod_opening': ('truth/boom_state', 'boomstab_msgs/msg/BoomState', 'cbv_rod_opening'),
    'cbv_piston_pilot_pressure': ('truth/boom_state', 'boomstab_msgs/msg/BoomState',
                                  'cbv_piston_pilot_pressure'),
    'cbv_rod_pilot_pressure': ('truth/boom_state', 'boomstab_msgs/msg/BoomState',
                               'cbv_rod_pilot_pressure'),
    'u_operator': ('operator/command', VALVE, 'command'),
    'u_valve': ('valve/command', VALVE, 'command'),
}
ESTIMATE = ('estimate', 'boomstab_msgs/msg/Estimate')
CONTROLLER = ('controller/state', 'boomstab_msgs/msg/ControllerState')


@dataclass
class LoopBag:
    """A closed-loop bag as arrays on the work-port sample times (NaN where a topic is silent).

    Attributes:
        t: Sample times t_k [s].
        signals: Plant and command signals (:data:`PLANT_SIGNALS`).
        estimator: Every numeric field of the estimate topic (empty without it).
        controller: Every numeric field of controller/state (empty without it).
        problem: What :func:`read_bag` found wrong with the file ('' if nothing).
    """

    t: Array
    signals: dict[str, Array] = field(default_factory=dict)
    estimator: dict[str, Array] = field(default_factory=dict)
    controller: dict[str, Array] = field(default_factory=dict)
    problem: str = ''

    def __getitem__(self, name: str) -> Array:
        for table in (self.signals, self.estimator, self.controller):
            if name in table:
                return table[name]
        raise KeyError(name)


def _topic(namespace: str, relative: str) -> str:
    return f'{namespace.rstrip("/")}/{relative}'


def _numeric_fields(typestore: Any, msgtype: str) -> list[str]:
    _constants, fields = typestore.fielddefs[msgtype]
    return [name for name, (node_type, spec) in fields
            if node_type == 1 and spec[0] not in ('string', 'wstring')]


def read_loop_bag(path: str | Path, *, namespace: str = '/boom',
                  estimate_topic: str | None = None) -> LoopBag:
    """Read a bringup (or replay) bag into arrays on the extend-pressure sample times.

    ``estimate_topic``: where the estimates are read from (default ``<namespace>/estimate``;
    a replayed bag has its own on ``/boom/replay/estimate``).

    Raises:
        BagReadError: Not a readable bag.
        ValueError: No work-port pressure samples in it.
    """
    contents = read_bag(path)
    typestore = contents.typestore
    wanted: dict[str, list[tuple[str, str]]] = {}
    for name, (relative, _msgtype, field_name) in PLANT_SIGNALS.items():
        wanted.setdefault(_topic(namespace, relative), []).append((name, field_name))
    tables: dict[str, dict[str, dict[int, float]]] = {'signals': {}, 'estimator': {},
                                                     'controller': {}}
    structured = {estimate_topic or _topic(namespace, ESTIMATE[0]): ('estimator', ESTIMATE[1]),
                  _topic(namespace, CONTROLLER[0]): ('controller', CONTROLLER[1])}
    topics = contents.topics()
    fields_of = {topic: _numeric_fields(typestore, msgtype)
                 for topic, (_table, msgtype) in structured.items() if topics.get(topic)}
    for conn, t_ns, raw in contents.iter_messages():
        targets = wanted.get(conn.topic)
        table_name = structured.get(conn.topic, ('', ''))[0]
        if targets is None and not table_name:
            continue
        msg = typestore.deserialize_cdr(raw, conn.msgtype)
        stamp = header_stamp_nanoseconds(msg, t_ns)
        if targets is not None:
            for name, field_name in targets:
                tables['signals'].setdefault(name, {})[stamp] = float(
                    getattr(msg, field_name, math.nan))
        else:
            for name in fields_of[conn.topic]:
                tables[table_name].setdefault(name, {})[stamp] = float(getattr(msg, name))
    grid = sorted(tables['signals'].get('p_work_extend', {}))
    if not grid:
        extend = _topic(namespace, 'work_port/extend/pressure')
        raise ValueError(f'{path}: no samples on {extend}')
    t = np.array(grid, dtype=np.float64) * 1e-9

    def on_grid(values: dict[int, float]) -> Array:
        return np.array([values.get(stamp, math.nan) for stamp in grid], dtype=np.float64)

    return LoopBag(t=t, problem=contents.problem,
                   **{table: {name: on_grid(values) for name, values in columns.items()}
                      for table, columns in tables.items()})


def run_record_from_bag(loop: LoopBag, *, scenario: Scenario,
                        plant_params: PlantParams) -> RunRecord:
    """A :class:`~boomstab_sim.core.run_record.RunRecord` of a bag, for the plant's metrics."""
    dt = float(np.median(np.diff(loop.t))) if loop.t.size > 1 else 1e-3
    return RunRecord(scenario=scenario, plant_params=scenario.plant_params(plant_params), dt=dt,
                     t=loop.t, signals=dict(loop.signals), estimator=dict(loop.estimator),
                     controller=dict(loop.controller))


def write_run_bag(record: RunRecord, path: str | Path, *, namespace: str = '/boom',
                  flush_period_s: float = 0.5) -> Path:
    """Write an in-process run (RunRecord) as the bringup would have recorded it."""
    typestore = get_typestore()
    types = typestore.types
    path = Path(path)
    clock_type, header_type, time_type = (types['rosgraph_msgs/msg/Clock'],
                                          types['std_msgs/msg/Header'],
                                          types['builtin_interfaces/msg/Time'])
    per_topic: dict[str, tuple[str, dict[str, str]]] = {}
    for name, (relative, msgtype, field_name) in PLANT_SIGNALS.items():
        per_topic.setdefault(_topic(namespace, relative), (msgtype, {}))[1][field_name] = name
    structured = []
    if record.estimator:
        structured.append((_topic(namespace, ESTIMATE[0]), ESTIMATE[1], record.estimator))
    if record.controller:
        structured.append((_topic(namespace, CONTROLLER[0]), CONTROLLER[1], record.controller))
    with BagRecorder(path, typestore=typestore, flush_period_s=flush_period_s) as bag:
        bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
        for topic, (msgtype, _fields) in per_topic.items():
            bag.add_topic(topic, msgtype)
        for topic, msgtype, _table in structured:
            bag.add_topic(topic, msgtype)
        source_valve = 1 if record.controller else 0  # ValveCommand.CONTROLLER / OPERATOR
        for k, t_s in enumerate(record.t):
            t_ns = seconds_to_nanoseconds(float(t_s))
            sec, nanosec = split_nanoseconds(t_ns)
            stamp = time_type(sec=sec, nanosec=nanosec)
            header = header_type(stamp=stamp, frame_id='')
            bag.write('/clock', t_ns, typestore.serialize_cdr(clock_type(clock=stamp),
                                                               'rosgraph_msgs/msg/Clock'))
            for topic, (msgtype, fields) in per_topic.items():
                values: dict[str, Any] = {f: float(record.signals[n][k]) if n in
                                          record.signals else 0.0 for f, n in fields.items()}
                if msgtype == FLUID:
                    values['variance'] = 0.0
                elif msgtype == VALVE:
                    values['source'] = source_valve if topic.endswith('valve/command') else 0
                bag.write(topic, t_ns, typestore.serialize_cdr(
                    types[msgtype](header=header, **values), msgtype))
            for topic, msgtype, table in structured:
                _constants, msg_fields = typestore.fielddefs[msgtype]
                values = {}
                for name, (_node_type, spec) in msg_fields:
                    if name == 'header':
                        values[name] = header
                    elif spec[0] == 'bool':
                        values[name] = bool(table.get(name, np.zeros(k + 1))[k])
                    elif spec[0].startswith('float'):
                        values[name] = float(table.get(name, np.zeros(k + 1))[k])
                    else:
                        values[name] = int(table.get(name, np.zeros(k + 1))[k])
                bag.write(topic, t_ns, typestore.serialize_cdr(types[msgtype](**values),
                                                               msgtype))
    return path
