"""Several nodes in one process on one executor, as ROS 2 composition does (rclpy backend).

``python -m boomstab_middleware.compose --nodes JSON``: JSON is a list of
``{"factory": "package.module:Class", "name": "node_name", "argv": ["--ros-args", ...]}``,
each node with its own ROS arguments (namespace, parameter files, ``-p``), exactly those it
gets as a process of its own. The nodes share one context, one ``SingleThreadedExecutor`` and
one :class:`~boomstab_middleware.rclpy_waitset.LeanSpinner`, so a message from one node to
another is taken in the same wait that saw it, without a process switch.

At most one node drives (its application has ``run()`` and no ``server()``: the lockstep
plant); every other application offers ``server()``, an object whose ``tick()`` does the work
of one pass of its own loop without spinning (``StagedServer`` of the nodekit, the recorder),
and optionally ``finish()`` (called once after the driver's run). Without a driver (nodes
served by another process, as the rig's) the process spins until shutdown. Every node's
``spin_once`` then spins the shared executor and ticks every server, so the driver's waits serve
the whole process. ``ros2 run`` of each node alone is unchanged
(:func:`boomstab_middleware.run_node`).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from boomstab_middleware.backend import PROFILE_DIR_ENV, REPORT_CPU_ENV, backend_name
from boomstab_middleware.parameters import ParameterError
from boomstab_middleware.paramfile import ConfigError

__all__ = ['Composition', 'NodeSpec', 'main', 'parse_specs', 'run_composed']


@dataclass(frozen=True, kw_only=True)
class NodeSpec:
    """One node of a composed process.

    Attributes:
        factory: ``package.module:Class``, built with the node (as ``run_node``'s factory).
        name: The node's default name.
        argv: Its ROS arguments (``--ros-args ...``).
    """

    factory: str
    name: str
    argv: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        module, sep, cls = self.factory.partition(':')
        if not (module and sep and cls):
            raise ValueError(f"factory: expected 'package.module:Class', got {self.factory!r}")
        if not self.name:
            raise ValueError('name: must not be empty')

    def load(self) -> Callable[[Any], Any]:
        """The application class."""
        module, _, cls = self.factory.partition(':')
        return getattr(importlib.import_module(module), cls)  # type: ignore[no-any-return]


def parse_specs(text: str) -> list[NodeSpec]:
    """The ``--nodes`` JSON as node specs.

    Raises:
        ValueError: Not a list of objects with factory, name and argv.
    """
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f'--nodes: not JSON ({exc})') from exc
    if not isinstance(raw, list) or not raw:
        raise ValueError('--nodes: expected a non-empty JSON list')
    specs = []
    for item in raw:
        if not isinstance(item, dict) or set(item) - {'factory', 'name', 'argv'}:
            raise ValueError(f'--nodes: expected {{factory, name, argv}}, got {item!r}')
        specs.append(NodeSpec(factory=str(item.get('factory', '')), name=str(
            item.get('name', '')), argv=tuple(str(a) for a in item.get('argv', ()))))
    return specs


class Composition:
    """The shared spin: wait once for every node, then tick every server."""

    def __init__(self, spin: Callable[[float | None], Any]) -> None:
        self._spin = spin
        self.servers: list[Any] = []
        self._ticking = False

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Serve what is ready for any node (waiting up to ``timeout_sec``), then tick."""
        self._spin(timeout_sec)
        if self._ticking:  # a server's tick spinning: only the wait, no nested ticks
            return
        self._ticking = True
        try:
            for server in self.servers:
                server.tick()
        finally:
            self._ticking = False


def run_composed(specs: Sequence[NodeSpec]) -> int:
    """Create the nodes, build their applications, run the driver; the exit status.

    Returns:
        The driver's run() status (0 without one), or 2 after a one-line error (bad
        parameters, more than one driver, not the rclpy backend).
    """
    if backend_name() != 'rclpy':
        print('compose: error: nodes composed into one process need the rclpy backend '
              '(BOOMSTAB_MIDDLEWARE=rclpy and a ROS 2 Python)', file=sys.stderr)
        return 2
    from boomstab_middleware import rclpy_backend  # noqa: PLC0415 - needs rclpy

    nodes, spin = rclpy_backend.create_composed_nodes([(spec.argv, spec.name) for spec in specs])
    composition = Composition(spin)
    try:
        apps = []
        for spec, node in zip(specs, nodes, strict=True):
            try:
                apps.append(spec.load()(node))
            except (ConfigError, ParameterError) as exc:
                print(f'{node.get_name()}: error: {exc}', file=sys.stderr)
                return 2
        drivers = [app for app in apps if not callable(getattr(app, 'server', None))]
        if len(drivers) > 1:
            print(f'compose: error: at most one node may drive (run() without server()), '
                  f'got {len(drivers)}', file=sys.stderr)
            return 2
        composition.servers = [app.server() for app in apps if app not in drivers]
        for node in nodes:
            node.spin_once = composition.spin_once  # type: ignore[method-assign]  # all nodes
        cpu_start = time.process_time()
        profile_dir = os.environ.get(PROFILE_DIR_ENV, '').strip()
        profiler = None
        if profile_dir:  # bench/bench_lockstep.py --profile: CPU time per function of the run
            import cProfile  # noqa: PLC0415 - only when profiling

            profiler = cProfile.Profile(time.process_time)
            profiler.enable()
        try:
            if drivers:
                status = int(drivers[0].run() or 0)
            else:
                status = 0
                while nodes[0].ok():
                    composition.spin_once(0.01)
        except KeyboardInterrupt:
            status = 0
        finally:
            composition.servers, servers = [], composition.servers
            for server in servers:
                finish = getattr(server, 'finish', None)
                if callable(finish):
                    finish()
            if os.environ.get(REPORT_CPU_ENV, '').strip() not in ('', '0'):
                print(f'composed: cpu {time.process_time() - cpu_start:.3f} s in run',
                      file=sys.stderr, flush=True)
            if profiler is not None:
                profiler.disable()
                Path(profile_dir).mkdir(parents=True, exist_ok=True)
                profiler.dump_stats(str(Path(profile_dir) / 'composed.prof'))
        return status
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy_backend.shutdown()


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m boomstab_middleware.compose --nodes JSON``."""
    parser = argparse.ArgumentParser(prog='compose', description=__doc__.split('\n')[0])
    parser.add_argument('--nodes', required=True, help='JSON list of {factory, name, argv}')
    args = parser.parse_args(argv)
    try:
        specs = parse_specs(args.nodes)
    except ValueError as exc:
        print(f'compose: error: {exc}', file=sys.stderr)
        return 2
    return run_composed(specs)


if __name__ == '__main__':
    sys.exit(main())
