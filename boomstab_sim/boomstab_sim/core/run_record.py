"""The record of one closed-loop run and its summary metrics (Table 6 of every event).

One place for what an in-process run (``boomstab_lab``) and a recorded bringup
(``boomstab_bringup``, from its bag) both produce: every signal on the control instants t_k, the
Table 6 metrics of ``core.metrics`` and the ``metrics.json`` they are written as.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boomstab_sim.core.metrics import EventMetric, command_events, event_metrics
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.scenario import Scenario

__all__ = ['RunRecord', 'run_event_metrics', 'summary_metrics', 'write_metrics']

Array = npt.NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class RunRecord:
    """Every signal of one run, sampled at the control instants t_k (SI units).

    ``signals`` holds the plant's :class:`PlantSample` fields plus ``u_operator`` and
    ``u_valve``; ``estimator`` and ``controller`` hold every numeric field of their outputs
    (empty when absent).
    """

    scenario: Scenario
    plant_params: PlantParams
    dt: float
    t: Array
    signals: dict[str, Array]
    estimator: dict[str, Array] = field(default_factory=dict)
    controller: dict[str, Array] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Array:
        """A signal by name, searching plant, estimator then controller records."""
        for table in (self.signals, self.estimator, self.controller):
            if name in table:
                return table[name]
        raise KeyError(name)


def run_event_metrics(record: RunRecord) -> list[EventMetric]:
    """Table 6 metrics of a run: P1 (gauge) after each change of the operator command."""
    scenario = record.scenario
    events = command_events([step.t for step in scenario.command],
                            [step.u for step in scenario.command])
    p_atm = record.plant_params.atmospheric_pressure_abs_pa
    return event_metrics(record.t, record['p_chamber_piston'] - p_atm, events,
                         signal_name='p_chamber_piston', end_time_s=float(record.t[-1]))


def summary_metrics(record: RunRecord, *, controller: str) -> dict[str, Any]:
    """The metrics.json content of a run, as a dict that later code may extend.

    Fields: scenario, controller, events [{name, t_s, signal, overshoot_pct,
    settling_time_s, p_final_pa, p_before_pa, overshoot_step_pct, overshoot_level_pct}]
    (``overshoot_pct`` is the Table 6 reading of ``core.metrics``; the step-relative and the
    level readings are extras), final_position_m, max_abs_valve_command, min/max position,
    min chamber pressure.
    """
    events = run_event_metrics(record)
    return {
        'scenario': record.scenario.name,
        'controller': controller,
        'events': [{'name': e.name, 't_s': e.t_s, 'signal': e.signal,
                    'overshoot_pct': e.overshoot_pct, 'settling_time_s': e.settling_time_s,
                    'p_final_pa': e.p_final_pa, 'p_before_pa': e.p_before_pa,
                    'overshoot_step_pct': e.overshoot_step_pct,
                    'overshoot_level_pct': e.overshoot_level_pct} for e in events],
        'final_position_m': float(record['position'][-1]),
        'max_abs_valve_command': float(np.max(np.abs(record['u_valve']))),
        'min_position_m': float(np.min(record['position'])),
        'max_position_m': float(np.max(record['position'])),
        'min_chamber_pressure_abs_pa': float(min(np.min(record['p_chamber_piston']),
                                                 np.min(record['p_chamber_rod']))),
    }


def write_metrics(path: str | Path, metrics: dict[str, Any]) -> Path:
    """Write a metrics dict as indented JSON (non-finite numbers as null)."""
    def clean(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        return value

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(clean(metrics), indent=2) + '\n', encoding='utf-8')
    return out
