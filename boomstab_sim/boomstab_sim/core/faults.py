"""Deterministic fault injection: the ``faults`` list of a scenario file, applied at exact steps.

A scenario may carry ``faults: [{t, kind, target, duration_s, ...}, ...]``. Every fault is
resolved to whole control steps (``start = round(t / dt)``, ``end = start +
round(duration_s / dt)``, active for ``start <= k < end``), so a run with faults is as
reproducible as one without, in process and in the lockstep node processes alike.

Kinds, targets and their extra keys:

- sensor faults, target ``work_port/extend`` or ``work_port/retract`` (the transducer path
  between the plant and everyone who reads that pressure):

  - ``dropout``: the sensor publishes nothing;
  - ``nan``: it publishes NaN;
  - ``stuck``: it repeats the last value it gave before the fault;
  - ``spike``: single samples offset by ``magnitude_pa`` (Pa), one every ``every_s`` (s,
    default: only the first step);
  - ``noise``: white noise of ``std_pa`` (Pa) added, seeded by ``seed``;
  - ``bias``: a constant ``offset_pa`` (Pa) added;
  - ``drift``: an offset growing at ``rate_pa_s`` (Pa/s) from the fault's start;

- middleware faults, target ``estimate`` (the estimator's messages to the controller):

  - ``delay``: each message arrives ``delay_s`` (s, whole steps) late;
  - ``drop``: a ``fraction`` in [0, 1] of the messages is lost (a seeded draw per step);
  - ``reorder``: each pair of messages arrives swapped (the older one after the newer);

- ``kill``, target a node name (``estimator_node``, ``controller_node``, ``plant_node``,
  ``recorder_node``): the bringup kills that node (SIGKILL) before step ``start``; no
  ``duration_s``.

No ROS, no clock: the step index is an argument.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Final, TypeVar

__all__ = [
    'FAULT_KINDS',
    'KILL_TARGETS',
    'MESSAGE_FAULT_KINDS',
    'MESSAGE_TARGETS',
    'SENSOR_FAULT_KINDS',
    'SENSOR_TARGETS',
    'DropoutSchedule',
    'Fault',
    'MessageFaults',
    'SensorFaults',
    'kill_steps',
    'parse_faults',
]

SENSOR_FAULT_KINDS: Final = ('dropout', 'nan', 'stuck', 'spike', 'noise', 'bias', 'drift')
MESSAGE_FAULT_KINDS: Final = ('delay', 'drop', 'reorder')
FAULT_KINDS: Final = (*SENSOR_FAULT_KINDS, *MESSAGE_FAULT_KINDS, 'kill')
SENSOR_TARGETS: Final = ('work_port/extend', 'work_port/retract')
MESSAGE_TARGETS: Final = ('estimate',)
KILL_TARGETS: Final = ('estimator_node', 'controller_node', 'plant_node', 'recorder_node')

# Extra keys each kind needs (required) or accepts (optional), with their meaning.
_REQUIRED: Final[dict[str, tuple[str, ...]]] = {
    'dropout': (), 'nan': (), 'stuck': (), 'spike': ('magnitude_pa',), 'noise': ('std_pa',),
    'bias': ('offset_pa',), 'drift': ('rate_pa_s',), 'delay': ('delay_s',),
    'drop': ('fraction',), 'reorder': (), 'kill': (),
}
_OPTIONAL: Final[dict[str, tuple[str, ...]]] = {
    'spike': ('every_s',), 'noise': ('seed',), 'drop': ('seed',),
}
_COMMON: Final = ('t', 'kind', 'target', 'duration_s')
_MAX_PRESSURE_PA: Final = 1.0e8  # Pa, 1000 bar: no offset or noise on a 400 bar sensor beyond


@dataclass(frozen=True, kw_only=True)
class Fault:
    """One fault of a scenario (see the module docstring for the kinds).

    Attributes:
        t: Start time (s, >= 0).
        kind: One of :data:`FAULT_KINDS`.
        target: Sensor, topic or node it acts on.
        duration_s: How long it lasts (s, > 0); ``inf`` for the rest of the run; 0 for kill.
        magnitude_pa: Spike offset (Pa).
        every_s: Spike spacing (s); 0: one spike at ``t``.
        std_pa: Noise standard deviation (Pa).
        offset_pa: Bias (Pa).
        rate_pa_s: Drift rate (Pa/s).
        delay_s: Message delay (s).
        fraction: Share of messages dropped, in [0, 1].
        seed: Seed of the noise or drop draws.
    """

    t: float
    kind: str
    target: str
    duration_s: float = math.inf
    magnitude_pa: float = 0.0
    every_s: float = 0.0
    std_pa: float = 0.0
    offset_pa: float = 0.0
    rate_pa_s: float = 0.0
    delay_s: float = 0.0
    fraction: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f'kind: must be one of {", ".join(FAULT_KINDS)}, got {self.kind!r}')
        targets = (SENSOR_TARGETS if self.kind in SENSOR_FAULT_KINDS else
                   MESSAGE_TARGETS if self.kind in MESSAGE_FAULT_KINDS else KILL_TARGETS)
        if self.target not in targets:
            raise ValueError(f'target: a {self.kind} fault acts on one of {", ".join(targets)}, '
                             f'got {self.target!r}')
        if not math.isfinite(self.t) or self.t < 0:
            raise ValueError(f't: must be finite and >= 0 s, got {self.t!r}')
        if self.kind == 'kill':
            if self.duration_s not in (0.0, math.inf):
                raise ValueError('duration_s: a kill has no duration')
        elif math.isnan(self.duration_s) or self.duration_s <= 0:
            raise ValueError(f'duration_s: must be > 0 s, got {self.duration_s!r}')
        for name in ('magnitude_pa', 'offset_pa'):
            value = getattr(self, name)
            if not math.isfinite(value) or abs(value) > _MAX_PRESSURE_PA:
                raise ValueError(f'{name}: must be finite and within +-1e8 Pa (1000 bar), got '
                                 f'{value!r}')
        if not math.isfinite(self.std_pa) or not 0 <= self.std_pa <= _MAX_PRESSURE_PA:
            raise ValueError(f'std_pa: must lie in [0, 1e8] Pa, got {self.std_pa!r}')
        if not math.isfinite(self.rate_pa_s) or abs(self.rate_pa_s) > _MAX_PRESSURE_PA:
            raise ValueError(f'rate_pa_s: must be finite and within +-1e8 Pa/s, got '
                             f'{self.rate_pa_s!r}')
        if not math.isfinite(self.every_s) or self.every_s < 0:
            raise ValueError(f'every_s: must be finite and >= 0 s, got {self.every_s!r}')
        if not math.isfinite(self.delay_s) or not 0 <= self.delay_s <= 60.0:
            raise ValueError(f'delay_s: must lie in [0, 60] s, got {self.delay_s!r}')
        if not math.isfinite(self.fraction) or not 0 <= self.fraction <= 1:
            raise ValueError(f'fraction: must lie in [0, 1], got {self.fraction!r}')
        if self.seed < 0:
            raise ValueError(f'seed: must be >= 0, got {self.seed!r}')

    def steps(self, dt: float) -> tuple[int, int]:
        """``(start, end)`` step indices: active for ``start <= k < end``."""
        start = round(self.t / dt)
        if self.kind == 'kill':
            return start, start
        if math.isinf(self.duration_s):
            return start, 2 ** 62
        return start, start + max(1, round(self.duration_s / dt))


def _number(key: str, value: Any, *, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{key}: expected {"an integer" if integer else "a number"}, got '
                         f'{value!r}')
    if integer and not isinstance(value, int):
        raise ValueError(f'{key}: expected an integer, got {value!r}')
    if not integer and math.isnan(float(value)):
        raise ValueError(f'{key}: expected a number, got {value!r}')
    return float(value)


def parse_faults(raw: Any) -> tuple[Fault, ...]:
    """Validate a scenario's ``faults`` list.

    Raises:
        ValueError: ``'faults[i].key: what is wrong'`` for the first problem found (unknown or
            missing key, wrong type, value out of range, key that the kind does not take).
    """
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise ValueError('faults: expected a list of {t, kind, target, duration_s, ...} mappings')
    faults = []
    for index, item in enumerate(raw):
        where = f'faults[{index}]'
        if not isinstance(item, dict):
            raise ValueError(f'{where}: expected a mapping, got {item!r}')
        kind = item.get('kind')
        if not isinstance(kind, str) or kind not in FAULT_KINDS:
            raise ValueError(f'{where}.kind: must be one of {", ".join(FAULT_KINDS)}, got '
                             f'{kind!r}')
        allowed = (*_COMMON, *_REQUIRED[kind], *_OPTIONAL.get(kind, ()))
        for key in item:
            if key not in allowed:
                raise ValueError(f'{where}.{key}: unknown key for a {kind} fault (known: '
                                 f'{", ".join(allowed)})')
        needed = ('t', 'target', *_REQUIRED[kind], *(() if kind == 'kill' else ('duration_s',)))
        for key in needed:
            if key not in item:
                raise ValueError(f'{where}.{key}: missing')
        if not isinstance(item['target'], str):
            raise ValueError(f'{where}.target: expected a string, got {item["target"]!r}')
        values: dict[str, Any] = {'kind': kind, 'target': item['target']}
        for key, value in item.items():
            if key in ('kind', 'target'):
                continue
            if key == 'seed':
                number = _number(f'{where}.seed', value, integer=True)
                values[key] = int(number)
            else:
                values[key] = _number(f'{where}.{key}', value)
        if kind == 'kill':
            values.setdefault('duration_s', 0.0)
        try:
            faults.append(Fault(**values))
        except ValueError as exc:
            raise ValueError(f'{where}.{exc}') from exc
    return tuple(faults)


def kill_steps(faults: Iterable[Fault], dt: float) -> dict[int, tuple[str, ...]]:
    """Step -> the nodes to kill before that step is published."""
    out: dict[int, tuple[str, ...]] = {}
    for fault in faults:
        if fault.kind == 'kill':
            start = fault.steps(dt)[0]
            out[start] = (*out.get(start, ()), fault.target)
    return out


class DropoutSchedule:
    """Which inputs of the lockstep controller a scenario's faults silence at a step.

    A dropout silences a transducer (``extend``, ``retract``) and with it the estimate of that
    step (the estimator misses a pressure); a kill of ``estimator_node`` silences every estimate
    from its step on. The lockstep controller uses it as it uses
    :meth:`MessageFaults.will_arrive`: such a step is answered once the rest of its inputs are
    in, at that exact step, without a wall-clock wait.

    Args:
        faults: The scenario's faults (only dropouts and kills of the estimator are used).
        dt: Control period (s).
    """

    def __init__(self, faults: Iterable[Fault], dt: float) -> None:
        faults = tuple(faults)
        self._spans = [(*f.steps(dt), f.target.rsplit('/', 1)[1])
                       for f in faults if f.kind == 'dropout']
        kills = [f.steps(dt)[0] for f in faults
                 if f.kind == 'kill' and f.target == 'estimator_node']
        self._estimator_killed_at = min(kills) if kills else None

    def at(self, k: int) -> tuple[str, ...]:
        """The silenced transducers at step k (empty: none)."""
        return tuple(name for start, end, name in self._spans if start <= k < end)

    def silenced(self, k: int) -> tuple[str, ...]:
        """Every input with no message at step k: the silenced transducers and ``estimate``."""
        dropped = self.at(k)
        killed = self._estimator_killed_at is not None and k >= self._estimator_killed_at
        return (*dropped, 'estimate') if dropped or killed else ()


class SensorFaults:
    """The sensor faults of a scenario, applied to the two work-port readings step by step.

    Call :meth:`apply` exactly once per step, in step order (the stuck value and the noise
    draws depend on it).

    Args:
        faults: The scenario's faults (others than sensor faults are ignored).
        dt: Control period (s).
    """

    def __init__(self, faults: Iterable[Fault], dt: float) -> None:
        self._dt = dt
        self._faults = [(f, *f.steps(dt)) for f in faults if f.kind in SENSOR_FAULT_KINDS]
        self._rngs = {id(f): random.Random(f.seed) for f, _, _ in self._faults}
        self._last: dict[str, float | None] = dict.fromkeys(SENSOR_TARGETS)
        self._held: dict[int, float | None] = {}

    @property
    def active(self) -> bool:
        """Whether there is any sensor fault at all."""
        return bool(self._faults)

    def apply(self, k: int, p_work_extend: float,
              p_work_retract: float) -> tuple[float | None, float | None]:
        """The readings the transducers give at step k (``None``: nothing is published)."""
        readings: dict[str, float | None] = {SENSOR_TARGETS[0]: float(p_work_extend),
                                             SENSOR_TARGETS[1]: float(p_work_retract)}
        for fault, start, end in self._faults:
            if fault.kind == 'stuck' and k == start:
                self._held[id(fault)] = self._last[fault.target]
            if not start <= k < end:
                continue
            value = readings[fault.target]
            readings[fault.target] = self._faulty(fault, k - start, value)
        for target in SENSOR_TARGETS:
            if readings[target] is not None:
                self._last[target] = readings[target]
        return readings[SENSOR_TARGETS[0]], readings[SENSOR_TARGETS[1]]

    def _faulty(self, fault: Fault, n: int, value: float | None) -> float | None:
        kind = fault.kind
        if kind == 'dropout':
            return None
        if kind == 'nan':
            return math.nan
        if kind == 'stuck':
            held = self._held.get(id(fault))
            return value if held is None else held
        if value is None:
            return None
        if kind == 'spike':
            every = round(fault.every_s / self._dt) if fault.every_s > 0 else 0
            hit = n == 0 if every == 0 else n % every == 0
            return value + fault.magnitude_pa if hit else value
        if kind == 'noise':
            return value + self._rngs[id(fault)].gauss(0.0, fault.std_pa)
        if kind == 'bias':
            return value + fault.offset_pa
        return value + fault.rate_pa_s * n * self._dt  # drift


_T = TypeVar('_T')


class MessageFaults:
    """Middleware faults on one topic: which messages are delivered at each step.

    Message faults are keyed by the step of the message's stamp, so the outcome does not depend
    on wall-clock timing: :meth:`deliver` is called once per step with that step's message (or
    ``None`` if there was none) and returns the messages that arrive during the step, in arrival
    order (each with its own step).

    Args:
        faults: The scenario's faults (only middleware faults on ``topic`` are used).
        dt: Control period (s).
        topic: The topic, one of :data:`MESSAGE_TARGETS`.
    """

    def __init__(self, faults: Iterable[Fault], dt: float, *, topic: str = 'estimate') -> None:
        self._dt = dt
        self._faults = [(f, *f.steps(dt)) for f in faults
                        if f.kind in MESSAGE_FAULT_KINDS and f.target == topic]
        self._pending: list[tuple[int, int, Any]] = []  # (due step, sent step, message)
        self.dropped = 0
        self.delayed = 0

    @property
    def active(self) -> bool:
        """Whether there is any fault on this topic."""
        return bool(self._faults)

    def _fate(self, k: int) -> tuple[str, int]:
        """('drop' | 'deliver', due step) of the message sent at step k."""
        due = k
        for fault, start, end in self._faults:
            if not start <= k < end:
                continue
            if fault.kind == 'drop':
                draw = random.Random(fault.seed * 1_000_003 + k).random()
                if draw < fault.fraction:
                    return 'drop', k
            elif fault.kind == 'delay':
                due = max(due, k + round(fault.delay_s / self._dt))
            elif fault.kind == 'reorder' and (k - start) % 2 == 0 and k + 1 < end:
                due = max(due, k + 1)  # the next one overtakes it
        return 'deliver', due

    def deliver(self, k: int, message: _T | None) -> list[tuple[int, _T]]:
        """The ``(sent step, message)`` pairs that arrive during step k, in arrival order."""
        if message is not None:
            fate, due = self._fate(k)
            if fate == 'drop':
                self.dropped += 1
            else:
                if due > k:
                    self.delayed += 1
                self._pending.append((due, k, message))
        arriving = [(sent, msg) for due, sent, msg in self._pending if due <= k]
        self._pending = [item for item in self._pending if item[0] > k]
        # Overtaken messages arrive after the one sent in this step.
        arriving.sort(key=lambda item: 0 if item[0] == k else 1)
        return arriving

    def will_arrive(self, k: int) -> bool:
        """Whether the message sent at step k arrives within step k (no fault delays or drops it).

        Pure (no draw is consumed); the lockstep controller uses it to answer a step at once
        when its estimate is not coming.
        """
        fate, due = self._fate(k)
        return fate == 'deliver' and due == k


def message_faults_for(faults: Sequence[Fault], dt: float) -> MessageFaults:
    """The :class:`MessageFaults` of the ``estimate`` topic."""
    return MessageFaults(faults, dt, topic='estimate')
