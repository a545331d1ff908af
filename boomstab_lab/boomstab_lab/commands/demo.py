"""``boomstab demo --out DIR`` (``make demo``): the paper scenario end to end, with a report.

1. the bringup twice on the paper scenario (seed Figure 14), lockstep, on rclpy where it imports
   (``make demo`` runs this in the ROS 2 environment .venv-ros), else the DDS backend: no control
   (``DIR/no_control``) and fuzzy PD (``DIR/fuzzy_pd``), each a bag, logs and metrics.json;
2. both bags through ``boomstab replay`` (``DIR/replay/<run>``: bag with the replayed
   estimates, accuracy.json, replay.log), each started as soon as its bag is complete, so the
   first replay runs beside the second bringup (niced);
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
import time
from pathlib import Path

from boomstab_bringup.bringup import BringupOptions, run_bringup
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
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID for the nodes (default: $ROS_DOMAIN_ID if set, else '
                             'a random one in [100, 200], so that other DDS processes on this '
                             'machine cannot cross-talk with the demo)')
    parser.add_argument('--backend', choices=('rclpy', 'dds'), default=None,
                        help='middleware of the nodes (default: rclpy where it imports and '
                             '$BOOMSTAB_MIDDLEWARE is not dds, else dds)')
    parser.add_argument('--quiet', action='store_true', help='no progress display')


def _start_replay(run_info: ReportRun) -> subprocess.Popen[bytes]:
    """``boomstab replay <run>/bag --out replay/<run>`` as a niced child, output to replay.log."""
    assert run_info.replay_dir is not None
    run_info.replay_dir.mkdir(parents=True, exist_ok=True)
    argv = [sys.executable, '-m', 'boomstab_bringup.cli', 'replay',
            str(run_info.run_dir / 'bag'), '--out', str(run_info.replay_dir)]
    print(f'== boomstab replay {run_info.run_dir / "bag"} --out {run_info.replay_dir} '
          '(in the background)', flush=True)
    with (run_info.replay_dir / 'replay.log').open('wb') as log:
        return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, preexec_fn=_nice)  # noqa: PLW1509


def _nice() -> None:  # runs in the child between fork and exec
    os.nice(10)


def _clean(out: Path) -> None:
    for name in OUTPUTS:
        path = out / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def run(args: argparse.Namespace) -> int:
    """Run the demo; 0 when every stage succeeded."""
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    _clean(out)
    domain_id = args.domain_id
    if domain_id is None and not os.environ.get('ROS_DOMAIN_ID', '').strip():
        domain_id = random.SystemRandom().randint(100, 200)
    shown = domain_id if domain_id is not None else os.environ['ROS_DOMAIN_ID']
    from boomstab_middleware.backend import backend_name  # noqa: PLC0415 - reads the env

    backend = args.backend or backend_name()
    print(f'demo: ROS_DOMAIN_ID {shown}, nodes on the {backend} backend', flush=True)
    stages: dict[str, float] = {}
    started = time.monotonic()
    runs: list[ReportRun] = []
    replays: dict[str, tuple[subprocess.Popen[bytes], float]] = {}
    try:
        for label, controller, folder in RUNS:
            print(f'== bringup: {label} (controller {controller}, {backend}, lockstep) -> '
                  f'{out / folder}', flush=True)
            stage = time.monotonic()
            result = run_bringup(BringupOptions(
                scenario=args.scenario, controller=controller, out=out / folder,
                backend=backend, domain_id=domain_id, progress=not args.quiet))
            stages[f'bringup_{folder}_s'] = round(time.monotonic() - stage, 2)
            if result.status != 0:
                print(f'demo: bringup {label} failed: {result.message}', file=sys.stderr)
                return result.status
            run_info = ReportRun(label=label, controller=controller, run_dir=out / folder,
                                 replay_dir=out / 'replay' / folder)
            runs.append(run_info)
            # The replay runs beside the next bringup (niced: the lockstep loop goes first).
            replays[folder] = (_start_replay(run_info), time.monotonic())
        for folder, (process, started_at) in replays.items():
            status = process.wait()
            stages[f'replay_{folder}_s'] = round(time.monotonic() - started_at, 2)
            if status != 0:
                print(f'demo: boomstab replay of {out / folder / "bag"} failed (status '
                      f'{status}; see {out / "replay" / folder / "replay.log"})',
                      file=sys.stderr)
                return status
    finally:
        for process, _ in replays.values():
            if process.poll() is None:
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
