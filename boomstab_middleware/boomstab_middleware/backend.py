"""Backend choice and the entry point node executables call.

``rclpy`` where it imports and ``$BOOMSTAB_MIDDLEWARE`` is not ``dds``; otherwise the
ROS-free Cyclone DDS backend. ``BOOMSTAB_MIDDLEWARE=rclpy`` insists on rclpy (an error if it
does not import).
"""

from __future__ import annotations

import functools
import importlib.util
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import FrameType
from typing import Any

from boomstab_middleware.args import RosArgsError
from boomstab_middleware.names import RosNameError
from boomstab_middleware.parameters import ParameterError
from boomstab_middleware.paramfile import ConfigError

__all__ = ['BACKENDS', 'PROFILE_DIR_ENV', 'REPORT_CPU_ENV', 'backend_name', 'message_type',
           'run_node']

BACKENDS = ('rclpy', 'dds')
PROFILE_DIR_ENV = 'BOOMSTAB_PROFILE_DIR'  # set: each node's run is profiled (cProfile, CPU time)
REPORT_CPU_ENV = 'BOOMSTAB_REPORT_CPU'  # 1: each node prints the CPU time of its run at exit


@functools.cache
def backend_name() -> str:
    """'rclpy' or 'dds' (decided once per process).

    Raises:
        RuntimeError: ``BOOMSTAB_MIDDLEWARE`` is unknown, or 'rclpy' without rclpy.
    """
    wanted = os.environ.get('BOOMSTAB_MIDDLEWARE', '').strip().lower()
    if wanted not in ('', *BACKENDS):
        raise RuntimeError(f"BOOMSTAB_MIDDLEWARE='{wanted}': expected 'rclpy' or 'dds'")
    if wanted == 'dds':
        return 'dds'
    has_rclpy = importlib.util.find_spec('rclpy') is not None
    if wanted == 'rclpy' and not has_rclpy:
        raise RuntimeError("BOOMSTAB_MIDDLEWARE='rclpy' but rclpy does not import "
                           '(source a ROS 2 Jazzy install)')
    return 'rclpy' if has_rclpy else 'dds'


def message_type(name: str) -> type[Any]:
    """The message class of the active backend for ``pkg/msg/Name``.

    rclpy: the rosidl-generated class; DDS: the class generated from the .msg definition.
    Cached per backend and name: the nodes build every message through it, and an uncached
    look-up (an import and a name split) cost 3-5 us a message.
    """
    backend = backend_name()
    found = _MESSAGE_TYPES.get((backend, name))  # nodes ask once per message they build
    if found is not None:
        return found
    if backend == 'rclpy':
        from boomstab_middleware import rclpy_backend  # noqa: PLC0415 - needs rclpy

        found = rclpy_backend.message_type(name)
    else:
        from boomstab_middleware.dds_types import message_class  # noqa: PLC0415 - cyclonedds

        found = message_class(name)
    _MESSAGE_TYPES[backend, name] = found
    return found


_MESSAGE_TYPES: dict[tuple[str, str], type[Any]] = {}


def run_node(
    node_factory: Callable[[Any], Any],
    argv: Sequence[str] | None = None,
    *,
    node_name: str,
) -> int:
    """Create the node, build the application on it, and run until shutdown.

    ``node_factory(node)`` builds the application (wiring publishers, subscriptions, timers).
    If the object it returns has a ``run()`` method, that is called instead of spinning (a
    lockstep loop that calls ``node.spin_once``); its return value is the exit status.
    SIGINT and SIGTERM end the run cleanly (status 0).

    Args:
        node_factory: Called once with the node.
        argv: Arguments without the program name (default ``sys.argv[1:]``), incl. ``--ros-args``.
        node_name: Default node name (``-r __node:=`` overrides it).

    Returns:
        Exit status: 0, the ``run()`` result, or 2 after printing a one-line error for a bad
        command line, parameter file or parameter value.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if backend_name() == 'rclpy':
        from boomstab_middleware import rclpy_backend  # noqa: PLC0415 - needs rclpy

        node = rclpy_backend.create_node(argv, node_name)  # rclpy handles SIGINT/SIGTERM
        try:
            return _run_app(node, node_factory)
        finally:
            node.destroy_node()
            rclpy_backend.shutdown()
    return _run_dds(node_factory, argv, node_name)


def _run_app(node: Any, node_factory: Callable[[Any], Any]) -> int:
    """The part both backends share: build the app, then its run() or spin."""
    try:
        app = node_factory(node)
    except (ConfigError, ParameterError) as exc:
        print(f'{node.get_name()}: error: {exc}', file=sys.stderr)
        return 2
    runner = getattr(app, 'run', None)
    profile_dir = os.environ.get(PROFILE_DIR_ENV, '').strip()
    profiler = None
    if profile_dir:  # bench/bench_lockstep.py --profile: CPU time per function of the run
        import cProfile  # noqa: PLC0415 - only when a profile is asked for

        profiler = cProfile.Profile(time.process_time)
        profiler.enable()
    cpu_start = time.process_time()
    try:
        if callable(runner):
            return int(runner() or 0)
        node.spin()
    except KeyboardInterrupt:
        pass
    finally:
        if os.environ.get(REPORT_CPU_ENV, '').strip() not in ('', '0'):
            # For bench/bench_lockstep.py: the CPU time of the run, every thread (DDS's too).
            print(f'{node.get_name()}: cpu {time.process_time() - cpu_start:.3f} s in run',
                  file=sys.stderr, flush=True)
        if profiler is not None:
            profiler.disable()
            Path(profile_dir).mkdir(parents=True, exist_ok=True)
            profiler.dump_stats(str(Path(profile_dir) / f'{node.get_name()}.prof'))
    return 0


def _run_dds(node_factory: Callable[[Any], Any], argv: list[str], node_name: str) -> int:
    from boomstab_middleware.dds_backend import (  # noqa: PLC0415 - needs cyclonedds
        DdsNode,
        MiddlewareError,
        shutdown_default_context,
    )

    try:
        node = DdsNode(node_name, argv)
    except (RosArgsError, ConfigError, RosNameError, ParameterError, MiddlewareError) as exc:
        print(f'{node_name}: error: {exc}', file=sys.stderr)
        return 2

    def on_signal(signum: int, frame: FrameType | None) -> None:
        node.shutdown()

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _run_app(node, node_factory)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        node.destroy_node()
        shutdown_default_context()
