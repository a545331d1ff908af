"""The closed-loop runs whose every output the speed work must leave bit for bit unchanged.

Each case runs a shipped scenario through the real cores and returns, per field, the sequence
of values of every step: every field of every ``Estimate`` and every controller output (the
cores' own objects, recorded as they come out), plus every array of the run's record
(:class:`~boomstab_sim.core.run_record.RunRecord`: plant signals and the loop's estimator
and controller tables). :func:`digest` reduces them to a sha256 of the values' float64 bytes
per field (strings: of their joined text) with a few sampled values for diagnosis; the golden
file ``golden.json`` beside this module was written by ``record_golden.py`` from main before
any speed change.

Cases: the paper scenario (Figure 14, shipped files) through ``run_closed_loop`` with fuzzy
PD, fixed PD, pressure feedback and off; the noisy training case (transducer noise: rejected
samples at the range floor) and the paper scenario with a series of sensor and message faults,
both fuzzy PD through the supervised lockstep-order chain (``run_faulty_chain``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from boomstab_controller.core import Controller
from boomstab_controller.core.supervision import SupervisedController
from boomstab_estimator.core import Estimator
from boomstab_lab import faultloop
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.experiments import (
    LoopSetup,
    controller_params_for,
    estimator_params_for,
)
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path, scenario_dir

GOLDEN_PATH = Path(__file__).resolve().parent / 'golden.json'

#: Faults of the supervised case: one of each kind the supervision tells apart, spread over the
#: paper scenario's motions and stops (tests/faults/fault_cases.py has them one at a time).
FAULTS: list[dict[str, Any]] = [
    {'t': 1.0, 'kind': 'nan', 'target': 'work_port/extend', 'duration_s': 0.1},
    {'t': 3.0, 'kind': 'spike', 'target': 'work_port/retract', 'duration_s': 0.3,
     'magnitude_pa': 5.0e6, 'every_s': 0.1},
    {'t': 4.9, 'kind': 'drop', 'target': 'estimate', 'duration_s': 0.5, 'fraction': 0.3,
     'seed': 1},
    {'t': 6.0, 'kind': 'stuck', 'target': 'work_port/extend', 'duration_s': 0.2},
    {'t': 7.0, 'kind': 'noise', 'target': 'work_port/extend', 'duration_s': 0.3,
     'std_pa': 2.0e6, 'seed': 3},
    {'t': 8.0, 'kind': 'delay', 'target': 'estimate', 'duration_s': 0.3, 'delay_s': 0.005},
    {'t': 10.5, 'kind': 'bias', 'target': 'work_port/retract', 'duration_s': 0.5,
     'offset_pa': 2.0e6},
    {'t': 12.5, 'kind': 'dropout', 'target': 'work_port/retract', 'duration_s': 0.2},
    {'t': 13.0, 'kind': 'reorder', 'target': 'estimate', 'duration_s': 0.3},
]

Columns = dict[str, list[Any]]


def _append_fields(columns: Columns, prefix: str, value: Any) -> None:
    for f in dataclasses.fields(value):
        columns.setdefault(f'{prefix}.{f.name}', []).append(getattr(value, f.name))


class RecordingEstimator(Estimator):
    """The estimator, keeping every estimate it returns."""

    columns: Columns

    def reset(self) -> None:
        super().reset()
        self.columns = {}

    def update(self, *args: Any, **kwargs: Any) -> Any:
        estimate = super().update(*args, **kwargs)
        _append_fields(self.columns, 'estimate', estimate)
        return estimate


class RecordingController(Controller):
    """The controller, keeping every output it returns."""

    columns: Columns

    def reset(self) -> None:
        super().reset()
        self.columns = {}

    def update(self, *args: Any, **kwargs: Any) -> Any:
        output = super().update(*args, **kwargs)
        _append_fields(self.columns, 'controller', output)
        return output


class RecordingSupervised(SupervisedController):
    """The supervised controller, keeping every output it returns."""

    columns: Columns

    def reset(self) -> None:
        super().reset()
        self.columns = {}

    def update(self, *args: Any, **kwargs: Any) -> Any:
        output = super().update(*args, **kwargs)
        _append_fields(self.columns, 'supervised', output)
        return output


def _record_columns(record: RunRecord) -> Columns:
    columns: Columns = {'record.t': list(record.t)}
    for table_name, table in (('signals', record.signals), ('estimator', record.estimator),
                              ('controller', record.controller)):
        for name, values in table.items():
            columns[f'record.{table_name}.{name}'] = list(values)
    return columns


def _closed_loop_case(mode: str) -> Columns:
    setup = LoopSetup.load()
    knobs = setup.shipped_knobs(mode)
    estimator = RecordingEstimator(estimator_params_for(setup.estimator_params, knobs))
    controller = RecordingController(controller_params_for(setup.controller_params, knobs))
    record = run_closed_loop(setup.scenario, plant_params=setup.plant_params,
                             estimator=estimator, controller=controller)
    return {**_record_columns(record), **estimator.columns, **controller.columns}


def _chain_case(scenario_path: Path) -> Columns:
    recorded: dict[str, Any] = {}

    class Est(RecordingEstimator):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            recorded['estimator'] = self

    class Sup(RecordingSupervised):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            recorded['supervised'] = self

    saved = faultloop.Estimator, faultloop.SupervisedController
    faultloop.Estimator, faultloop.SupervisedController = Est, Sup  # type: ignore[misc]
    try:
        run = faultloop.run_faulty_chain(load_scenario(scenario_path), mode='fuzzy_pd')
    finally:
        faultloop.Estimator, faultloop.SupervisedController = saved  # type: ignore[misc]
    columns = _record_columns(run.record)
    columns['run.reasons'] = list(run.reasons)
    columns['run.published'] = list(run.published.ravel())
    return {**columns, **recorded['estimator'].columns, **recorded['supervised'].columns}


def _faults_scenario(directory: Path) -> Path:
    document = yaml.safe_load(paper_scenario_path().read_text(encoding='utf-8'))
    document['name'] = 'paper_golden_faults'
    document['faults'] = FAULTS
    path = directory / 'paper_golden_faults.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False), encoding='utf-8')
    return path


def cases(directory: Path) -> Iterator[tuple[str, Callable[[], Columns]]]:
    """``(name, run)`` of every case; ``directory`` takes the faults' scenario file."""
    for mode in ('fuzzy_pd', 'pd', 'pressure_feedback', 'off'):
        yield f'paper_{mode}', lambda mode=mode: _closed_loop_case(mode)  # type: ignore[misc]
    yield 'noisy_fuzzy_pd_supervised', lambda: _chain_case(
        scenario_dir() / 'train_paper_light_noisy.yaml')
    yield 'faults_fuzzy_pd_supervised', lambda: _chain_case(_faults_scenario(directory))


def float_probe() -> str:
    """sha256 of this machine's rounding where the cores depend on it: a set of 3x3 float64
    matrix-vector and dot products through numpy (the estimator's error filter; OpenBLAS picks
    its kernel per CPU) and libm's exp, expm1, log, sqrt (the cores' math calls)."""
    rng = np.random.default_rng(20261217)
    matrices = rng.normal(size=(200, 3, 3)) * 10.0 ** rng.uniform(-3, 3, size=(200, 3, 3))
    vectors = rng.normal(size=(200, 3)) * 10.0 ** rng.uniform(-6, 3, size=(200, 3))
    out = [np.concatenate([a @ x, [a[0] @ x]]) for a, x in zip(matrices, vectors, strict=True)]
    scalars = rng.uniform(-30.0, 30.0, size=200).tolist()
    out.append(np.array([f(v) for v in scalars for f in (math.exp, math.expm1)]
                        + [f(abs(v) + 1e-3) for v in scalars for f in (math.log, math.sqrt)]))
    return hashlib.sha256(b''.join(a.tobytes() for a in out)).hexdigest()


def digest(columns: Columns) -> dict[str, dict[str, Any]]:
    """Per field: sha256 of the values (float64 bytes, or the strings joined), a sample."""
    out: dict[str, dict[str, Any]] = {}
    for name in sorted(columns):
        values = columns[name]
        if values and all(isinstance(v, str) for v in values):
            data = '\x1f'.join(values).encode()
            sample: list[Any] = list(dict.fromkeys(values))[:8]
        else:
            array = np.asarray([float(v) for v in values], dtype=np.float64)
            data = array.tobytes()
            picks = np.linspace(0, len(array) - 1, 9).round().astype(int) if len(array) else []
            sample = [[int(i), repr(float(array[i]))] for i in picks]
        out[name] = {'n': len(values), 'sha256': hashlib.sha256(data).hexdigest(),
                     'sample': sample}
    return out
