"""metrics.json of a bringup run, computed from its bag with the plant's metrics functions."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any

from boomstab_bringup.recording.loopbag import read_loop_bag, run_record_from_bag
from boomstab_estimator.core.accuracy import accuracy_from_run
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.run_record import summary_metrics, write_metrics
from boomstab_sim.core.scenario import load_scenario

__all__ = ['NAMESPACE', 'write_bag_metrics']

NAMESPACE = '/boom'


def write_bag_metrics(bag: Path, out: Path, *, scenario_path: Path, controller: str,
                      extra: dict[str, Any] | None = None,
                      realtime: dict[str, Any] | None = None) -> tuple[Path, dict[str, Any]]:
    """``out/metrics.json`` from a recorded bag, with the plant's metrics functions.

    The same fields ``boomstab sim`` writes (:func:`~boomstab_lab.closed_loop.
    summary_metrics`), plus ``estimator`` (the live estimate against truth, the estimator's
    accuracy function), ``bringup`` (``extra``: how the run went) and, for a real-time run,
    the blocks of ``realtime`` (``{'realtime': {...}}``: deadline misses, command latencies).
    """
    loop = read_loop_bag(bag, namespace=NAMESPACE)
    scenario = load_scenario(scenario_path)
    record = run_record_from_bag(loop, scenario=scenario, plant_params=load_plant_params())
    metrics = summary_metrics(record, controller=controller)
    if 'estimator' not in metrics:
        with contextlib.suppress(ValueError):  # NaN where a topic missed a step
            block = accuracy_from_run(record)
            if block:
                metrics['estimator'] = block
    metrics['bringup'] = {'bag': str(bag), 'samples': int(loop.t.size), **(extra or {})}
    metrics.update(realtime or {})
    path = write_metrics(out / 'metrics.json', metrics)
    return path, metrics
