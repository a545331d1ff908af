"""Resident size of the recorder and every node over a long lockstep bringup (issue 13, target 6).

A scenario of ``--minutes`` of plant time made of the paper's Figure 14 profile (15 s, from
``config/scenarios/paper.yaml``) repeated back to back, written to a temporary file; the
recorded lockstep bringup (fuzzy PD, DDS backend unless ``--backend rclpy``) runs it while a
thread reads ``VmRSS`` from ``/proc/<pid>/status`` of each node process every ``--period`` s
(``bench/procwatch.py``), with the plant time the recorder last reported (its log).

Printed per process: the peak resident size up to 1 minute of plant time, the peak over the
whole run, their ratio; target (issue 13): within 10 % (ratio <= 1.10), met/MISSED. The target
is for 10 minutes (``--minutes 10``); the default is shorter so that the bench finishes in under
4 minutes here, and says so: the figure is then the one measured at that span.

Usage::

    python bench/bench_memory.py [--minutes 10] [--backend dds|rclpy] [--period 1.0]
"""

from __future__ import annotations

import argparse
import os
import random
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from bench_lockstep import backend_env, ros_python  # noqa: E402
from procwatch import ProcessWatch  # noqa: E402

TARGET_RATIO = 1.10  # [1] issue 13 target 6: peak at the end within 10 % of the peak at 1 minute
TARGET_MINUTES = 10.0  # [min] of plant time the target is stated for
DEFAULT_MINUTES = 1.5  # [min] default span, for < 4 min on this machine idle (issue 13 measured
#                        the loop at 0.41x real time idle before this bench; 0.12x under load 8-17)
FIRST_MINUTE_S = 60.0  # [s] of plant time: "at 1 minute"
_PROGRESS = re.compile(r'progress t=(?P<t>[-0-9.e]+) ')


def long_scenario(minutes: float, path: Path) -> tuple[Path, int]:
    """The paper profile repeated to cover ``minutes`` of plant time; (file, repetitions)."""
    from boomstab_sim.core.scenario import load_scenario, paper_scenario_path  # noqa: PLC0415

    paper = load_scenario(paper_scenario_path())
    repeats = max(1, round(minutes * 60.0 / paper.duration_s))
    lines = [f'# seed Figure 14 (config/scenarios/paper.yaml) {repeats} times back to back',
             f'name: paper_x{repeats}', f'duration_s: {paper.duration_s * repeats!r}',
             'command:']
    for k in range(repeats):
        offset = k * paper.duration_s
        lines += [f'  - {{t: {step.t + offset!r}, u: {step.u!r}}}' for step in paper.command]
    lines += [f'mass_scale: {paper.mass_scale!r}', f'seed: {paper.seed}']
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path, repeats


class PlantClock:
    """The plant time the recorder last reported (its ``progress t=`` lines in its log)."""

    def __init__(self, log: Path) -> None:
        self.log = log

    def now_s(self) -> float | None:
        try:
            with self.log.open('rb') as handle:
                handle.seek(0, os.SEEK_END)
                handle.seek(max(0, handle.tell() - 4096))
                tail = handle.read().decode(errors='replace')
        except OSError:
            return None
        found = _PROGRESS.findall(tail)
        return float(found[-1]) if found else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=DEFAULT_MINUTES,
                        help=f'plant time [min] (target stated for {TARGET_MINUTES:g}; '
                             f'default {DEFAULT_MINUTES:g})')
    parser.add_argument('--backend', choices=('dds', 'rclpy'), default='dds')
    parser.add_argument('--period', type=float, default=1.0, help='RSS sampling period [s]')
    parser.add_argument('--out', type=Path, default=None, help='keep the run here')
    options = parser.parse_args()
    if options.minutes * 60.0 <= FIRST_MINUTE_S:
        parser.error('--minutes: must be more than 1 (the first minute is the reference)')

    work = options.out or Path(tempfile.mkdtemp(prefix='bench_memory_'))
    work.mkdir(parents=True, exist_ok=True)
    scenario, repeats = long_scenario(options.minutes, work / 'long.yaml')
    plant_s = repeats * 15.0
    load = os.getloadavg()
    print(f'machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} '
          f'{load[2]:.2f} at start')
    print(f'scenario: paper profile x{repeats} = {plant_s:g} s of plant time '
          f'({plant_s / 60:g} min), {options.backend} backend, lockstep, recorded')
    if plant_s / 60.0 < TARGET_MINUTES:
        print(f'note: shorter than the target\'s {TARGET_MINUTES:g} minutes (default, to finish '
              'in < 4 min): the ratio below is the one measured at this span; '
              f'--minutes {TARGET_MINUTES:g} for the target\'s')
    if options.backend == 'rclpy':
        ros = ros_python()
        if ros is None:
            print('rclpy: no ROS 2 Python (BOOMSTAB_ROS_PYTHON / .venv-ros)')
            return 1
        python, prefix = ros
    else:
        python, prefix = sys.executable, ''
    out = work / 'run'
    argv = [python, '-m', 'boomstab_bringup.bringup', '--backend', options.backend,
            '--scenario', str(scenario), '--out', str(out), '--controller', 'fuzzy_pd',
            '--domain-id', str(random.randint(1, 230)), '--quiet']
    started = time.monotonic()
    bringup = subprocess.Popen(argv, env=backend_env(options.backend, prefix),
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    clock = PlantClock(out / 'logs' / 'recorder_node.log')
    watch = ProcessWatch(bringup.pid, period_s=options.period)
    plant_times: list[tuple[float, float | None]] = []  # (wall s of the watch, plant s)
    stop = threading.Event()

    def follow() -> None:
        while not stop.is_set():
            plant_times.append((time.monotonic() - watch.started, clock.now_s()))
            stop.wait(options.period)

    follower = threading.Thread(target=follow, daemon=True)
    follower.start()
    output, _ = bringup.communicate()
    stop.set()
    follower.join()
    nodes = watch.stop()
    wall = time.monotonic() - started
    if bringup.returncode != 0:
        print(f'bringup failed ({bringup.returncode}):\n{output[-3000:]}')
        return 1
    print(f'bringup_wall_s: {wall:.1f}')

    def plant_time_at(wall_s: float) -> float | None:
        known = [t for w, t in plant_times if w <= wall_s and t is not None]
        return known[-1] if known else None

    worst = 0.0
    for name in ('recorder_node', 'plant_node', 'estimator_node', 'controller_node'):
        node = nodes.get(name)
        if node is None or not node.rss:
            print(f'{name}: no samples')
            continue
        first = [rss for w, rss in node.rss
                 if (t := plant_time_at(w)) is None or t <= FIRST_MINUTE_S]
        peak_1 = max(first) if first else node.rss[0][1]
        peak_end = max(rss for _, rss in node.rss)
        ratio = peak_end / peak_1
        worst = max(worst, ratio)
        print(f'{name}_rss_peak_1min_mib: {peak_1 / 1024:.1f}')
        print(f'{name}_rss_peak_end_mib: {peak_end / 1024:.1f}  ({len(node.rss)} samples)')
        print(f'{name}_rss_ratio: {ratio:.3f}  target <= {TARGET_RATIO:.2f} at '
              f'{plant_s / 60:g} min: {"met" if ratio <= TARGET_RATIO else "MISSED"}')
    print(f'rss_ratio_worst: {worst:.3f}  target <= {TARGET_RATIO:.2f} at {plant_s / 60:g} min: '
          f'{"met" if worst <= TARGET_RATIO else "MISSED"}')
    load = os.getloadavg()
    print(f'machine: load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the end')
    return 0


if __name__ == '__main__':
    sys.exit(main())
