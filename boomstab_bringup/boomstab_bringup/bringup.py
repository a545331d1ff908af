"""The bringup: plant, estimator, controller and recorder as separate processes, one scenario.

``ros2 run boomstab_bringup bringup`` or ``boomstab bringup`` (no ROS needed). A plain script,
no launch file: each node is a child process started from an argument list
(``sys.executable -m <module> --ros-args -r __ns:=/boom --params-file ...``) under
:class:`~boomstab_bringup.supervisor.Supervisor`, which gives every child its own process
group and the parent-death signal, so nothing outlives the bringup.

One run:

1. start recorder_node, estimator_node, controller_node and plant_node in ``/boom``, each with
   its shipped parameter file (the nodes read theirs as defaults; the recorder gets
   ``config/recorder_node.yaml``) and ``config/bringup.yaml``;
2. the nodes wait for their matches (the plant before step 0, for its subscribers and for the
   recorder's progress publisher, which the recorder creates only when all of its
   subscriptions have matched), so nothing of step 0 is lost; the terminal shows
   "waiting for matches" until the recorder reports progress, then sim time against duration;
3. the plant runs the scenario (lockstep by default, staying at most ``recorder_window_steps``
   ahead of the recorder) and exits 0 after the last step has been recorded;
4. the estimator and controller are stopped (SIGINT), then the recorder, which takes what is
   still queued and closes the bag (``OUT/bag``, rosbag2 MCAP);
5. ``OUT/metrics.json`` is computed from the bag with the plant's metrics functions (the
   fields ``boomstab sim`` writes), and the bringup exits 0. A real-time run adds the
   ``realtime`` block: the plant's deadline misses and command latencies (its ``deadlines``
   event, :mod:`boomstab_sim.core.deadlines`).

If a child dies first, the rest are stopped, the bag is finalised (closed by the recorder, or
rebuilt with reindex if the recorder itself died) and the bringup exits 1 naming the child, its
exit status and its last log lines. Ctrl-C and SIGTERM stop everything the same way (exit 130 /
143). Logs: ``OUT/logs/<node>.log``. ``--composed`` (rclpy) runs the four nodes in one child
process on one executor (:mod:`boomstab_middleware.compose`; log ``OUT/logs/composed.log``).

The children tell the bringup how far they are and what they need through events on stdout
(:mod:`boomstab_middleware.events`, read by :mod:`boomstab_bringup.children`: progress, kill
requests, controller gaps, the real-time account); the bag at both ends of a run is
:mod:`boomstab_bringup.bagfinish`'s, metrics.json :mod:`boomstab_bringup.bag_metrics`'.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

from boomstab_bringup.bag_metrics import NAMESPACE, write_bag_metrics
from boomstab_bringup.bagfinish import finalise_bag, prepare_out
from boomstab_bringup.children import (
    COMPOSED,
    PLANT,
    RECORDER,
    DeadlineBlock,
    FaultKiller,
    Progress,
)
from boomstab_bringup.kernels import warm_kernels
from boomstab_bringup.recording.bagread import BagReadError
from boomstab_bringup.standalone import standalone_main
from boomstab_bringup.supervisor import ChildExit, ChildSpec, Supervisor
from boomstab_controller.core.params import CONTROLLER_MODES
from boomstab_middleware.events import parse_event
from boomstab_middleware.paramfile import ConfigError, shipped_config_path
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

__all__ = [
    'NAMESPACE',
    'BringupOptions',
    'BringupResult',
    'add_arguments',
    'config_path',
    'main',
    'node_specs',
    'run',
    'run_bringup',
]

BACKENDS = ('dds', 'rclpy')
INJECTOR = 'fault_injector_node'  # only under a scenario with faults
NODE_CLASSES = {
    RECORDER: 'boomstab_bringup.recorder_node:Recorder',
    'estimator_node': 'boomstab_estimator.estimator_node:EstimatorNode',
    INJECTOR: 'boomstab_sim.fault_injector_node:FaultInjectorNode',
    'controller_node': 'boomstab_controller.controller_node:ControllerNode',
    PLANT: 'boomstab_sim.plant_node:PlantNode',  # last: it starts the loop once the others listen
}
NODE_MODULES = {name: factory.partition(':')[0] for name, factory in NODE_CLASSES.items()}
_SIGNAL_STATUS: dict[int, int] = {signal.SIGINT: 130, signal.SIGTERM: 143}  # 128 + signum


def config_path(name: str) -> Path:
    """A file of ``boomstab_bringup/config`` (source tree, or the installed share folder).

    Raises:
        ConfigError: Not found in any of the places (they are listed).
    """
    return shipped_config_path('boomstab_bringup', name,
                               source_package_dir=Path(__file__).resolve().parents[1])


@dataclass(frozen=True, kw_only=True)
class BringupOptions:
    """What one bringup run does (the command-line options).

    Attributes:
        scenario: Scenario YAML; ``None``: the paper's (Figure 14).
        controller: Controller mode: off, pd, fuzzy_pd or pressure_feedback.
        out: Output folder: bag/, logs/, metrics.json.
        realtime: Plant on the wall clock instead of lockstep.
        composed: The four nodes in one process on one executor (rclpy backend;
            :mod:`boomstab_middleware.compose`) instead of four processes.
        backend: Middleware of the nodes: dds (ROS-free) or rclpy (a sourced ROS 2).
        domain_id: ROS_DOMAIN_ID for the nodes; ``None``: inherit the environment.
        startup_timeout_s: Wall time allowed until the recorder reports progress.
        progress: Show progress on stderr.
        params_files: Extra parameter files per node (after the shipped ones).
        parameters: Extra ``-p`` overrides per node: ``{'plant_node': ('step_timeout_s:=2',)}``.
    """

    scenario: Path | None = None
    controller: str = 'fuzzy_pd'
    out: Path = Path('out/bringup')
    realtime: bool = False
    composed: bool = False
    backend: str = 'dds'
    domain_id: int | None = None
    startup_timeout_s: float = 90.0
    progress: bool = True
    params_files: dict[str, tuple[Path, ...]] = field(default_factory=dict)
    parameters: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLER_MODES:
            raise ValueError(f'controller: must be one of {", ".join(CONTROLLER_MODES)}, '
                             f'got {self.controller!r}')
        if self.backend not in BACKENDS:
            raise ValueError(f'backend: must be one of {", ".join(BACKENDS)}, '
                             f'got {self.backend!r}')
        if self.composed and self.backend != 'rclpy':
            raise ValueError('composed: the nodes compose into one process on the rclpy '
                             f'backend only, got backend {self.backend!r}')
        if self.domain_id is not None and not 0 <= self.domain_id <= 232:
            raise ValueError(f'domain_id: must be in [0, 232], got {self.domain_id}')
        for node in (*self.params_files, *self.parameters):
            if node not in NODE_MODULES:
                raise ValueError(f'parameters: unknown node {node!r} (one of '
                                 f'{", ".join(NODE_MODULES)})')
        for node, values in self.parameters.items():
            if node not in NODE_MODULES:
                raise ValueError(f'parameters: unknown node {node!r} (one of '
                                 f'{", ".join(NODE_MODULES)})')
            bad = [value for value in values if ':=' not in value]
            if bad:
                raise ValueError(f"parameters: {node}: expected 'name:=value', got {bad[0]!r}")
        if not self.startup_timeout_s > 0:
            raise ValueError(f'startup_timeout_s: must be > 0, got {self.startup_timeout_s}')


@dataclass
class BringupResult:
    """How a run ended."""

    status: int
    bag: Path
    metrics_path: Path | None = None
    metrics: dict[str, Any] | None = None
    failure: ChildExit | None = None
    message: str = ''
    wall_s: float = 0.0
    recorded: dict[str, int] = field(default_factory=dict)


def _scenario_path(options: BringupOptions) -> Path:
    if options.scenario is not None:
        return options.scenario.resolve()

    return Path(paper_scenario_path())


def _has_faults(options: BringupOptions) -> bool:

    return bool(load_scenario(_scenario_path(options)).faults)


def node_specs(options: BringupOptions, *, bag: Path) -> list[ChildSpec]:
    """The children (the four nodes, and the fault injector under a faulty scenario).

    Faults are injected on the way into the node under test, never by it: the plant's sensor
    side injects the transducer faults, and under a scenario with faults
    ``boomstab_sim.fault_injector_node`` sits between the estimator and the controller (whose
    ``estimate`` input is remapped to ``estimate/injected``).
    """
    lockstep = 'false' if options.realtime else 'true'
    inject = _has_faults(options)
    bringup_file = str(config_path('bringup.yaml'))
    # Each node reads its own shipped parameter file as its defaults (plant_node.yaml,
    # estimator_node.yaml, controller_node.yaml); the recorder's and the bringup's own come
    # from boomstab_bringup/config.
    own_files = {RECORDER: [str(config_path('recorder_node.yaml'))]}
    overrides = {
        RECORDER: [f'bag_path:={bag}'],
        'estimator_node': [f'lockstep:={lockstep}'],
        # Quoted: YAML reads a bare 'off' as false (rcl too).
        'controller_node': [f'mode:="{options.controller}"', f'lockstep:={lockstep}'],
        INJECTOR: [f'scenario_file:={_scenario_path(options)}'],
        PLANT: [f'scenario_file:={_scenario_path(options)}', f'lockstep:={lockstep}'],
    }
    remaps = {'controller_node': ['-r', 'estimate:=estimate/injected']} if inject else {}
    env = {'BOOMSTAB_MIDDLEWARE': options.backend, 'PYTHONUNBUFFERED': '1'}
    if options.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(options.domain_id)
    specs = []
    composed = []
    for name, module in NODE_MODULES.items():
        if name == INJECTOR and not inject:
            continue
        ros_args = ['--ros-args', '-r', f'__ns:={NAMESPACE}', *remaps.get(name, ())]
        for params_file in (*own_files.get(name, ()), bringup_file,
                            *map(str, options.params_files.get(name, ()))):
            ros_args += ['--params-file', params_file]
        for override in (*overrides[name], *options.parameters.get(name, ())):
            ros_args += ['-p', override]
        specs.append(ChildSpec(name=name, argv=[sys.executable, '-m', module, *ros_args],
                               env=env))
        composed.append({'factory': NODE_CLASSES[name], 'name': name, 'argv': ros_args})
    if options.composed:
        return [ChildSpec(name=COMPOSED, argv=[sys.executable, '-m', 'boomstab_middleware.compose',
                                               '--nodes', json.dumps(composed)], env=env)]
    return specs


class _StopRequestedError(Exception):
    """Raised from the signal handler: Ctrl-C or SIGTERM."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def run_bringup(options: BringupOptions) -> BringupResult:
    """Run one scenario with the four nodes; see the module docstring."""
    out = options.out
    scenario_path = _scenario_path(options)
    scenario = load_scenario(scenario_path)
    if options.composed and any(fault.kind == 'kill' for fault in scenario.faults):
        raise ValueError(f'{scenario_path}: a kill fault needs the nodes as separate processes '
                         '(not composed)')
    bag = prepare_out(out)
    warm_kernels()  # the nodes then load the compiled kernels from numba's cache
    result = BringupResult(status=0, bag=bag)
    progress = Progress(scenario.duration_s, show=options.progress)
    killer = FaultKiller()
    deadlines = DeadlineBlock()
    notes: list[str] = []

    def on_line(name: str, line: str) -> None:
        try:
            event = parse_event(line)
        except ValueError as exc:
            notes.append(f'{name}: {exc}')
            return
        if event is not None:
            for watcher in (progress, killer, deadlines):
                watcher.on_event(name, event)

    specs = node_specs(options, bag=bag)
    supervisor = Supervisor(specs, log_dir=out / 'logs',
                            on_line=on_line, stop_timeout_s=10.0)
    killer.supervisor = supervisor

    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise _StopRequestedError(signum)

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    started = time.monotonic()
    try:
        try:
            supervisor.start()
            result.failure = _watch(supervisor, progress, options, killer=killer,
                                    names=[spec.name for spec in specs])
        except _StopRequestedError as stop:
            result.status = _SIGNAL_STATUS.get(stop.signum, 1)
            result.message = f'stopped by {stop}'
        except TimeoutError as exc:
            result.status = 1
            result.message = str(exc)
        # Ignore further Ctrl-C while shutting down: the children are stopped in order.
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        if result.failure is not None:
            result.status = 1
            result.message = result.failure.describe()
        if options.composed:
            supervisor.stop_children([COMPOSED])
        else:
            supervisor.stop_children(['estimator_node', INJECTOR, 'controller_node', PLANT])
            supervisor.stop_children([RECORDER])
        supervisor.stop()
        progress.display(final=True)
        recovered = finalise_bag(bag, supervisor, notes)
        result.recorded = progress.counts or recovered
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    result.wall_s = time.monotonic() - started
    notes += [f'no valve command for {gap_s:.3f} s ({steps} steps at closed centre), then the '
              'controller answered again' for gap_s, steps in killer.gaps]
    if notes:
        result.message = '\n'.join(filter(None, [result.message, *notes]))
    if result.status == 0 and (bag / 'metadata.yaml').is_file():

        realtime = {'realtime': deadlines.block(options.backend)} if options.realtime else {}
        try:
            result.metrics_path, result.metrics = write_bag_metrics(
                bag, out, scenario_path=scenario_path, controller=options.controller,
                realtime=realtime,
                extra={'backend': options.backend, 'composed': options.composed,
                       'mode': 'realtime' if options.realtime else 'lockstep',
                       'wall_s': round(result.wall_s, 3),
                       'recorded_messages': sum(result.recorded.values()),
                       'killed': [{'node': node, 'before_step': step}
                                  for node, step in killer.killed],
                       'controller_gaps': [{'wall_s': gap_s, 'closed_centre_steps': steps}
                                           for gap_s, steps in killer.gaps]})
        except (BagReadError, ValueError, KeyError) as exc:
            result.status = 1
            result.message = f'metrics.json not written: {bag} is not usable ({exc})'
    elif result.status == 0:
        result.status = 1
        result.message = '\n'.join(filter(None, [result.message, f'no complete bag in {bag}']))
    return result


def _watch(supervisor: Supervisor, progress: Progress, options: BringupOptions, *,
           names: Sequence[str], killer: FaultKiller | None = None) -> ChildExit | None:
    """Wait for the plant to finish (None) or another child to die (that child's exit).

    An estimator killed by a scheduled fault does not stop the run (the controller falls back
    to the operator's command: the conventional machine); any other death does, the
    controller's too (the plant's valve is then at closed centre).
    """
    deadline = time.monotonic() + options.startup_timeout_s
    planned = {'estimator_node'}
    while True:
        for name in names:
            ended = supervisor.exited(name)
            if ended is None:
                continue
            if name in (PLANT, COMPOSED) and ended.returncode == 0:
                return None
            if killer is not None and name in planned and any(
                    node == name for node, _ in killer.killed):
                continue
            return ended
        if progress.t_s is None and time.monotonic() > deadline:
            raise TimeoutError(
                f'no recorder progress within {options.startup_timeout_s} s: the nodes did not '
                f'match (see {options.out / "logs"})')
        progress.display()
        time.sleep(0.05)


# -- command line --------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab bringup`` / ``ros2 run boomstab_bringup bringup``."""
    parser.add_argument('--scenario', type=Path, default=None,
                        help='scenario YAML (default: the paper profile, seed Figure 14)')
    parser.add_argument('--controller', choices=CONTROLLER_MODES, default='fuzzy_pd',
                        help='controller mode (off: the valve gets the operator command)')
    parser.add_argument('--out', type=Path, default=Path('out/bringup'),
                        help='output folder: bag/, logs/, metrics.json (default out/bringup)')
    parser.add_argument('--realtime', action='store_true',
                        help='plant on the wall clock (default: lockstep, deterministic)')
    parser.add_argument('--composed', action='store_true',
                        help='the four nodes in one process on one executor (rclpy backend), '
                             'as ROS 2 composition does (default: one process each)')
    parser.add_argument('--backend', choices=BACKENDS, default='dds',
                        help='middleware of the nodes: dds (ROS-free Cyclone DDS, default) or '
                             'rclpy (needs a sourced ROS 2 Jazzy)')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID for the nodes (default: inherited, else 0)')
    parser.add_argument('--params-file', action='append', default=[], metavar='NODE:FILE',
                        help='extra ROS parameter file for one node, applied after the shipped '
                             'ones, e.g. controller_node:gains.yaml (repeatable)')
    parser.add_argument('--param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='extra parameter for one node, e.g. plant_node:step_timeout_s:=2 '
                             '(repeatable)')
    parser.add_argument('--quiet', action='store_true', help='no progress display')


def options_from_args(args: argparse.Namespace) -> BringupOptions:
    """The options of a parsed command line.

    Raises:
        ValueError: A bad option value (the message names it).
    """
    parameters: dict[str, tuple[str, ...]] = {}
    for text in args.param:
        node, sep, value = text.partition(':')
        if not sep:
            raise ValueError(f"--param {text!r}: expected 'NODE:NAME:=VALUE'")
        parameters[node] = (*parameters.get(node, ()), value)
    params_files: dict[str, tuple[Path, ...]] = {}
    for text in args.params_file:
        node, sep, value = text.partition(':')
        if not sep or not value:
            raise ValueError(f"--params-file {text!r}: expected 'NODE:FILE'")
        params_files[node] = (*params_files.get(node, ()), Path(value).resolve())
    return BringupOptions(scenario=args.scenario, controller=args.controller, out=args.out,
                          realtime=args.realtime, composed=args.composed,
                          backend=args.backend,
                          domain_id=args.domain_id, progress=not args.quiet,
                          params_files=params_files, parameters=parameters)


def run(args: argparse.Namespace) -> int:
    """Run the bringup and print where the results are; the exit status."""
    try:
        options = options_from_args(args)
    except ValueError as exc:
        print(f'bringup: error: {exc}', file=sys.stderr)
        return 2
    try:
        result = run_bringup(options)
    except (FileExistsError, FileNotFoundError, ConfigError, ValueError) as exc:
        print(f'bringup: error: {exc}', file=sys.stderr)
        return 2
    if result.status != 0:
        print(f'bringup: failed: {result.message}', file=sys.stderr)
        print(f'bag: {result.bag}   logs: {options.out / "logs"}', file=sys.stderr)
        return result.status
    if result.message:
        print(result.message, file=sys.stderr)
    total = sum(result.recorded.values())
    print(f'bringup: {options.controller} on {_scenario_path(options).name} done in '
          f'{result.wall_s:.1f} s; {total} messages recorded into {result.bag}')
    if result.metrics_path is not None:
        print(f'metrics: {result.metrics_path}')
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run boomstab_bringup bringup``."""
    return standalone_main('bringup', __doc__.split('\n')[0], add_arguments, run, argv)


if __name__ == '__main__':
    sys.exit(main())
