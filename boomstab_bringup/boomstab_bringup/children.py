"""What the bringup learns from its children: their events (:mod:`boomstab_middleware.events`).

The bringup reads nothing else of a child's output. :class:`Progress` follows the recorder
(``recorder_ready``, ``recorder_progress``, ``recorded``) and shows it on the terminal;
:class:`FaultKiller` carries out the plant's ``kill_request`` and collects its
``controller_gap`` reports; :class:`DeadlineBlock` keeps the real-time plant's ``deadlines``
account for metrics.json. Each takes events only from the child that sends them (or from the
one process of a composed run).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from typing import Any

from boomstab_bringup.supervisor import Supervisor

__all__ = ['COMPOSED', 'PLANT', 'RECORDER', 'DeadlineBlock', 'FaultKiller', 'Progress']

RECORDER = 'recorder_node'
PLANT = 'plant_node'
COMPOSED = 'composed'  # the one child of a composed run (its log: logs/composed.log)


class Progress:
    """The recorder's progress events, and the terminal display of them."""

    def __init__(self, duration_s: float, *, show: bool) -> None:
        self.duration_s = duration_s
        self.show = show
        self.t_s: float | None = None
        self.messages = 0
        self.ready = False
        self.counts: dict[str, int] = {}  # messages written per topic, once the bag is closed
        self.started = time.monotonic()
        self._lock = threading.Lock()
        self._last_print = 0.0
        self._tty = sys.stderr.isatty()

    def on_event(self, name: str, event: dict[str, Any]) -> None:
        """Take the recorder's events."""
        if name not in (RECORDER, COMPOSED):
            return
        kind = event['event']
        if kind == 'recorder_ready':
            self.ready = True
        elif kind == 'recorded':
            self.counts = {str(topic): int(n) for topic, n in event['counts'].items()}
        elif kind == 'recorder_progress':
            with self._lock:
                if event.get('t_s') is not None:
                    self.t_s = max(0.0, float(event['t_s']))
                self.messages = int(event['messages'])
            self.display()

    def display(self, *, final: bool = False) -> None:
        """Print the progress line (at most every 0.2 s on a terminal, 5 s elsewhere)."""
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


class FaultKiller:
    """Scheduled ``kill`` faults: plant_node asks (a ``kill_request``), this kills and confirms.

    The plant sends ``kill_request`` (node, before_step) and waits; the named node is sent
    SIGKILL, reaped, and the plant is sent SIGUSR1 to publish that step. The kill thus lands
    between two steps, the same step in every run.
    """

    def __init__(self) -> None:
        self.supervisor: Supervisor | None = None
        self.killed: list[tuple[str, int]] = []
        self.gaps: list[tuple[float, int]] = []  # (wall s, steps at closed centre)

    def on_event(self, name: str, event: dict[str, Any]) -> None:
        """Take the plant's ``controller_gap`` and ``kill_request`` events."""
        if name not in (PLANT, COMPOSED) or self.supervisor is None:
            return
        if event['event'] == 'controller_gap':
            self.gaps.append((float(event['gap_s']), int(event['closed_centre_steps'])))
        elif event['event'] == 'kill_request':
            threading.Thread(target=self._kill, daemon=True,
                             args=(str(event['node']), int(event['before_step']))).start()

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


class DeadlineBlock:
    """The real-time plant's ``deadlines`` event (its account at the end of the run)."""

    def __init__(self) -> None:
        self.summary: dict[str, Any] | None = None

    def on_event(self, name: str, event: dict[str, Any]) -> None:
        """Take the plant's ``deadlines`` event."""
        if name in (PLANT, COMPOSED) and event['event'] == 'deadlines':
            self.summary = {key: value for key, value in event.items() if key != 'event'}

    def block(self, backend: str) -> dict[str, Any]:
        """metrics.json's ``realtime`` block (the plant's figures, wall time per plant time)."""
        summary = self.summary
        if summary is None:
            return {'backend': backend, 'error': 'plant_node sent no deadlines event'}
        plant_s = summary['periods'] * summary['period_s']
        return {'backend': backend, **summary, 'plant_s': plant_s,
                'wall_per_plant': (plant_s + summary['slip_s']) / plant_s if plant_s else None}
