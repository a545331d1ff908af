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
   ``realtime`` block: the plant's deadline misses and command latencies (its ``deadlines:``
   line, :mod:`boomstab_sim.core.deadlines`).

If a child dies first, the rest are stopped, the bag is finalised (closed by the recorder, or
rebuilt with reindex if the recorder itself died) and the bringup exits 1 naming the child, its
exit status and its last log lines. Ctrl-C and SIGTERM stop everything the same way (exit 130 /
143). Logs: ``OUT/logs/<node>.log``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import shutil
import signal
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

from boomstab_bringup.standalone import standalone_main
from boomstab_bringup.supervisor import ChildExit, ChildSpec, Supervisor
from boomstab_controller.core.params import CONTROLLER_MODES
from boomstab_middleware.paramfile import ConfigError, shipped_config_path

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

NAMESPACE = '/boom'
BACKENDS = ('dds', 'rclpy')
RECORDER = 'recorder_node'
PLANT = 'plant_node'
COMPOSED = 'composed'  # the one child of a composed run (its log: logs/composed.log)
NODE_CLASSES = {
    RECORDER: 'boomstab_bringup.recorder_node:Recorder',
    'estimator_node': 'boomstab_estimator.estimator_node:EstimatorNode',
    'controller_node': 'boomstab_controller.controller_node:ControllerNode',
    PLANT: 'boomstab_sim.plant_node:PlantNode',  # last: it starts the loop once the others listen
}
NODE_MODULES = {name: factory.partition(':')[0] for name, factory in NODE_CLASSES.items()}
_PROGRESS = re.compile(r'progress t=(?P<t>[-0-9.e]+|none) messages=(?P<n>\d+)')
_KILL = re.compile(r'^fault: kill (?P<node>\w+) before step (?P<step>\d+)$')
_GAP = re.compile(r'^fault: gap (?P<s>[0-9.]+) s (?P<steps>\d+) steps$')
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
    from boomstab_sim.core.scenario import paper_scenario_path  # noqa: PLC0415

    return Path(paper_scenario_path())


def node_specs(options: BringupOptions, *, bag: Path) -> list[ChildSpec]:
    """The four children: argument lists, parameter files and environment."""
    lockstep = 'false' if options.realtime else 'true'
    bringup_file = str(config_path('bringup.yaml'))
    # Each node reads its own shipped parameter file as its defaults (plant_node.yaml,
    # estimator_node.yaml, controller_node.yaml); the recorder's and the bringup's own come
    # from boomstab_bringup/config.
    own_files = {RECORDER: [str(config_path('recorder_node.yaml'))]}
    overrides = {
        RECORDER: [f'bag_path:={bag}'],
        'estimator_node': [f'lockstep:={lockstep}'],
        # Quoted: YAML reads a bare 'off' as false (rcl too). The scenario: its middleware
        # faults act on the controller's estimate input.
        'controller_node': [f'mode:="{options.controller}"', f'lockstep:={lockstep}',
                            f'scenario_file:={_scenario_path(options)}'],
        PLANT: [f'scenario_file:={_scenario_path(options)}', f'lockstep:={lockstep}'],
    }
    env = {'BOOMSTAB_MIDDLEWARE': options.backend, 'PYTHONUNBUFFERED': '1'}
    if options.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(options.domain_id)
    specs = []
    composed = []
    for name, module in NODE_MODULES.items():
        ros_args = ['--ros-args', '-r', f'__ns:={NAMESPACE}']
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


class _Progress:
    """The recorder's progress lines, and the terminal display of them."""

    def __init__(self, duration_s: float, *, show: bool) -> None:
        self.duration_s = duration_s
        self.show = show
        self.t_s: float | None = None
        self.messages = 0
        self.ready = False
        self.started = time.monotonic()
        self._lock = threading.Lock()
        self._last_print = 0.0
        self._tty = sys.stderr.isatty()

    def on_line(self, name: str, line: str) -> None:
        if name not in (RECORDER, COMPOSED):
            return
        if line.startswith('recorder ready'):
            self.ready = True
            return
        match = _PROGRESS.search(line)
        if match is None:
            return
        with self._lock:
            if match['t'] != 'none':
                self.t_s = max(0.0, float(match['t']))
            self.messages = int(match['n'])
        self.display()

    def display(self, *, final: bool = False) -> None:
        if not self.show:
            return
        now = time.monotonic()
        if not final and now - self._last_print < (0.2 if self._tty else 5.0):
            return
        self._last_print = now
        wall = now - self.started
        if self.t_s is None:
            text = f'waiting for matches ... {wall:5.1f} s'
        else:
            share = 100.0 * self.t_s / self.duration_s if self.duration_s > 0 else 100.0
            text = (f'sim {self.t_s:7.3f} / {self.duration_s:.3f} s ({share:5.1f} %)  '
                    f'{self.messages} messages recorded  wall {wall:5.1f} s')
        end = '\n' if final or not self._tty else ''
        print(f'\r{text}\033[K' if self._tty else text, end=end, file=sys.stderr, flush=True)


class _FaultKiller:
    """Scheduled ``kill`` faults: plant_node asks (a line on its output), this kills and confirms.

    The plant prints ``fault: kill <node> before step <k>`` and waits; the named node is sent
    SIGKILL, reaped, and the plant is sent SIGUSR1 to publish step k. The kill thus lands
    between two steps, the same step in every run.
    """

    def __init__(self) -> None:
        self.supervisor: Supervisor | None = None
        self.killed: list[tuple[str, int]] = []
        self.gaps: list[tuple[float, int]] = []  # (wall s, steps at closed centre)

    def on_line(self, name: str, line: str) -> None:
        if name not in (PLANT, COMPOSED) or self.supervisor is None:
            return
        gap = _GAP.match(line.strip())
        if gap is not None:
            self.gaps.append((float(gap['s']), int(gap['steps'])))
            return
        match = _KILL.match(line.strip())
        if match is None:
            return
        victim, step = match['node'], int(match['step'])
        threading.Thread(target=self._kill, args=(victim, step), daemon=True).start()

    def _kill(self, victim: str, step: int) -> None:
        supervisor = self.supervisor
        if supervisor is None:
            return
        self.killed.append((victim, step))
        supervisor.kill_child(victim)
        if victim == PLANT:
            return
        pid = supervisor.pids.get(PLANT)
        if pid is not None and supervisor.exited(PLANT) is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGUSR1)


class _DeadlineLine:
    """The plant's ``deadlines:`` line at the end of a real-time run (its summary)."""

    def __init__(self) -> None:
        self.summary: Any = None  # boomstab_sim.core.deadlines.DeadlineSummary
        self.error = ''

    def on_line(self, name: str, line: str) -> None:
        if name not in (PLANT, COMPOSED) or not line.startswith('deadlines:'):
            return
        from boomstab_sim.core.deadlines import parse_summary_line  # noqa: PLC0415

        try:
            self.summary = parse_summary_line(line)
        except ValueError as exc:
            self.error = str(exc)

    def block(self, backend: str) -> dict[str, Any]:
        """metrics.json's ``realtime`` block (the plant's figures, wall time per plant time)."""
        summary = self.summary
        if summary is None:
            return {'backend': backend, 'error': self.error or 'plant_node printed no '
                    'deadlines: line'}
        plant_s = summary.periods * summary.period_s
        return {'backend': backend, **summary.as_dict(), 'plant_s': plant_s,
                'wall_per_plant': (plant_s + summary.slip_s) / plant_s if plant_s else None}


class _StopRequestedError(Exception):
    """Raised from the signal handler: Ctrl-C or SIGTERM."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _prepare_out(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    if bag.exists():
        strangers = [p.name for p in bag.iterdir()
                     if p.suffix not in ('.mcap', '.yaml', '.damaged') and p.name != '.reindex']
        if strangers:
            raise FileExistsError(f'{bag}: exists and holds files that are not a bag '
                                  f'({strangers[0]}); not overwriting it')
        shutil.rmtree(bag)
    for stale in ('metrics.json',):
        (out / stale).unlink(missing_ok=True)
    return bag


def _finalise_bag(bag: Path, supervisor: Supervisor, log: list[str]) -> dict[str, int]:
    """Make sure the bag is complete: closed by the recorder, or reindexed if it was killed."""
    from boomstab_bringup.recording import BagRecoveryError, reindex_bag  # noqa: PLC0415

    if (bag / 'metadata.yaml').is_file():
        return {}
    if not bag.is_dir():
        log.append(f'no bag was written ({bag} does not exist)')
        return {}
    recorder = supervisor.exited(RECORDER) or supervisor.exited(COMPOSED)
    how = 'killed' if recorder is None or recorder.returncode != 0 else 'stopped'
    try:
        counts = reindex_bag(bag)
    except BagRecoveryError as exc:
        log.append(f'the recorder was {how} before it closed the bag, and reindex failed: {exc}')
        return {}
    log.append(f'the recorder was {how} before it closed the bag: reindexed {bag} '
               f'({sum(counts.values())} messages recovered)')
    return counts


def _recorded_counts(tail: Sequence[str]) -> dict[str, int]:
    counts = {}
    for line in tail:
        if line.startswith('count '):
            _, topic, number = line.split()
            counts[topic] = int(number)
    return counts


def write_bag_metrics(bag: Path, out: Path, *, scenario_path: Path, controller: str,
                      extra: dict[str, Any] | None = None,
                      realtime: dict[str, Any] | None = None) -> tuple[Path, dict[str, Any]]:
    """``out/metrics.json`` from a recorded bag, with the plant's metrics functions.

    The same fields ``boomstab sim`` writes (:func:`~boomstab_lab.closed_loop.
    summary_metrics`), plus ``estimator`` (the live estimate against truth, the estimator's
    accuracy function), ``bringup`` (``extra``: how the run went) and, for a real-time run,
    the blocks of ``realtime`` (``{'realtime': {...}}``: deadline misses, command latencies).
    """
    from boomstab_bringup.recording.loopbag import (  # noqa: PLC0415
        read_loop_bag,
        run_record_from_bag,
    )
    from boomstab_estimator.core.accuracy import accuracy_from_run  # noqa: PLC0415
    from boomstab_sim.core.params import load_plant_params  # noqa: PLC0415
    from boomstab_sim.core.run_record import summary_metrics, write_metrics  # noqa: PLC0415
    from boomstab_sim.core.scenario import load_scenario  # noqa: PLC0415

    loop = read_loop_bag(bag, namespace=NAMESPACE)
    scenario = load_scenario(scenario_path)
    record = run_record_from_bag(loop, scenario=scenario, plant_params=load_plant_params())
    metrics = summary_metrics(record, controller=controller)
    if 'estimator' not in metrics:
        with contextlib.suppress(ValueError):  # NaN where a topic missed a step
            block = accuracy_from_run(record)
            if block:
                metrics['estimator'] = block
    metrics['bringup'] = {'bag': str(bag), 'samples': int(loop.t.size), **(extra or {})}
    metrics.update(realtime or {})
    path = write_metrics(out / 'metrics.json', metrics)
    return path, metrics


def run_bringup(options: BringupOptions) -> BringupResult:
    """Run one scenario with the four nodes; see the module docstring."""
    from boomstab_sim.core.scenario import load_scenario  # noqa: PLC0415

    out = options.out
    scenario_path = _scenario_path(options)
    scenario = load_scenario(scenario_path)
    if options.composed and any(fault.kind == 'kill' for fault in scenario.faults):
        raise ValueError(f'{scenario_path}: a kill fault needs the nodes as separate processes '
                         '(not composed)')
    bag = _prepare_out(out)
    result = BringupResult(status=0, bag=bag)
    progress = _Progress(scenario.duration_s, show=options.progress)
    killer = _FaultKiller()
    deadlines = _DeadlineLine()

    def on_line(name: str, line: str) -> None:
        progress.on_line(name, line)
        killer.on_line(name, line)
        deadlines.on_line(name, line)

    supervisor = Supervisor(node_specs(options, bag=bag), log_dir=out / 'logs',
                            on_line=on_line, stop_timeout_s=10.0)
    killer.supervisor = supervisor
    notes: list[str] = []

    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise _StopRequestedError(signum)

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    started = time.monotonic()
    try:
        try:
            supervisor.start()
            result.failure = _watch(supervisor, progress, options, killer=killer)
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
            supervisor.stop_children(['estimator_node', 'controller_node', PLANT])
            supervisor.stop_children([RECORDER])
        supervisor.stop()
        progress.display(final=True)
        with contextlib.suppress(KeyError):
            result.recorded = _recorded_counts(supervisor.tail(
                COMPOSED if options.composed else RECORDER))
        recovered = _finalise_bag(bag, supervisor, notes)
        result.recorded = result.recorded or recovered
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    result.wall_s = time.monotonic() - started
    notes += [f'no valve command for {gap_s:.3f} s ({steps} steps at closed centre), then the '
              'controller answered again' for gap_s, steps in killer.gaps]
    if notes:
        result.message = '\n'.join(filter(None, [result.message, *notes]))
    if result.status == 0 and (bag / 'metadata.yaml').is_file():
        from boomstab_bringup.recording.bagread import BagReadError  # noqa: PLC0415

        realtime = {'realtime': deadlines.block(options.backend)} if options.realtime else {}
        try:
            result.metrics_path, result.metrics = write_bag_metrics(
                bag, out, scenario_path=scenario_path, controller=options.controller,
                realtime=realtime,
                extra={'backend': options.backend, 'mode': 'realtime' if options.realtime
                       else 'lockstep', 'wall_s': round(result.wall_s, 3),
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


def _watch(supervisor: Supervisor, progress: _Progress, options: BringupOptions, *,
           killer: _FaultKiller | None = None) -> ChildExit | None:
    """Wait for the plant to finish (None) or another child to die (that child's exit).

    An estimator killed by a scheduled fault does not stop the run (the controller falls back
    to the operator's command: the conventional machine); any other death does, the
    controller's too (the plant's valve is then at closed centre).
    """
    deadline = time.monotonic() + options.startup_timeout_s
    planned = {'estimator_node'}
    while True:
        for name in (COMPOSED,) if options.composed else NODE_MODULES:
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
