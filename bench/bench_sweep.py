"""Sweep throughput: samples per second of ``boomstab sweep`` on the paper scenario.

Issue 13, Sweeps: 10,000 samples of the paper scenario (each sample: off, pd, fuzzy_pd and
pressure_feedback on one variant of the shipped ranges) in under 10 minutes on this machine.
Measured in the same run:

- baseline: ``run_sweep(workers=1)``, every sample in this process, one after the other;
- the pool: ``run_sweep(workers=W)`` (default every core), the local ProcessPoolExecutor
  ``boomstab sweep`` uses, timed from submission to the last row (process start-up, numba
  cache loading and pickling included);
- where a sample's time goes: the paper scenario's plant alone through ``run_closed_loop``
  (no estimator, no controller) against one full mode run (plant, estimator, controller):
  the bound on what a batched compiled plant loop could gain (Amdahl: the estimator and the
  controller stay per sample in Python); and the compiled plant step alone (the numba
  ``advance`` called 15,000 times on the recorded commands, no Python loop body): the
  arithmetic a batched loop would still do per sample, projected to 10,000 samples.

Prints ``name: value`` lines, the pool's rate against the serial baseline, and the
extrapolated time for 10,000 samples beside the 10-minute target (met / MISSED).

Usage: python bench/bench_sweep.py [--serial N] [--pool N] [--workers W] [--seed S]
"""

from __future__ import annotations

import argparse
import resource
import time
from collections.abc import Sequence

from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.experiments import LoopSetup, run_knobs
from boomstab_lab.sweep import SweepJob, default_workers, run_sweep
from boomstab_lab.sweep_ranges import load_sweep_ranges
from boomstab_sim.core.integrator import advance
from boomstab_sim.core.params import pack_params
from boomstab_sim.core.plant import initial_state

TARGET_SAMPLES = 10_000  # issue 13: a 10,000-sample sweep of the paper scenario
TARGET_S = 600.0  # s, in under 10 minutes


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--serial', type=int, default=1,
                        help='samples run in this process (the baseline; default 1)')
    parser.add_argument('--pool', type=int, default=None,
                        help='samples run on the pool (default 2 per worker)')
    parser.add_argument('--workers', type=int, default=default_workers(),
                        help='pool processes (default every core)')
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args(argv)
    n_pool = args.pool if args.pool is not None else 2 * args.workers

    setup = LoopSetup.load()  # the paper scenario, the shipped parameter files
    ranges = load_sweep_ranges(scenario=setup.scenario, plant_params=setup.plant_params)
    job = SweepJob(setup=setup, scenario=setup.scenario, ranges=ranges, seed=args.seed)
    run_knobs(setup, setup.shipped_knobs('off'))  # warm-up: numba's cache, imports

    # The three in-process parts in CPU time (one thread: its wall time on an idle core).
    began = time.process_time()
    plant_only = run_closed_loop(setup.scenario, plant_params=setup.plant_params)
    t_plant = time.process_time() - began
    began = time.process_time()
    run_knobs(setup, setup.shipped_knobs('fuzzy_pd'))
    t_mode = time.process_time() - began
    plant_s = float(plant_only.t[-1])
    params = setup.scenario.plant_params(setup.plant_params)
    array = pack_params(params)
    commands = [float(u) for u in plant_only['u_valve'][:-1]]
    dt = float(plant_only.dt)
    state = initial_state(params)
    began = time.process_time()
    for u in commands:
        state = advance(state, u, array, dt, params.integrator_substeps,
                        params.integrator_jacobian_interval)
    t_kernel = time.process_time() - began

    began, cpu_began = time.perf_counter(), time.process_time()
    serial_rows = run_sweep(job, args.serial, workers=1)
    t_serial = time.perf_counter() - began
    cpu_serial = time.process_time() - cpu_began
    children_began = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    pool_rows = run_sweep(job, n_pool, workers=args.workers)
    t_pool = time.perf_counter() - began
    children = resource.getrusage(resource.RUSAGE_CHILDREN)  # the pool's processes have ended
    cpu_pool = (children.ru_utime + children.ru_stime
                - children_began.ru_utime - children_began.ru_stime)
    same = pool_rows[:len(serial_rows)] == serial_rows

    serial_rate = args.serial / t_serial
    pool_rate = n_pool / t_pool
    projected = TARGET_SAMPLES / pool_rate
    verdict = 'met' if projected <= TARGET_S else 'MISSED'
    batched_bound = t_mode / max(t_mode - t_plant, 1e-12)
    print(f'scenario: {setup.scenario.name} ({plant_s:g} s of plant time, 4 modes per sample)')
    print(f'plant alone (run_closed_loop, no estimator/controller), CPU: {t_plant:.3f} s '
          f'= {plant_s / t_plant:.1f} x real time')
    print(f'one mode run (plant + estimator + fuzzy PD), CPU: {t_mode:.3f} s '
          f'= {plant_s / t_mode:.1f} x real time')
    print(f'compiled plant step alone (numba advance x {len(commands)}), CPU: {t_kernel:.3f} s '
          f'= {plant_s / t_kernel:.1f} x real time')
    print(f'plant share of a mode run: {100 * t_plant / t_mode:.0f} %')
    kernel_floor = TARGET_SAMPLES * 4 * t_kernel / args.workers
    print(f'projected {TARGET_SAMPLES} samples with only the compiled plant running '
          f'({args.workers} workers): {kernel_floor:.0f} s = {kernel_floor / 60:.1f} min '
          f'(target < {TARGET_S / 60:.0f} min: {"met" if kernel_floor <= TARGET_S else "MISSED"})')
    print(f'batched plant bound (plant at zero cost, Amdahl): {batched_bound:.2f} x')
    print(f'serial samples: {args.serial}')
    print(f'serial (baseline) time: {t_serial:.2f} s')
    print(f'serial (baseline) rate: {serial_rate:.4g} samples/s')
    print(f'pool workers: {args.workers}')
    print(f'pool samples: {n_pool}')
    print(f'pool time: {t_pool:.2f} s')
    print(f'pool rate: {pool_rate:.4g} samples/s')
    print(f'pool / serial: {pool_rate / serial_rate:.2f} x')
    print(f'pool rows equal to serial rows: {same}')
    print(f'projected {TARGET_SAMPLES} samples: {projected:.0f} s = {projected / 60:.1f} min '
          f'(target < {TARGET_S / 60:.0f} min: {verdict})')
    print(f'speed-up still needed for the target: {max(projected / TARGET_S, 1.0):.1f} x')
    # CPU time is what a shared machine's load distorts least: the idle-machine estimate.
    cpu_per_sample = cpu_pool / n_pool
    idle = TARGET_SAMPLES * cpu_per_sample / args.workers
    print(f'serial CPU per sample: {cpu_serial / args.serial:.2f} s')
    print(f'pool CPU per sample (worker processes): {cpu_per_sample:.2f} s')
    print(f'projected {TARGET_SAMPLES} samples from CPU time on {args.workers} idle cores: '
          f'{idle:.0f} s = {idle / 60:.1f} min (target < {TARGET_S / 60:.0f} min: '
          f'{"met" if idle <= TARGET_S else "MISSED"})')


if __name__ == '__main__':
    main()
