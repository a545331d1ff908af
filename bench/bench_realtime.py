"""Real time at 1 kHz (issue 13, target 1): deadline misses and command latency per backend.

Runs ``boomstab bringup --realtime`` (plant on the wall clock, estimator, fuzzy PD controller,
recorder: four processes) on the paper scenario, once on the ROS-free DDS backend (this
Python) and once on rclpy (a ROS 2 Python: ``--ros-python``, ``$BOOMSTAB_ROS_PYTHON``,
``.venv-ros/bin/python``; skipped, saying so, where there is none), and prints from each run's
metrics.json ``realtime`` block (the plant's own accounting, boomstab_sim.core.deadlines):
periods, deadline misses and their fraction (target <= 0.1 %), p99 command latency (target
< 1 ms) and wall time per plant time, each with ``met`` / ``MISSED``.

Baseline of the same run, per backend: the bare one-hop round trip of that middleware (a
ValveCommand to an echo process and back, through the same seam the nodes use, back to back,
``--rounds``): the floor under a command latency, which needs three hops and two cores' work.

What limits it: the CPU time each node process spends per period during the loop (sampled from
/proc while the run goes; the loop starts when the recorder reports its first step), against
the period. ``--profile NODE`` also runs that node under cProfile (CPU time) and prints its top
entries. ``--sweep``: where a backend misses at 1 ms, re-run the paper scenario (its first 2 s,
or 400 periods where those are longer) at longer control periods (plant and controller
``control_period_s``: 2, 5, 10, 20 ms) and print the highest rate that met both limits (misses
<= 0.1 %, p99 < 1 ms), and the highest that met the miss limit alone.

Default: the first 6 s of the paper scenario (the extension start at 2 s and its stop at 5 s),
no sweep: 139-148 s for both backends measured on the shared 2-core machine at load average
6-9; ``--full`` runs all 15 s; ``--sweep`` adds 4 runs per backend (1-2 min each backend).

Usage: python bench/bench_realtime.py [--full | --duration S] [--backends dds,rclpy]
       [--ros-python PATH] [--sweep] [--profile plant_node] [--rounds N]
"""

from __future__ import annotations

import argparse
import json
import os
import pstats
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from boomstab_sim.core.deadlines import percentile
from boomstab_sim.core.scenario import paper_scenario_path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('boomstab_middleware', 'boomstab_sim', 'boomstab_estimator', 'boomstab_controller',
            'boomstab_bringup')
NODES = ('plant_node', 'estimator_node', 'controller_node', 'recorder_node')
NODE_MODULES = {'plant_node': 'boomstab_sim.plant_node',
                'estimator_node': 'boomstab_estimator.estimator_node',
                'controller_node': 'boomstab_controller.controller_node',
                'recorder_node': 'boomstab_bringup.recorder_node'}
PERIOD_S = 1e-3  # s, the control period (seed Section 7: 1 kHz)
TARGET_MISS_FRACTION = 1e-3  # at most 0.1 % of periods missed (issue 13, target 1)
TARGET_P99_S = 1e-3  # p99 command latency under 1 ms (issue 13, target 1)
TARGET_WALL_PER_PLANT = 1.001  # real time: the schedule slips by at most 0.1 % (the misses')
SWEEP_PERIODS_S = (2e-3, 5e-3, 10e-3, 20e-3)  # s, tried in order until one meets both limits
SWEEP_DURATION_S = 2.0  # s of the paper scenario per sweep run at least (standstill, 2 s start)
SWEEP_MIN_PERIODS = 400  # periods per sweep run at least (20 ms: 8 s of the scenario)
CLK_TCK = os.sysconf('SC_CLK_TCK')


def mark(met: bool) -> str:
    return 'met' if met else 'MISSED'


def load_average() -> str:
    one, five, _ = os.getloadavg()
    return f'{one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores'


# -- backends ------------------------------------------------------------------------------
@dataclass
class Backend:
    name: str
    python: str
    env: dict[str, str]


def ros_backend(explicit: str | None) -> Backend | str:
    """The rclpy backend's Python and environment, or why there is none."""
    candidates = [explicit, os.environ.get('BOOMSTAB_ROS_PYTHON'),
                  str(REPO / '.venv-ros' / 'bin' / 'python')]
    python = next((c for c in candidates if c and Path(c).is_file()), None)
    if python is None:
        return 'no ROS 2 Python (.venv-ros not built; make ros-venv, or --ros-python PATH)'
    prefix = os.environ.get('BOOMSTAB_ROS_MSGS_PREFIX') or str(
        Path(python).resolve().parents[1] / 'boomstab_msgs')
    env = {k: v for k, v in os.environ.items() if k != 'BOOMSTAB_MIDDLEWARE'}
    sites = [str(p) for p in Path(prefix).glob('lib/python3*/site-packages')]
    env['PYTHONPATH'] = os.pathsep.join([*sites, *(str(REPO / p) for p in PACKAGES)])
    env['LD_LIBRARY_PATH'] = os.pathsep.join(filter(None, [f'{prefix}/lib',
                                                           env.get('LD_LIBRARY_PATH', '')]))
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(filter(None, [prefix,
                                                             env.get('AMENT_PREFIX_PATH', '')]))
    env['BOOMSTAB_MIDDLEWARE'] = 'rclpy'
    probe = subprocess.run([python, '-c', 'import rclpy, rosbags, numba, boomstab_msgs.msg'],
                           env=env, capture_output=True, text=True, check=False)
    if probe.returncode != 0:
        last = (probe.stderr.strip().splitlines() or ['?'])[-1]
        return f'{python} cannot run the nodes on rclpy ({last})'
    return Backend('rclpy', python, env)


def dds_backend() -> Backend:
    return Backend('dds', sys.executable, {**os.environ, 'BOOMSTAB_MIDDLEWARE': 'dds'})


# -- the bare one-hop round trip (baseline) ------------------------------------------------
class _Echo:
    """Answers every ValveCommand on /bench/ping with itself on /bench/pong (source 255 stops)."""

    def __init__(self, node: Any) -> None:
        from boomstab_middleware import DEFAULT_QOS, message_type  # noqa: PLC0415

        self.node = node
        valve = message_type('boomstab_msgs/msg/ValveCommand')
        self.pub = node.create_publisher(valve, '/bench/pong', DEFAULT_QOS)
        self.done = False
        node.create_subscription(valve, '/bench/ping', self._on_ping, DEFAULT_QOS)

    def _on_ping(self, msg: Any) -> None:
        self.pub.publish(msg)
        self.done = self.done or int(msg.source) == 255

    def run(self) -> int:
        while not self.done and self.node.ok():
            self.node.spin_once(0.1)
        time.sleep(0.2)  # let the reliable writer deliver the stop marker
        return 0


class _Ping:
    """Sends ROUNDS ValveCommands one at a time, each after the previous answer; prints JSON."""

    rounds = 0

    def __init__(self, node: Any) -> None:
        from boomstab_middleware import DEFAULT_QOS, message_type  # noqa: PLC0415

        self.node = node
        self.valve = message_type('boomstab_msgs/msg/ValveCommand')
        self.pub = node.create_publisher(self.valve, '/bench/ping', DEFAULT_QOS)
        self.answers = 0
        self.sub = node.create_subscription(self.valve, '/bench/pong', self._on_pong,
                                            DEFAULT_QOS)

    def _on_pong(self, msg: Any) -> None:
        self.answers += 1

    def _spin_until(self, count: int, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while self.answers < count and self.node.ok() and time.monotonic() < deadline:
            self.node.spin_once(0.05)

    def run(self) -> int:
        from boomstab_middleware.waiting import wait_for_subscribers  # noqa: PLC0415

        wait_for_subscribers(self.node, self.pub, timeout_sec=30.0)
        deadline = time.monotonic() + 30.0
        while self.node.count_publishers('/bench/pong') < 1 and time.monotonic() < deadline:
            self.node.spin_once(0.05)
        times = []
        clock = time.perf_counter
        for k in range(self.rounds + 1):  # the first round (a match still settling) is dropped
            msg = self.valve()
            msg.command = 0.5
            msg.source = 1
            started = clock()
            self.pub.publish(msg)
            self._spin_until(k + 1, 5.0)
            times.append(clock() - started)
        stop = self.valve()
        stop.source = 255
        self.pub.publish(stop)
        self._spin_until(self.rounds + 2, 2.0)
        print(json.dumps(times[1:]), flush=True)
        return 0


def hop_round_trip(backend: Backend, rounds: int, domain: int) -> list[float]:
    """Round-trip times [s] of the bare one hop there and back on ``backend``."""
    env = {**backend.env, 'ROS_DOMAIN_ID': str(domain)}
    echo = subprocess.Popen([backend.python, __file__, '--role', 'echo'], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        ping = subprocess.run([backend.python, __file__, '--role', 'ping', '--rounds',
                               str(rounds)], env=env, capture_output=True, text=True,
                              timeout=180, check=False)
    finally:
        try:
            echo.wait(timeout=10)
        except subprocess.TimeoutExpired:
            echo.kill()
            echo.wait()
    if ping.returncode != 0:
        raise RuntimeError(f'{backend.name} ping failed: {ping.stderr.strip()[-400:]}')
    return [float(t) for t in json.loads(ping.stdout.strip().splitlines()[-1])]


# -- one bringup run -----------------------------------------------------------------------
@dataclass
class RunResult:
    metrics: dict[str, Any]
    wall_s: float
    loop_cpu_s: dict[str, float] = field(default_factory=dict)  # node -> CPU s in the loop
    profile: Path | None = None


def scenario_file(duration_s: float, folder: Path) -> Path:
    """The paper scenario (Figure 14), cut to its first ``duration_s`` seconds."""
    data = yaml.safe_load(Path(paper_scenario_path()).read_text(encoding='utf-8'))
    data['duration_s'] = float(duration_s)
    data['command'] = [point for point in data['command'] if point['t'] < duration_s]
    path = folder / f'paper_{duration_s:g}s.yaml'
    path.write_text(yaml.safe_dump(data), encoding='utf-8')
    return path


def _node_processes(parent: int) -> dict[str, int]:
    pids = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text().rsplit(') ', 1)[1].split()
            args = (entry / 'cmdline').read_bytes().decode(errors='replace').split('\0')
        except (OSError, IndexError):
            continue
        if int(stat[1]) != parent:
            continue
        for node, module in NODE_MODULES.items():
            if module in args:
                pids[node] = int(entry.name)
    return pids


def _cpu_s(pid: int) -> float | None:
    try:
        stat = Path(f'/proc/{pid}/stat').read_text().rsplit(') ', 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(stat[11]) + int(stat[12])) / CLK_TCK  # utime + stime


def _loop_started(out: Path) -> bool:
    log = out / 'logs' / 'recorder_node.log'
    try:
        return 'progress t=0' in log.read_text(encoding='utf-8', errors='replace')
    except OSError:
        return False


def run_bringup(backend: Backend, *, scenario: Path, out: Path, realtime: bool,
                period_s: float = PERIOD_S, profile: str | None = None) -> RunResult:
    """One recorded bringup on ``backend``; the loop's CPU per node sampled from /proc."""
    shutil.rmtree(out, ignore_errors=True)
    env = {**backend.env, 'ROS_DOMAIN_ID': str(random.randint(1, 230))}
    profile_dir = out.parent / f'{out.name}_profile'
    if profile:
        shutil.rmtree(profile_dir, ignore_errors=True)
        profile_dir.mkdir(parents=True)
        env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(REPO / 'bench' / 'rt_profile'),
                                                          env.get('PYTHONPATH', '')]))
        env.update(BOOMSTAB_RT_PROFILE_DIR=str(profile_dir), BOOMSTAB_RT_PROFILE='cprofile',
                   BOOMSTAB_RT_PROFILE_NODE=NODE_MODULES[profile])
    argv = [backend.python, '-m', 'boomstab_bringup.bringup', '--backend', backend.name,
            '--controller', 'fuzzy_pd', '--scenario', str(scenario), '--out', str(out),
            '--quiet']
    if realtime:
        argv.append('--realtime')
    if period_s != PERIOD_S:
        argv += ['--param', f'plant_node:control_period_s:={period_s!r}',
                 '--param', f'controller_node:control_period_s:={period_s!r}']
    started = time.monotonic()
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    at_start: dict[str, float] = {}
    last: dict[str, float] = {}
    pids: dict[str, int] = {}
    while proc.poll() is None:
        if len(pids) < len(NODES):
            pids.update(_node_processes(proc.pid))
        for node, pid in pids.items():
            cpu = _cpu_s(pid)
            if cpu is not None:
                last[node] = cpu
        if not at_start and _loop_started(out):
            at_start = dict(last)
        time.sleep(0.1)
    _, stderr = proc.communicate()
    wall_s = time.monotonic() - started
    if proc.returncode != 0:
        raise RuntimeError(f'{backend.name} bringup failed ({proc.returncode}): '
                           f'{stderr.strip()[-800:]}')
    metrics = json.loads((out / 'metrics.json').read_text(encoding='utf-8'))
    loop_cpu = {node: last[node] - at_start[node] for node in last if node in at_start}
    prof = next(profile_dir.glob('*.prof'), None) if profile else None
    return RunResult(metrics=metrics, wall_s=wall_s, loop_cpu_s=loop_cpu, profile=prof)


# -- report --------------------------------------------------------------------------------
def limits_met(block: dict[str, Any]) -> bool:
    p99 = block.get('latency_p99_s')
    return (block.get('miss_fraction', 1.0) <= TARGET_MISS_FRACTION
            and p99 is not None and p99 < TARGET_P99_S)


def report_run(name: str, result: RunResult, hop: list[float]) -> bool:
    block = result.metrics['realtime']
    if 'error' in block:
        print(f'{name}.error: {block["error"]}')
        return False
    p50, p99, worst = (block[f'latency_{q}_s'] for q in ('p50', 'p99', 'max'))
    hop_p50, hop_p99 = percentile(sorted(hop), 50.0), percentile(sorted(hop), 99.0)
    ms = 1e3
    print(f'{name}.periods: {block["periods"]}')
    print(f'{name}.misses: {block["misses"]} ({block["unanswered"]} never answered, '
          f'{block["late_received"]} late)')
    print(f'{name}.miss_fraction: {block["miss_fraction"]:.4f} (target <= '
          f'{TARGET_MISS_FRACTION}: {mark(block["miss_fraction"] <= TARGET_MISS_FRACTION)})')
    if p99 is None:
        print(f'{name}.latency_p99_ms: none (no command answered; target < 1: MISSED)')
    else:
        print(f'{name}.latency_p50_ms: {p50 * ms:.3f}')
        print(f'{name}.latency_p99_ms: {p99 * ms:.3f} (target < {TARGET_P99_S * ms:g}: '
              f'{mark(p99 < TARGET_P99_S)})')
        print(f'{name}.latency_max_ms: {worst * ms:.3f}')
    ratio = block['wall_per_plant']
    print(f'{name}.wall_per_plant: {ratio:.3f} (loop wall time / plant time; target <= '
          f'{TARGET_WALL_PER_PLANT}: {mark(ratio <= TARGET_WALL_PER_PLANT)}; '
          f'{block["slipped_periods"]} periods slipped, {block["slip_s"]:.2f} s)')
    print(f'{name}.baseline.hop_round_trip_p50_ms: {hop_p50 * ms:.3f} (bare one hop there and '
          f'back, {len(hop)} rounds, same run)')
    print(f'{name}.baseline.hop_round_trip_p99_ms: {hop_p99 * ms:.3f}')
    if p99 is not None:
        print(f'{name}.ratio.latency_p50_over_hop_p50: {p50 / hop_p50:.1f}')
    plant_s = block['plant_s']
    loop_s = plant_s * ratio
    for node in NODES:
        if node in result.loop_cpu_s:
            per_period = result.loop_cpu_s[node] / block['periods']
            print(f'{name}.cpu_per_period_ms.{node}: {per_period * ms:.3f} '
                  f'({result.loop_cpu_s[node] / loop_s:.0%} of a core over the loop)')
    total = sum(result.loop_cpu_s.values()) / block['periods']
    print(f'{name}.cpu_per_period_ms.all_nodes: {total * ms:.3f} (budget: '
          f'{os.cpu_count()} cores x {block["period_s"] * ms:g} ms = '
          f'{(os.cpu_count() or 1) * block["period_s"] * ms:g} ms)')
    met = limits_met(block)
    print(f'{name}.real_time_at_1kHz: {mark(met)}')
    return met


def print_profile(path: Path, top: int = 15) -> None:
    print(f'profile ({path.name}, cProfile, CPU time, top {top} by own time):')
    stats = pstats.Stats(str(path))
    stats.sort_stats('tottime')
    rows = sorted(stats.stats.items(), key=lambda item: item[1][2], reverse=True)[:top]  # type: ignore[attr-defined]
    total = sum(row[2] for row in stats.stats.values())  # type: ignore[attr-defined]
    for (filename, line, func), (_, calls, tottime, cumtime, _) in rows:
        where = f'{Path(filename).parent.name}/{Path(filename).name}:{line}' if line else filename
        print(f'  {tottime:7.3f} s own {tottime / total:5.1%}  {cumtime:7.3f} s cum  '
              f'{calls:8d} calls  {func} ({where})')


def sweep(backend: Backend, folder: Path) -> None:
    """Longer periods until one meets both limits; also the first that meets the miss limit."""
    misses_met: float | None = None
    for period in SWEEP_PERIODS_S:
        # at least SWEEP_MIN_PERIODS periods, so that the p99 is not the start-up's worst few
        duration = max(SWEEP_DURATION_S, SWEEP_MIN_PERIODS * period)
        result = run_bringup(backend, scenario=scenario_file(duration, folder),
                             out=folder / f'{backend.name}_sweep', realtime=True,
                             period_s=period)
        block = result.metrics['realtime']
        met = limits_met(block)
        p50, p99 = block['latency_p50_s'], block['latency_p99_s']
        latency = ('none' if p99 is None
                   else f'p50 {p50 * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms')
        print(f'{backend.name}.sweep.period_{period * 1e3:g}ms: {block["periods"]} periods, '
              f'misses {block["miss_fraction"]:.4f}, {latency} (limits: misses <= 0.1 %, '
              f'p99 < 1 ms): {mark(met)}')
        if misses_met is None and block['miss_fraction'] <= TARGET_MISS_FRACTION:
            misses_met = period
        if met:
            print(f'{backend.name}.max_sustained_rate_hz: {1.0 / period:g} (the highest rate '
                  f'tried that met both limits)')
            return
    print(f'{backend.name}.max_sustained_rate_hz: below {1.0 / SWEEP_PERIODS_S[-1]:g} (none of '
          f'{", ".join(f"{p * 1e3:g} ms" for p in SWEEP_PERIODS_S)} met both limits)')
    print(f'{backend.name}.max_rate_within_miss_limit_hz: '
          + ('none tried' if misses_met is None else f'{1.0 / misses_met:g}')
          + ' (misses <= 0.1 % alone, the p99 limit aside)')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=6.0,
                        help='seconds of the paper scenario (default 6)')
    parser.add_argument('--full', action='store_true', help='the whole 15 s paper scenario')
    parser.add_argument('--backends', default='dds,rclpy')
    parser.add_argument('--ros-python', default=None)
    parser.add_argument('--rounds', type=int, default=2000)
    parser.add_argument('--sweep', action='store_true',
                        help='where 1 kHz is missed, find the highest rate that holds')
    parser.add_argument('--profile', choices=NODES, default=None,
                        help='run this node under cProfile and print its top entries')
    parser.add_argument('--keep', type=Path, default=None, help='keep the runs in this folder')
    parser.add_argument('--role', choices=('echo', 'ping'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role is not None:
        from boomstab_middleware import run_node  # noqa: PLC0415

        _Ping.rounds = args.rounds
        role = _Echo if args.role == 'echo' else _Ping
        return run_node(role, [], node_name=f'bench_{args.role}')

    duration = 15.0 if args.full else args.duration
    folder = args.keep or Path(tempfile.mkdtemp(prefix='bench_realtime_'))
    folder.mkdir(parents=True, exist_ok=True)
    print(f'machine: load average {load_average()} at start')
    print(f'scenario: paper.yaml (Figure 14), first {duration:g} s'
          f'{"" if duration >= 15.0 else " (--full: all 15 s)"}; fuzzy_pd; recorded; '
          f'period {PERIOD_S * 1e3:g} ms')
    wanted = [name.strip() for name in args.backends.split(',') if name.strip()]
    backends: list[Backend] = []
    for name in wanted:
        if name == 'dds':
            backends.append(dds_backend())
        elif name == 'rclpy':
            found = ros_backend(args.ros_python)
            if isinstance(found, str):
                print(f'rclpy.skipped: {found}')
            else:
                backends.append(found)
        else:
            parser.error(f'unknown backend {name!r}')
    scenario = scenario_file(duration, folder)
    started = time.monotonic()
    for backend in backends:
        hop = hop_round_trip(backend, args.rounds, random.randint(1, 230))
        result = run_bringup(backend, scenario=scenario, out=folder / backend.name,
                             realtime=True, profile=args.profile)
        met = report_run(backend.name, result, hop)
        if result.profile is not None:
            print_profile(result.profile)
        if not met and args.sweep:
            sweep(backend, folder)
        elif not met:
            print(f'{backend.name}.max_sustained_rate_hz: not measured (--sweep)')
    print(f'bench wall time: {time.monotonic() - started:.0f} s; machine: load average '
          f'{load_average()} at the end')
    if args.keep is None:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
