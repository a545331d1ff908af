"""Measure the healthy rest behaviour of the work-port readings: the drift-at-rest envelope.

The drift-at-rest test of :mod:`boomstab_controller.core.supervision` lets each port's windowed
mean relax first-order from its value at arming toward a leak equilibrium in
[``rest_p_eq_low_pa``, ``rest_p_eq_high_pa``] with a time constant no shorter than
``rest_tau_min_s`` (:func:`~boomstab_controller.core.supervision.rest_envelope`).
This module measures, on healthy runs of the in-process lockstep chain (with the rest test
disabled, so that the runs are the healthy ones whatever the envelope):

- the highest windowed mean of a port at rest (the upper equilibrium must be at least this);
- the largest excursion of a windowed mean from its p0 while the port sits at the tank
  (:func:`tank_rest_excursion`: nothing relaxes there, so it is the transducer noise the band
  must cover);
- for a given ``p_eq_high`` and band, the longest time constant each direction admits
  (:func:`required_time_constants`, rise and fall): with a longer one a healthy port would
  have left the envelope, so ``rest_tau_min_s`` must be longer than neither;
- for a given :class:`SupervisionParams`, the smallest distance of a healthy mean from the
  envelope (:func:`envelope_slack`; negative is a false alarm).

``python -m boomstab_lab.rest_envelope --suite training`` prints them per run (modes
``off`` and ``fuzzy_pd``); the shipped thresholds were taken from the training suite and
checked on the evaluation suite (docs/faults.md).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, replace

import numpy as np

from boomstab_controller.core.supervision import SupervisionParams, rest_envelope
from boomstab_lab.experiments import suite_paths
from boomstab_lab.faultloop import healthy_runs

__all__ = ['RestTrace', 'envelope_slack', 'main', 'required_time_constants', 'rest_traces',
           'tank_rest_excursion']

_PA_PER_BAR = 1e5  # Pa/bar, definition
_PORTS = ('extend', 'retract')


@dataclass(frozen=True, kw_only=True)
class RestTrace:
    """One port's windowed means through one armed rest, as the supervision sees them.

    Attributes:
        port: ``'extend'`` or ``'retract'``.
        start_step: Step of the first full window (the envelope's t = 0).
        t_s: Time since ``start_step`` per mean (s), ``t_s[0] == 0``.
        mean_pa: The windowed mean of the published reading (Pa abs), ``mean_pa[0]`` is p0.
    """

    port: str
    start_step: int
    t_s: np.ndarray
    mean_pa: np.ndarray


def rest_traces(published: np.ndarray, u_valve: np.ndarray,
                params: SupervisionParams) -> list[RestTrace]:
    """The armed rests of a run, each port's windowed means (the monitor's arming rule).

    Step k is at rest when the valve command held over the last ``rest_settle_s`` (the
    commands of steps k-1, k-2, ...; 0 before step 0) stayed within ``rest_valve_max``; the
    first full window of ``rest_window_samples`` readings gives p0. A rest ends at the first
    step that is not at rest or whose reading is missing or not finite.

    Args:
        published: (n, 2) published readings (Pa abs, NaN where none).
        u_valve: (n,) valve command per step.
        params: The supervision thresholds (arming rule and window).
    """
    previous = np.concatenate(([0.0], np.asarray(u_valve, dtype=float)[:-1]))
    closed = np.abs(previous) <= params.rest_valve_max
    settle = params.steps(params.rest_settle_s)
    window = params.rest_window_samples
    dt = params.control_period_s
    traces: list[RestTrace] = []
    run = 0
    at_rest = np.zeros(len(previous), dtype=bool)
    for k, is_closed in enumerate(closed):
        run = run + 1 if is_closed else 0
        at_rest[k] = run > settle
    for column, port in enumerate(_PORTS):
        values = np.asarray(published[:, column], dtype=float)
        usable = at_rest & np.isfinite(values)
        k = 0
        n = len(values)
        while k < n:
            if not usable[k]:
                k += 1
                continue
            end = k
            while end < n and usable[end]:
                end += 1
            segment = values[k:end]
            if segment.size >= window + 1:
                means = np.convolve(segment, np.ones(window) / window, mode='valid')
                traces.append(RestTrace(port=port, start_step=k + window - 1,
                                        t_s=np.arange(means.size) * dt, mean_pa=means))
            k = end
    return traces


def required_time_constants(traces: list[RestTrace], *, p_eq_low_pa: float,
                            p_eq_high_pa: float, band_pa: float) -> tuple[float, float]:
    """The longest (rise, fall) time constants that keep every trace inside the envelope.

    ``inf`` where no trace ever left ``p0 +- band`` in that direction; 0 where a trace went
    beyond an equilibrium (more than ``band_pa`` above ``p_eq_high_pa`` after starting below
    it, or below ``p_eq_low_pa - band_pa``): no time constant admits it.
    """
    tau_rise = math.inf
    tau_fall = math.inf
    for trace in traces:
        p0 = float(trace.mean_pa[0])
        t = trace.t_s[1:]
        mean = trace.mean_pa[1:]
        rising = mean - band_pa > p0
        if rising.any():
            if p0 >= p_eq_high_pa:
                tau_rise = 0.0
            else:
                ratio = (p_eq_high_pa - (mean[rising] - band_pa)) / (p_eq_high_pa - p0)
                if (ratio <= 0).any():
                    tau_rise = 0.0
                else:
                    tau_rise = min(tau_rise, float(np.min(-t[rising] / np.log(ratio))))
        falling = mean + band_pa < p0
        if falling.any():
            ratio = ((mean[falling] + band_pa) - p_eq_low_pa) / (p0 - p_eq_low_pa)
            if (ratio <= 0).any():
                tau_fall = 0.0
            else:
                tau_fall = min(tau_fall, float(np.min(-t[falling] / np.log(ratio))))
    return tau_rise, tau_fall


def tank_rest_excursion(traces: list[RestTrace], *, p_tank_pa: float,
                        within_pa: float = 1.0e5) -> float:
    """The largest |mean - p0| (Pa) of the rests whose p0 is within ``within_pa`` of the tank.

    ``within_pa``: Pa, 1 bar (reasoning: a port that close to the tank has nothing to relax
    toward; the excursion is the transducer noise of the windowed mean).
    """
    excursion = 0.0
    for trace in traces:
        if abs(float(trace.mean_pa[0]) - p_tank_pa) <= within_pa:
            excursion = max(excursion, float(np.max(np.abs(trace.mean_pa - trace.mean_pa[0]))))
    return excursion


def envelope_slack(traces: list[RestTrace], params: SupervisionParams) -> float:
    """The smallest distance (Pa) of a windowed mean inside its envelope (< 0: an alarm)."""
    slack = math.inf
    for trace in traces:
        p0 = float(trace.mean_pa[0])
        for t, mean in zip(trace.t_s[1:], trace.mean_pa[1:], strict=True):
            lower, upper = rest_envelope(float(t), p0, params)
            slack = min(slack, upper - float(mean), float(mean) - lower)
    return slack


def main(argv: list[str] | None = None) -> int:
    """Print each healthy run's rest maxima, needed time constants and slack."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--suite', default='training', help='training or evaluation')
    args = parser.parse_args(argv)
    shipped = SupervisionParams()
    disabled = replace(shipped, rest_band_pa=1e12)  # Pa: the rest test never fires
    for path, _, mode, run in healthy_runs(suite_paths(args.suite), supervision=disabled):
        traces = rest_traces(run.published, run.u_valve, shipped)
        highest = max((float(np.max(tr.mean_pa)) for tr in traces), default=math.nan)
        tau_rise, tau_fall = required_time_constants(
            traces, p_eq_low_pa=shipped.rest_p_eq_low_pa,
            p_eq_high_pa=shipped.rest_p_eq_high_pa, band_pa=shipped.rest_band_pa)
        noise = tank_rest_excursion(traces, p_tank_pa=shipped.rest_p_eq_low_pa)
        slack = envelope_slack(traces, shipped)
        print(f'{path.stem:28s} {mode:8s} rests {len(traces) // 2:2d}  highest mean '
              f'{highest / _PA_PER_BAR:6.2f} bar  tank excursion {noise / _PA_PER_BAR:5.2f} '
              f'bar  tau admitted rise {tau_rise:6.3f} s fall {tau_fall:6.3f} s  '
              f'slack {slack / _PA_PER_BAR:6.2f} bar', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
