"""The bringup's node processes seen from /proc: resident size and CPU time, sampled.

Used by ``bench_lockstep.py`` (CPU seconds per node) and ``bench_memory.py`` (VmRSS per node over
the run). Linux only; no dependency beyond the standard library.
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ['NodeSample', 'ProcessWatch', 'children_by_node']

_TICKS = os.sysconf('SC_CLK_TCK')  # [ticks/s] of utime/stime in /proc/<pid>/stat
_NODES = {'boomstab_bringup.recorder_node': 'recorder_node',
          'boomstab_estimator.estimator_node': 'estimator_node',
          'boomstab_controller.controller_node': 'controller_node',
          'boomstab_sim.plant_node': 'plant_node'}


def _stat(pid: int) -> tuple[int, float] | None:
    """(parent pid, CPU seconds user + system) of a process; None once it is gone."""
    try:
        text = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    fields = text[text.rindex(')') + 2:].split()
    return int(fields[1]), (int(fields[11]) + int(fields[12])) / _TICKS


def _rss_kib(pid: int) -> int | None:
    """VmRSS of a process (KiB); None once it is gone."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def children_by_node(parent: int) -> dict[str, int]:
    """Node name -> pid of the bringup's children (recognised by their ``-m`` module)."""
    found: dict[str, int] = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        stat = _stat(int(entry))
        if stat is None or stat[0] != parent:
            continue
        try:
            argv = Path(f'/proc/{entry}/cmdline').read_bytes().split(b'\0')
        except OSError:
            continue
        for word in argv:
            name = _NODES.get(word.decode(errors='replace'))
            if name is not None:
                found[name] = int(entry)
    return found


@dataclass
class NodeSample:
    """What was seen of one node: (wall s since start, VmRSS KiB) samples and CPU seconds."""

    pid: int
    rss: list[tuple[float, int]] = field(default_factory=list)
    cpu_s: float = 0.0


class ProcessWatch:
    """Sample the bringup's children every ``period_s`` in a thread until :meth:`stop`.

    Args:
        parent: pid of the bringup process.
        period_s: Sampling period (wall clock).
    """

    def __init__(self, parent: int, *, period_s: float = 0.5) -> None:
        self.parent = parent
        self.period_s = period_s
        self.nodes: dict[str, NodeSample] = {}
        self.started = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            self.sample()
            self._stop.wait(self.period_s)

    def sample(self) -> None:
        """One sample of every child (new children are picked up)."""
        now = time.monotonic() - self.started
        for name, pid in children_by_node(self.parent).items():
            node = self.nodes.setdefault(name, NodeSample(pid=pid))
            if node.pid != pid:
                continue
            stat = _stat(pid)
            rss = _rss_kib(pid)
            if stat is None or rss is None:
                continue
            node.cpu_s = stat[1]
            node.rss.append((now, rss))

    def stop(self) -> dict[str, NodeSample]:
        """Stop sampling; the samples per node."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        return self.nodes
