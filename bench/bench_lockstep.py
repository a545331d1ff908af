"""The recorded lockstep bringup against the middleware's own limit, measured in the same run.

1. Baseline: ``bench_dds.measure_latencies`` (imported, not copied): the seam's ring of three
   processes (ring3: three bare one-hop latencies, plant -> estimator -> controller -> plant, no
   work in the relays) and plain cyclonedds' two-hop ping-pong (raw), each its median.
2. ``boomstab bringup`` (lockstep, the paper scenario of seed Figure 14, fuzzy PD, recorded into
   an MCAP bag) on the DDS backend and, where a ROS 2 Python is found, on rclpy: the wall time
   of the whole bringup (start-up, loop, bag closed, metrics.json written) and of the plant's
   loop alone (its log line), the CPU each node's run used (its ``cpu ... in run`` line: every
   thread, DDS's too) per step.

Figures and targets (issue 13, target 2): real time = plant time / bringup wall time, at least
2; per-step wall time of the loop at most 1.5 x ring3's median. ``--profile``: every node's run
under cProfile (CPU time), the top entries of each printed (slower while profiled: figures of a
profiled run are not the targets').

ROS 2 Python: ``$BOOMSTAB_ROS_PYTHON`` (with ``$BOOMSTAB_ROS_MSGS_PREFIX``, as ``make`` sets
them), else ``.venv-ros`` of this tree. Usage::

    python bench/bench_lockstep.py [--backends dds rclpy] [--rounds 1000] [--profile]
"""

from __future__ import annotations

import argparse
import json
import os
import pstats
import random
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
sys.path.insert(0, str(BENCH))
import bench_dds  # noqa: E402  (bench/bench_dds.py: the one-hop and ring latencies)

PACKAGES = ('boomstab_middleware', 'boomstab_sim', 'boomstab_estimator', 'boomstab_controller',
            'boomstab_bringup')
NODES = ('plant_node', 'estimator_node', 'controller_node', 'recorder_node')
REAL_TIME_TARGET = 2.0  # [1] issue 13 target 2: plant time / wall time at least this (DDS)
RCLPY_REAL_TIME_TARGET = 1.0  # [1] issue 21: lockstep with recording at least 1x on rclpy
STEP_TARGET_HOPS = 1.5  # [1] issue 13 target 2: per-step time within 1.5 x three one-hop latencies
_CPU = re.compile(r'(\w+): cpu (?P<s>[0-9.]+) s in run')
_LOOP = re.compile(r'(?P<n>\d+) steps in (?P<s>[0-9.]+) s')


def ros_python() -> tuple[str, str] | None:
    """(python, msgs prefix) of a ROS 2 environment, or None."""
    python = os.environ.get('BOOMSTAB_ROS_PYTHON', '')
    prefix = os.environ.get('BOOMSTAB_ROS_MSGS_PREFIX', '')
    if not python:
        venv = REPO / '.venv-ros'
        python, prefix = str(venv / 'bin' / 'python'), str(venv)
    return (python, prefix) if Path(python).is_file() and Path(prefix).is_dir() else None


def backend_env(backend: str, prefix: str = '') -> dict[str, str]:
    """The environment of a bringup on ``backend`` with this tree's packages first."""
    env = {k: v for k, v in os.environ.items() if k != 'BOOMSTAB_MIDDLEWARE'}
    env['BOOMSTAB_REPORT_CPU'] = '1'  # each node's 'cpu ... in run' line
    site = [str(p) for p in Path(prefix).glob('lib/python3*/site-packages')] if prefix else []
    env['PYTHONPATH'] = os.pathsep.join([*site, *(str(REPO / p) for p in PACKAGES)])
    if prefix:
        env['LD_LIBRARY_PATH'] = os.pathsep.join(
            filter(None, [f'{prefix}/lib', env.get('LD_LIBRARY_PATH', '')]))
        env['AMENT_PREFIX_PATH'] = os.pathsep.join(
            filter(None, [prefix, env.get('AMENT_PREFIX_PATH', '')]))
    return env


# rclpy variants (A/B): how the nodes spin and whether they share one process.
RCLPY_VARIANTS = {
    'executor': ({'BOOMSTAB_RCLPY_SPIN': 'executor'}, ()),  # rclpy's SingleThreadedExecutor
    'lean': ({'BOOMSTAB_RCLPY_SPIN': 'lean'}, ()),  # one WaitSet, subscriptions taken directly
    'composed': ({'BOOMSTAB_RCLPY_SPIN': 'lean'}, ('--composed',)),  # one process, one executor
}


def run_bringup(python: str, backend: str, out: Path, env: dict[str, str], *,
                scenario: Path | None, profile: Path | None, timeout_s: float,
                extra: tuple[str, ...] = ()) -> dict[str, float]:
    """One recorded lockstep bringup; its figures (wall, loop, CPU per node or process)."""
    argv = [python, '-m', 'boomstab_bringup.bringup', '--backend', backend, '--out', str(out),
            '--controller', 'fuzzy_pd', '--domain-id', str(random.randint(1, 230)), '--quiet',
            *extra]
    if scenario is not None:
        argv += ['--scenario', str(scenario)]
    if profile is not None:
        env = {**env, 'BOOMSTAB_PROFILE_DIR': str(profile)}
    started = time.monotonic()
    done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=timeout_s,
                          check=False)
    wall = time.monotonic() - started
    if done.returncode != 0:
        raise RuntimeError(f'bringup on {backend} failed ({done.returncode}): '
                           f'{done.stderr.strip()[-2000:]}')
    metrics = json.loads((out / 'metrics.json').read_text(encoding='utf-8'))
    figures: dict[str, float] = {'process_wall_s': wall,
                                 'bringup_wall_s': float(metrics['bringup']['wall_s']),
                                 'messages': float(metrics['bringup']['recorded_messages'])}
    composed = '--composed' in extra
    for node in ('composed',) if composed else NODES:
        text = (out / 'logs' / f'{node}.log').read_text(encoding='utf-8', errors='replace')
        cpu = [float(m['s']) for m in _CPU.finditer(text)]
        figures[f'cpu_{node}_s'] = cpu[-1] if cpu else float('nan')
        if node in ('plant_node', 'composed'):
            loop = _LOOP.search(text)
            if loop is None:
                raise RuntimeError(f'no loop time in {out / "logs" / f"{node}.log"}')
            figures['steps'] = float(loop['n'])
            figures['loop_s'] = float(loop['s'])
    return figures


def print_profile(profile: Path, *, top: int) -> None:
    """The top entries (own CPU time) of each node's profile."""
    for node in NODES:
        path = profile / f'{node}.prof'
        if not path.is_file():
            print(f'  profile {node}: none written')
            continue
        stats = pstats.Stats(str(path))
        entries = sorted(stats.stats.items(), key=lambda item: item[1][2], reverse=True)  # type: ignore[attr-defined]
        total = stats.total_tt  # type: ignore[attr-defined]
        print(f'  profile {node}: {total:.2f} s CPU in run')
        for (filename, line, function), (_cc, calls, tottime, cumtime, _callers) in entries[:top]:
            where = filename.split('site-packages/')[-1].replace(str(REPO) + '/', '')
            print(f'    {100 * tottime / total:5.1f} %  {tottime:6.2f} s own  {cumtime:6.2f} s cum'
                  f'  {calls:7d} calls  {where}:{line}({function})')


def verdict(met: bool) -> str:
    return 'met' if met else 'MISSED'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--backends', nargs='+', choices=('dds', 'rclpy'),
                        default=['dds', 'rclpy'])
    parser.add_argument('--rounds', type=int, default=1000, help='latency rounds (baseline)')
    parser.add_argument('--scenario', type=Path, default=None,
                        help='scenario YAML (default: the paper profile)')
    parser.add_argument('--rclpy-variants', nargs='+', choices=tuple(RCLPY_VARIANTS),
                        default=list(RCLPY_VARIANTS),
                        help='rclpy runs, A/B: executor (rclpy\'s SingleThreadedExecutor), '
                             'lean (one wait set), composed (one process, lean)')
    parser.add_argument('--profile', action='store_true', help='cProfile every node (slower)')
    parser.add_argument('--top', type=int, default=8, help='profile entries per node')
    parser.add_argument('--out', type=Path, default=None, help='keep the runs here')
    parser.add_argument('--timeout', type=float, default=600.0, help='per bringup [s]')
    options = parser.parse_args()

    from boomstab_sim.core.scenario import load_scenario, paper_scenario_path  # noqa: PLC0415

    scenario_path = options.scenario or Path(paper_scenario_path())
    sim_s = load_scenario(scenario_path).duration_s
    load = os.getloadavg()
    print(f'machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} '
          f'{load[2]:.2f} at start')
    latencies = bench_dds.measure_latencies(options.rounds, random.randint(1, 230),
                                            kinds=('raw', 'ring3'))
    ring3_s = statistics.median(latencies['ring3'])
    raw_s = statistics.median(latencies['raw'])
    print(f'baseline_raw_round_trip_us: {raw_s * 1e6:.1f}  (plain cyclonedds, two hops, median)')
    print(f'baseline_ring3_us: {ring3_s * 1e6:.1f}  (three one-hop latencies of the seam, '
          f'median of {options.rounds})')
    step_target_us = STEP_TARGET_HOPS * ring3_s * 1e6
    print(f'baseline_ring3_real_time_ceiling: {1e-3 / ring3_s:.2f}  (1 ms steps at ring3 each)')

    ros = ros_python()
    work = options.out or Path(tempfile.mkdtemp(prefix='bench_lockstep_'))
    runs = [(backend, variant) for backend in options.backends
            for variant in (options.rclpy_variants if backend == 'rclpy' else ('',))]
    for backend, variant in runs:
        if backend == 'rclpy' and ros is None:
            print('rclpy: skipped, no ROS 2 Python (set BOOMSTAB_ROS_PYTHON and '
                  'BOOMSTAB_ROS_MSGS_PREFIX, or make ros-venv)')
            continue
        python, prefix = (sys.executable, '') if backend == 'dds' else ros  # type: ignore[misc]
        name = f'{backend}_{variant}' if variant else backend
        out = work / name
        profile = work / f'profile_{name}' if options.profile else None
        env_extra, extra = RCLPY_VARIANTS[variant] if variant else ({}, ())
        figures = run_bringup(python, backend, out, {**backend_env(backend, prefix), **env_extra},
                              scenario=options.scenario, profile=profile,
                              timeout_s=options.timeout, extra=extra)
        real_time = sim_s / figures['bringup_wall_s']
        loop_real_time = sim_s / figures['loop_s']
        step_us = figures['loop_s'] / figures['steps'] * 1e6
        target = RCLPY_REAL_TIME_TARGET if backend == 'rclpy' else REAL_TIME_TARGET
        print(f'{name}_bringup_wall_s: {figures["bringup_wall_s"]:.2f}  '
              f'({sim_s:g} s of plant time, {figures["messages"]:.0f} messages recorded)')
        print(f'{name}_real_time: {real_time:.2f}  target >= {target:g}: '
              f'{verdict(real_time >= target)}')
        print(f'{name}_loop_real_time: {loop_real_time:.2f}  (the plant loop alone)')
        print(f'{name}_step_us: {step_us:.1f}  target <= {step_target_us:.1f} '
              f'(1.5 x ring3): {verdict(step_us <= step_target_us)}  '
              f'ratio to ring3 {step_us / (ring3_s * 1e6):.2f}')
        cpu_total = 0.0
        for node in ('composed',) if '--composed' in extra else NODES:
            cpu = figures[f'cpu_{node}_s'] / figures['steps'] * 1e6
            cpu_total += cpu
            print(f'{name}_cpu_{node}_us_per_step: {cpu:.1f}')
        print(f'{name}_cpu_total_us_per_step: {cpu_total:.1f}')
        if profile is not None:
            print(f'{name}: profiled run (cProfile overhead: the figures above are not the '
                  'targets\')')
            print_profile(profile, top=options.top)
    load = os.getloadavg()
    print(f'machine: load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the end')
    print(f'runs in {work}')
    return 0  # a missed target is reported beside its figure, not an error


if __name__ == '__main__':
    sys.exit(main())
