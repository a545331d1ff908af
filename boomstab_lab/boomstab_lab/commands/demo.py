"""``boomstab demo --out DIR`` (``make demo``): the paper scenario end to end, with a report.

1. the bringup twice on the paper scenario (seed Figure 14), lockstep, side by side (each in
   its own ROS_DOMAIN_ID; ``--one-at-a-time``: one after the other), on rclpy where it imports
   (``make demo`` runs this in the ROS 2 environment .venv-ros) with each run's four nodes
   composed into one process (``boomstab bringup --composed``), else the DDS backend (four
   processes a run): no control (``DIR/no_control``) and fuzzy PD (``DIR/fuzzy_pd``), each a
   bag, logs and metrics.json;
2. both bags through ``boomstab replay`` (``DIR/replay/<run>``: bag with the replayed
   estimates, accuracy.json, replay.log), each started as soon as its bag is complete (niced
   one at a time, where it runs beside the next bringup);
3. ``DIR/report.md`` with Table 6 beside the paper, the Figures 15-20 (``DIR/figures``), the
   bags and their sizes; ``DIR/demo.json`` with the wall time of each stage.

Re-running replaces exactly those entries of DIR (nothing else in DIR is touched).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from boomstab_lab.report import ReportRun, write_report

NAME = 'demo'
HELP = ('run the bringup on the paper scenario without control and with fuzzy PD, replay the '
        'bags, write DIR/report.md')

RUNS = (('No control', 'off', 'no_control'), ('Fuzzy PD', 'fuzzy_pd', 'fuzzy_pd'))
OUTPUTS = ('no_control', 'fuzzy_pd', 'replay', 'figures', 'report.md', 'demo.json')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab demo``."""
    parser.add_argument('--out', type=Path, default=Path('out/demo'),
                        help='output folder (default out/demo)')
    parser.add_argument('--scenario', type=Path, default=None,
                        help='scenario YAML (default: the paper profile, seed Figure 14)')
    parser.add_argument('--domain-id', type=int, nargs='+', default=None, metavar='ID',
                        help='ROS_DOMAIN_IDs of the two runs, which run side by side, one '
                             'domain each (one id: the second run takes the next; default: '
                             '$ROS_DOMAIN_ID and the next, else two random ones in [100, 200], '
                             'so that other DDS processes cannot cross-talk with the demo)')
    parser.add_argument('--one-at-a-time', action='store_true',
                        help='run the two bringups one after the other instead of side by side')
    parser.add_argument('--backend', choices=('rclpy', 'dds'), default=None,
                        help='middleware of the nodes (default: rclpy where it imports and '
                             '$BOOMSTAB_MIDDLEWARE is not dds, else dds)')
    parser.add_argument('--quiet', action='store_true', help='no progress display')


def _start_bringup(label: str, controller: str, run_dir: Path, *, scenario: Path | None,
                   backend: str, domain_id: int, quiet: bool) -> subprocess.Popen[str]:
    """``boomstab bringup`` of one run as a child: its own ROS_DOMAIN_ID, output relayed.

    On rclpy the four nodes are composed into one process (``--composed``).
    """
    argv = [sys.executable, '-m', 'boomstab_bringup.cli', 'bringup', '--controller', controller,
            '--out', str(run_dir), '--backend', backend, '--domain-id', str(domain_id)]
    if backend == 'rclpy':
        argv.append('--composed')
    if scenario is not None:
        argv += ['--scenario', str(scenario)]
    if quiet:
        argv.append('--quiet')
    print(f'== bringup: {label} (controller {controller}, {backend}, lockstep, '
          f'ROS_DOMAIN_ID {domain_id}) -> {run_dir}', flush=True)
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, text=True, bufsize=1)
    threading.Thread(target=_relay, args=(process, run_dir.name), daemon=True).start()
    return process


def _relay(process: subprocess.Popen[str], prefix: str) -> None:
    """Print a child's output lines, each after the name of its run."""
    assert process.stdout is not None
    for line in process.stdout:
        text = line.rstrip('\r\n').split('\r')[-1]
        if text:
            print(f'[{prefix}] {text}', flush=True)


def domain_ids(given: Sequence[int] | None) -> tuple[int, int]:
    """The ROS_DOMAIN_IDs of the two runs: one each, so that they cannot cross-talk.

    Given: one id (the second run takes the next one) or two. Else ``$ROS_DOMAIN_ID`` and
    the next one, else two different random ids in [100, 200].

    Raises:
        ValueError: More than two ids, two equal ones, or one outside [0, 232].
    """
    ids = list(given or ())
    if not ids and os.environ.get('ROS_DOMAIN_ID', '').strip():
        ids = [int(os.environ['ROS_DOMAIN_ID'])]
    if not ids:
        ids = random.SystemRandom().sample(range(100, 201), 2)
    if len(ids) == 1:
        ids.append(ids[0] + 1 if ids[0] < 232 else ids[0] - 1)
    if len(ids) != 2 or ids[0] == ids[1]:
        raise ValueError(f'--domain-id: one id or two different ones, got {ids}')
    for value in ids:
        if not 0 <= value <= 232:
            raise ValueError(f'--domain-id: must be in [0, 232], got {value}')
    return ids[0], ids[1]


def _start_replay(run_info: ReportRun, *, niced: bool) -> subprocess.Popen[bytes]:
    """``boomstab replay <run>/bag --out replay/<run>`` as a child, output to replay.log.

    ``niced`` (one run after the other): the lockstep loop of the next bringup goes first.
    """
    assert run_info.replay_dir is not None
    run_info.replay_dir.mkdir(parents=True, exist_ok=True)
    argv = [sys.executable, '-m', 'boomstab_bringup.cli', 'replay',
            str(run_info.run_dir / 'bag'), '--out', str(run_info.replay_dir)]
    print(f'== boomstab replay {run_info.run_dir / "bag"} --out {run_info.replay_dir} '
          '(in the background)', flush=True)
    with (run_info.replay_dir / 'replay.log').open('wb') as log:
        return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL,
                                preexec_fn=_nice if niced else None)  # noqa: PLW1509


def _nice() -> None:  # runs in the child between fork and exec
    os.nice(10)


def _clean(out: Path) -> None:
    for name in OUTPUTS:
        path = out / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def _finish_bringup(folder: str, started_run: tuple[subprocess.Popen[str], float, ReportRun],
                    stages: dict[str, float],
                    replays: dict[str, tuple[subprocess.Popen[bytes], float]], *,
                    niced: bool) -> int:
    """Wait for one bringup; on success start its replay (beside what still runs)."""
    process, started_at, run_info = started_run
    status = process.wait()
    stages[f'bringup_{folder}_s'] = round(time.monotonic() - started_at, 2)
    if status != 0:
        print(f'demo: bringup {run_info.label} failed (status {status}; see '
              f'{run_info.run_dir / "logs"})', file=sys.stderr)
        return status
    replays[folder] = (_start_replay(run_info, niced=niced), time.monotonic())
    return 0


def run(args: argparse.Namespace) -> int:
    """Run the demo; 0 when every stage succeeded."""
    out: Path = args.out
    try:
        domains = domain_ids(args.domain_id)
    except ValueError as exc:
        print(f'demo: error: {exc}', file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    _clean(out)
    from boomstab_middleware.backend import backend_name  # noqa: PLC0415 - reads the env

    backend = args.backend or backend_name()
    layout = 'one after the other' if args.one_at_a_time else 'side by side'
    nodes = ('one process: plant, estimator, controller and recorder nodes composed on one '
             'executor' if backend == 'rclpy' else 'four node processes (plant, estimator, '
             'controller, recorder)')
    print(f'demo: two bringups {layout} (ROS_DOMAIN_ID {domains[0]} and {domains[1]}), each '
          f'{nodes}, on the {backend} backend, lockstep, recorded into MCAP bags; replay and '
          'report from the bags', flush=True)
    stages: dict[str, float] = {}
    started = time.monotonic()
    runs: list[ReportRun] = []
    bringups: dict[str, tuple[subprocess.Popen[str], float, ReportRun]] = {}
    replays: dict[str, tuple[subprocess.Popen[bytes], float]] = {}
    try:
        for (label, controller, folder), domain_id in zip(RUNS, domains, strict=True):
            run_info = ReportRun(label=label, controller=controller, run_dir=out / folder,
                                 replay_dir=out / 'replay' / folder)
            runs.append(run_info)
            bringups[folder] = (_start_bringup(
                label, controller, out / folder, scenario=args.scenario, backend=backend,
                domain_id=domain_id, quiet=args.quiet), time.monotonic(), run_info)
            if args.one_at_a_time:
                status = _finish_bringup(folder, bringups[folder], stages, replays,
                                         niced=True)
                if status != 0:
                    return status
        for folder, started_run in bringups.items():
            if folder not in replays:
                status = _finish_bringup(folder, started_run, stages, replays, niced=False)
                if status != 0:
                    return status
        for folder, (process, started_at) in replays.items():
            status = process.wait()
            stages[f'replay_{folder}_s'] = round(time.monotonic() - started_at, 2)
            if status != 0:
                print(f'demo: boomstab replay of {out / folder / "bag"} failed (status '
                      f'{status}; see {out / "replay" / folder / "replay.log"})',
                      file=sys.stderr)
                return status
    finally:
        children: list[subprocess.Popen[Any]] = [p for p, _, _ in bringups.values()]
        children += [p for p, _ in replays.values()]
        for process in children:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
    stage = time.monotonic()
    scenario_name = args.scenario.stem if args.scenario is not None else 'paper'
    report = write_report(out, runs, scenario_name=scenario_name)
    stages['report_s'] = round(time.monotonic() - stage, 2)
    stages['total_s'] = round(time.monotonic() - started, 2)
    (out / 'demo.json').write_text(json.dumps({'wall_time': stages}, indent=2) + '\n',
                                   encoding='utf-8')
    for run_info in runs:
        assert run_info.replay_dir is not None
        print((run_info.replay_dir / 'replay.log').read_text(encoding='utf-8').strip())
    print(f'\ndemo done in {stages["total_s"]:.0f} s:')
    print(f'  report     {report}')
    print(f'  figures    {out / "figures"}')
    for run_info in runs:
        print(f'  {run_info.label:<10s} bag {run_info.run_dir / "bag"}, metrics '
              f'{run_info.run_dir / "metrics.json"}, logs {run_info.run_dir / "logs"}')
        assert run_info.replay_dir is not None
        print(f'  {"":<10s} replay {run_info.replay_dir / "bag"}, accuracy '
              f'{run_info.replay_dir / "accuracy.json"}')
    return 0
