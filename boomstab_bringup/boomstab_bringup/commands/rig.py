"""``boomstab rig``: estimator and controller nodes against a stand-in for the machine's drivers.

The rig case as a machine runs it: :mod:`boomstab_bringup.rig_driver` publishes the two
work-port pressures (sensor-data QoS) and the operator command at 1 kHz of wall clock, from a
recorded bag or a scenario; estimator_node and controller_node run in real time
(``lockstep: false``, ``config/rig.yaml``) on their shipped parameters, and recorder_node
records pressures, commands, estimates and controller state into ``OUT/bag``. Each a process
of its own, as ``ros2 run`` starts them on a machine, under the bringup's supervisor.

``OUT/rig.json``: the driver's summary (samples, answered, missed periods, latency from the
sample's stamp to the valve command's arrival at the driver: p50, p99, max) and how it ran.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from boomstab_bringup.bringup import BACKENDS, NAMESPACE, NODE_CLASSES, NODE_MODULES, config_path
from boomstab_bringup.children import COMPOSED
from boomstab_bringup.supervisor import ChildSpec, Supervisor

NAME = 'rig'
HELP = ('estimator and controller in real time against a driver stand-in publishing pressures '
        'and the operator command at 1 kHz; recorded, with missed periods and latencies')

DRIVER = 'rig_driver'
NODES = ('recorder_node', 'estimator_node', 'controller_node')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab rig``."""
    parser.add_argument('--source', type=Path, default=None,
                        help='recorded bag folder or scenario YAML the samples come from '
                             '(default: the paper scenario, seed Figure 14)')
    parser.add_argument('--duration', type=float, default=0.0,
                        help='seconds of samples (default: the whole source)')
    parser.add_argument('--period', type=float, default=1e-3,
                        help='seconds between samples (default 0.001: 1 kHz)')
    parser.add_argument('--paced', action='store_true',
                        help='the next sample only once the last one was answered')
    parser.add_argument('--backend', choices=BACKENDS, default='dds',
                        help='middleware of the nodes (default dds)')
    parser.add_argument('--composed', action='store_true',
                        help='recorder, estimator and controller in one process on one executor '
                             '(rclpy backend); the driver stays a process of its own')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID (default: inherited)')
    parser.add_argument('--out', type=Path, default=Path('out/rig'),
                        help='output folder: bag/, logs/, rig.json (default out/rig)')


def child_specs(args: argparse.Namespace, *, bag: Path) -> list[ChildSpec]:
    """recorder, estimator and controller (rig.yaml), then the driver."""
    env = {'BOOMSTAB_MIDDLEWARE': args.backend, 'PYTHONUNBUFFERED': '1'}
    if args.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    rig_file = str(config_path('rig.yaml'))
    own = {'recorder_node': [str(config_path('recorder_node.yaml'))]}
    overrides = {'recorder_node': [f'bag_path:={bag}']}
    specs = []
    composed = []
    for name in NODES:
        ros_args = ['--ros-args', '-r', f'__ns:={NAMESPACE}']
        for params_file in (*own.get(name, ()), rig_file):
            ros_args += ['--params-file', params_file]
        for override in overrides.get(name, ()):
            ros_args += ['-p', override]
        specs.append(ChildSpec(name=name, argv=[sys.executable, '-m', NODE_MODULES[name],
                                                *ros_args], env=env))
        composed.append({'factory': NODE_CLASSES[name], 'name': name, 'argv': ros_args})
    if args.composed:
        specs = [ChildSpec(name=COMPOSED, argv=[
            sys.executable, '-m', 'boomstab_middleware.compose', '--nodes',
            json.dumps(composed)], env=env)]
    driver = [sys.executable, '-m', 'boomstab_bringup.rig_driver', '--ros-args', '-r',
              f'__ns:={NAMESPACE}', '-p', f'period_s:={args.period}',
              '-p', f'duration_s:={float(args.duration)}',
              '-p', f'paced:={"true" if args.paced else "false"}']
    if args.source is not None:
        driver += ['-p', f'source:={args.source.resolve()}']
    specs.append(ChildSpec(name=DRIVER, argv=driver, env=env))
    return specs


def run_rig(args: argparse.Namespace) -> tuple[int, dict[str, Any]]:
    """Run the rig; (status, the summary written to OUT/rig.json).

    Raises:
        FileExistsError: OUT/bag exists.
        ValueError: ``--composed`` on another backend than rclpy.
    """
    if args.composed and args.backend != 'rclpy':
        raise ValueError('--composed: the nodes compose on the rclpy backend only')
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    if bag.exists():
        raise FileExistsError(f'{bag}: exists; remove it or choose another --out')
    lines: list[str] = []

    def on_line(name: str, line: str) -> None:
        if name == DRIVER and line.startswith('rig: '):
            lines.append(line[len('rig: '):])

    supervisor = Supervisor(child_specs(args, bag=bag), log_dir=out / 'logs', on_line=on_line,
                            stop_timeout_s=10.0)
    started = time.monotonic()
    status = 0
    failure = ''
    try:
        supervisor.start()
        names = (DRIVER, COMPOSED) if args.composed else (DRIVER, *NODES)
        while True:
            ended = [supervisor.exited(name) for name in names]
            died = [e for e in ended if e is not None]
            if died:
                if died[0].name != DRIVER or died[0].returncode != 0:
                    status, failure = 1, died[0].describe()
                break
            time.sleep(0.05)
    finally:
        supervisor.stop_children(['estimator_node', 'controller_node', DRIVER])
        supervisor.stop_children(['recorder_node', COMPOSED])
        supervisor.stop()
    summary: dict[str, Any] = json.loads(lines[-1]) if lines else {}
    if not summary and status == 0:
        status, failure = 1, f'{DRIVER} printed no summary (see {out / "logs"})'
    summary.update({'backend': args.backend, 'composed': args.composed,
                    'period_s': args.period, 'paced': args.paced,
                    'source': str(args.source or 'paper scenario'), 'bag': str(bag),
                    'wall_s': round(time.monotonic() - started, 3)})
    if failure:
        summary['failure'] = failure
    (out / 'rig.json').write_text(json.dumps(summary, indent=2) + '\n', encoding='utf-8')
    return status, summary


def run(args: argparse.Namespace) -> int:
    """Run the rig and print its summary; the exit status."""
    try:
        status, summary = run_rig(args)
    except (FileExistsError, ValueError) as exc:
        print(f'rig: error: {exc}', file=sys.stderr)
        return 2
    if status != 0:
        print(f'rig: failed: {summary.get("failure", "")}', file=sys.stderr)
        return status
    print(f'rig: {summary["samples"]} samples on {args.backend}, {summary["answered"]} '
          f'answered, {summary["missed"]} periods missed '
          f'({100 * summary["missed_fraction"]:.2f} %), latency p99 '
          f'{(summary["latency_p99_s"] or float("nan")) * 1e3:.3f} ms; {args.out / "rig.json"}')
    return 0
