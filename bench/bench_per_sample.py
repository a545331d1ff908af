"""Per-sample cost of the estimator and the fuzzy PD controller through the nodes' call path.

Issue 20: estimator plus controller per sample, p99 at most 20 us (2 % of the 1 ms period).
The inputs are a recorded closed loop (paper scenario, fuzzy PD, shipped parameter files, in
process); fresh cores then re-run those 15,001 samples the way the nodes handle one step,
each timed with ``time.perf_counter_ns``:

- estimator_node: ``Estimator.update`` and the ``boomstab_msgs/Estimate`` it publishes;
- controller_node: the controller's input from that message, the supervised controller's
  update (sensor tests, fallback, blend, then the core) with the step's readings, and the
  ``ValveCommand`` and ``ControllerState`` messages.

Same-run baselines: the identical loop calling a no-op of the same signature (what the timing
itself costs, subtracted), and the same source run plain (``compiled=False``: the kernels in
the interpreter), whose ratio to the compiled run is printed.

Usage: python bench/bench_per_sample.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

from boomstab_controller.conversions import (
    controller_input_from_message,
    controller_state_message,
    valve_command_message,
)
from boomstab_controller.core import Controller
from boomstab_controller.core.supervision import SupervisedController, SupervisionParams
from boomstab_estimator.conversions import estimate_message
from boomstab_estimator.core import Estimator
from boomstab_lab.experiments import LoopSetup, run_knobs

PERIOD_S = 1e-3  # s, the control period (seed Section 7: 1 kHz)
TARGET_P99_S = 20e-6  # s, estimator + controller p99 (issue 20: 2 % of the period)


def _percentile(values: Sequence[int], q: float) -> float:
    ordered = sorted(values)
    return float(ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))])


def _timed(call: Callable[[int], Any], n: int) -> list[int]:
    times = []
    clock = time.perf_counter_ns
    for k in range(n):
        began = clock()
        call(k)
        times.append(clock() - began)
    return times


def _stats(times: Sequence[int], overhead_ns: float) -> tuple[float, float]:
    return statistics.median(times) - overhead_ns, _percentile(times, 0.99) - overhead_ns


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=3,
                        help='passes over the recorded samples (the times of all are pooled)')
    args = parser.parse_args(argv)

    setup = LoopSetup.load()
    record = run_knobs(setup, setup.shipped_knobs('fuzzy_pd'))
    t = [float(v) for v in record.t]
    stamps = [round(v / PERIOD_S) * 1_000_000 for v in t]
    p_we = [float(v) for v in record['p_work_extend']]
    p_wr = [float(v) for v in record['p_work_retract']]
    u_op = [float(v) for v in record['u_operator']]
    u_valve = [float(v) for v in record['u_valve']]
    n = len(t)
    mode = setup.controller_params.mode

    def noop(k: int) -> None:
        return None

    def run(compiled: bool) -> tuple[list[int], list[int], list[int]]:
        baseline: list[int] = []
        estimator_times: list[int] = []
        controller_times: list[int] = []
        for _ in range(args.repeats):
            baseline += _timed(noop, n)
            estimator = Estimator(setup.estimator_params, compiled=compiled)
            messages: list[Any] = [None] * n

            def estimate(k: int, estimator: Estimator = estimator,
                         messages: list[Any] = messages) -> None:
                previous = u_valve[k - 1] if k else 0.0
                result = estimator.update(t[k], p_we[k], p_wr[k], u_op[k], previous)
                messages[k] = estimate_message(stamps[k], result)

            estimator_times += _timed(estimate, n)
            supervised = SupervisedController(
                Controller(setup.controller_params, compiled=compiled),
                SupervisionParams(control_period_s=PERIOD_S, max_input_age_s=PERIOD_S))

            def control(k: int, supervised: SupervisedController = supervised,
                        messages: list[Any] = messages) -> None:
                message = messages[k]
                output = supervised.update(
                    t[k], u_op[k], controller_input_from_message(message),
                    rejected_samples=int(message.rejected_samples), pressures=(p_we[k], p_wr[k]))
                valve_command_message(stamps[k], output, mode=mode)
                controller_state_message(stamps[k], output)

            controller_times += _timed(control, n)
        return baseline, estimator_times, controller_times

    print(f'samples: {n} x {args.repeats} (paper scenario, fuzzy PD, shipped files); '
          'shared machine, loaded by other work: compare the ratios, not the absolute times')
    results = {}
    for compiled in (False, True):
        baseline, estimator_times, controller_times = run(compiled)
        overhead = statistics.median(baseline)
        both = [a + b for a, b in zip(estimator_times, controller_times, strict=True)]
        results[compiled] = {
            'estimator': _stats(estimator_times, overhead),
            'controller': _stats(controller_times, overhead),
            'estimator + controller': _stats(both, 2 * overhead)}
        print(f'timing loop baseline median ({"compiled" if compiled else "plain"} run): '
              f'{overhead / 1e3:.2f} us (subtracted below)')
    for name in ('estimator', 'controller', 'estimator + controller'):
        plain_median, plain_p99 = results[False][name]
        median, p99 = results[True][name]
        print(f'{name} (node call path) median: {median / 1e3:.1f} us, p99: {p99 / 1e3:.1f} us;'
              f' same source plain: median {plain_median / 1e3:.1f} us, p99 '
              f'{plain_p99 / 1e3:.1f} us (compiled {plain_median / median:.1f}x faster)')
    p99 = results[True]['estimator + controller'][1] * 1e-9
    verdict = 'met' if p99 <= TARGET_P99_S else 'MISSED'
    print(f'estimator + controller p99: {p99 * 1e6:.1f} us = {100 * p99 / PERIOD_S:.1f} % of '
          f'the period (target <= {TARGET_P99_S * 1e6:.0f} us: {verdict})')


if __name__ == '__main__':
    main()
