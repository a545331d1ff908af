"""The rig case at 1 kHz (issue 21, target 1): estimator and controller against a driver stand-in.

``boomstab rig`` (boomstab_bringup/commands/rig.py): rig_driver publishes the two work-port
pressures (sensor-data QoS) and the operator command every 1 ms of wall clock from the paper
scenario; estimator_node and controller_node run in real time, recorder_node records. On the
DDS backend (this Python) and on rclpy (a ROS 2 Python, as bench_lockstep.py finds it), each
node a process, and on rclpy also with recorder, estimator and controller composed into one
process. Figures from each run's rig.json: periods missed (a sample whose valve command has not
come back to the driver within one period; target <= 0.1 %), latency from the sample's stamp to
its valve command's arrival at the driver (p50, p99: target < 1 ms), samples answered.

Baseline of the same run: the seam's bare round trip (DDS backend, two hops, median), the floor
under a latency that needs three hops (driver -> estimator -> controller -> driver) here.

Usage: python bench/bench_rig.py [--duration 6] [--backends dds rclpy rclpy_composed]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
import bench_dds  # noqa: E402  (the seam's round trip)
from bench_lockstep import backend_env, ros_python, verdict  # noqa: E402

MISSED_TARGET = 0.001  # [1] issue 21: at most 0.1 % of periods missed
P99_TARGET_S = 1e-3  # [s] issue 21: p99 latency under 1 ms
RUNS = {'dds': ('dds', ()), 'rclpy': ('rclpy', ()), 'rclpy_composed': ('rclpy', ('--composed',))}


def run_rig(name: str, out: Path, duration_s: float, timeout_s: float) -> dict[str, float]:
    """One ``boomstab rig`` run; its rig.json."""
    backend, extra = RUNS[name]
    if backend == 'dds':
        python, prefix = sys.executable, ''
    else:
        found = ros_python()
        if found is None:
            raise LookupError('no ROS 2 Python')
        python, prefix = found
    argv = [python, '-m', 'boomstab_bringup.cli', 'rig', '--backend', backend, '--out',
            str(out), '--duration', str(duration_s), '--domain-id',
            str(random.randint(1, 230)), *extra]
    done = subprocess.run(argv, env=backend_env(backend, prefix), capture_output=True,
                          text=True, timeout=timeout_s, check=False)
    if done.returncode != 0:
        raise RuntimeError(f'rig {name} failed ({done.returncode}): {done.stderr[-2000:]}')
    return json.loads((out / 'rig.json').read_text(encoding='utf-8'))  # type: ignore[no-any-return]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=6.0,
                        help='seconds of the paper scenario (default 6: extension and stop)')
    parser.add_argument('--backends', nargs='+', choices=tuple(RUNS), default=list(RUNS))
    parser.add_argument('--rounds', type=int, default=500, help='baseline round trips')
    parser.add_argument('--timeout', type=float, default=600.0, help='per run [s]')
    options = parser.parse_args()
    load = os.getloadavg()
    print(f'machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} '
          f'{load[2]:.2f} at start')
    seam = bench_dds.measure_latencies(options.rounds, random.randint(1, 230), kinds=('seam',))
    seam_s = statistics.median(seam['seam'])
    print(f'baseline_seam_round_trip_us: {seam_s * 1e6:.1f}  (DDS backend, two hops, median of '
          f'{options.rounds})')
    work = Path(tempfile.mkdtemp(prefix='bench_rig_'))
    for name in options.backends:
        try:
            summary = run_rig(name, work / name, options.duration, options.timeout)
        except LookupError:
            print(f'{name}: skipped, no ROS 2 Python (make ros-venv)')
            continue
        missed = float(summary['missed_fraction'])
        p99 = summary['latency_p99_s']
        p99_s = float('nan') if p99 is None else float(p99)
        print(f'rig_{name}_samples: {summary["samples"]}  answered {summary["answered"]}')
        print(f'rig_{name}_missed_percent: {100 * missed:.3f}  target <= '
              f'{100 * MISSED_TARGET:g}: {verdict(missed <= MISSED_TARGET)}')
        p50_s = float(summary['latency_p50_s'] or 'nan')
        print(f'rig_{name}_latency_p50_us: {p50_s * 1e6:.1f}  ratio to the seam round trip '
              f'{p50_s / seam_s:.2f}')
        print(f'rig_{name}_latency_p99_us: {p99_s * 1e6:.1f}  target < {P99_TARGET_S * 1e6:g}: '
              f'{verdict(p99_s < P99_TARGET_S)}')
    load = os.getloadavg()
    print(f'machine: load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the end')
    print(f'runs in {work}')
    return 0  # a missed target is reported beside its figure, not an error


if __name__ == '__main__':
    sys.exit(main())
