"""Per-sample cost of the estimator and the fuzzy PD controller against the 1 ms period.

Issue 13, target 4: the estimator's and the controller's update each answer within 5 % of the
1 ms control period at the 99th percentile. The inputs are a recorded closed loop (paper
scenario, fuzzy PD, shipped parameter files, in process); fresh cores then re-run those 15,001
samples and every ``update`` call is timed with ``time.perf_counter_ns``. Baseline of the same
run: the identical loop calling a no-op of the same signature (what the timing itself costs),
so ``net`` = measured minus that loop's median.

Prints ``name: value`` lines (microseconds) and each p99 as a fraction of the period, with the
target beside it.

Usage: python bench/bench_per_sample.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

from boomstab_controller.core import Controller
from boomstab_controller.core.params import ControllerParams
from boomstab_estimator.core import Estimator
from boomstab_lab.experiments import LoopSetup, run_knobs

PERIOD_S = 1e-3  # s, the control period (seed Section 7: 1 kHz)
TARGET_FRACTION = 0.05  # p99 at most 5 % of the period (issue 13, target 4)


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


def _report(name: str, times: Sequence[int], overhead_ns: float) -> None:
    median = statistics.median(times) - overhead_ns
    p99 = _percentile(times, 0.99) - overhead_ns
    fraction = p99 * 1e-9 / PERIOD_S
    verdict = 'met' if fraction <= TARGET_FRACTION else 'MISSED'
    print(f'{name} median: {median / 1e3:.1f} us')
    print(f'{name} p99: {p99 / 1e3:.1f} us = {100 * fraction:.1f} % of the period '
          f'(target <= {100 * TARGET_FRACTION:.0f} %: {verdict})')


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=3,
                        help='passes over the recorded samples (the times of all are pooled)')
    args = parser.parse_args(argv)

    setup = LoopSetup.load()
    record = run_knobs(setup, setup.shipped_knobs('fuzzy_pd'))
    t = [float(v) for v in record.t]
    p_we = [float(v) for v in record['p_work_extend']]
    p_wr = [float(v) for v in record['p_work_retract']]
    u_op = [float(v) for v in record['u_operator']]
    u_valve = [float(v) for v in record['u_valve']]
    n = len(t)
    controller_params: ControllerParams = setup.controller_params
    estimates: list[Any] = [None] * n

    def noop(k: int) -> None:
        return None

    baseline: list[int] = []
    estimator_times: list[int] = []
    controller_times: list[int] = []
    for _ in range(args.repeats):
        baseline += _timed(noop, n)
        estimator = Estimator(setup.estimator_params)

        def estimate(k: int, estimator: Estimator = estimator) -> None:
            previous = u_valve[k - 1] if k else 0.0
            estimates[k] = estimator.update(t[k], p_we[k], p_wr[k], u_op[k], previous)

        estimator_times += _timed(estimate, n)
        controller = Controller(controller_params)

        def control(k: int, controller: Controller = controller) -> None:
            controller.update(t[k], u_op[k], estimates[k])

        controller_times += _timed(control, n)
    overhead = statistics.median(baseline)
    print(f'samples: {n} x {args.repeats} (paper scenario, fuzzy PD, shipped files)')
    print(f'timing loop baseline median: {overhead / 1e3:.2f} us (subtracted below)')
    _report('estimator update', estimator_times, overhead)
    _report('controller update', controller_times, overhead)
    both = [a + b for a, b in zip(estimator_times, controller_times, strict=True)]
    _report('estimator + controller', both, 2 * overhead)


if __name__ == '__main__':
    main()
