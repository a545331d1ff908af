"""A sweep: every controller over seeded random plant variations, locally or on Dask.

One sample is one variant of the scenario (:func:`.sweep_ranges.variant_scenario`, values
from ``(seed, index)`` alone) run in every mode by :func:`.compare.run_comparison` and scored
by :func:`.compare.suite_summary` (the relative reductions against ``off`` on the same
variant, the never-worse check), exactly as one case of ``boomstab compare --suite``. Samples
go out in chunks of consecutive indices to a local process pool (:func:`run_sweep`, all cores
by default) or to a ``distributed.Client`` (``scheduler=ADDRESS``); the rows come back sorted
by index, so the table does not depend on the worker count or the scheduler.

Each sample runs the plant, the estimator and the controller through ``run_closed_loop``
(one numba-compiled plant step per 1 ms, the estimator and controller in Python): one process
per worker, one sample at a time. No batched plant loop: see docs/sweep.md for why and the
measured numbers (``bench/bench_sweep.py``).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Final, TextIO

from boomstab_lab.compare import CONTROLLED, MODES, run_comparison, suite_summary
from boomstab_lab.experiments import LoopSetup
from boomstab_lab.sweep_ranges import SweepRanges, sample_values, variant_scenario
from boomstab_sim.core.scenario import Scenario

__all__ = [
    'SweepJob',
    'SweepProgress',
    'chunk_indices',
    'default_workers',
    'parse_controllers',
    'run_chunk',
    'run_sample',
    'run_sweep',
    'sample_scenario',
]

#: Chunks per worker (reasoning: enough for the progress bar and for balancing uneven samples,
#: few enough that the per-chunk pickling of the job is negligible).
_CHUNKS_PER_WORKER: Final = 4


def parse_controllers(text: str) -> tuple[str, ...]:
    """``'off,pd,...'`` -> the modes in the project's order; ``off`` is always included.

    Raises:
        ValueError: Unknown or repeated mode, or no controlled mode.
    """
    names = [item.strip() for item in text.split(',') if item.strip()]
    for name in names:
        if name not in MODES:
            raise ValueError(f'controllers: unknown mode {name!r} (known: {", ".join(MODES)})')
    if len(set(names)) != len(names):
        raise ValueError('controllers: a mode is listed twice')
    if not any(name in CONTROLLED for name in names):
        raise ValueError('controllers: give at least one of ' + ', '.join(CONTROLLED))
    chosen = {'off', *names}  # off is the reference every reduction is measured against
    return tuple(mode for mode in MODES if mode in chosen)


@dataclass(frozen=True, kw_only=True)
class SweepJob:
    """Everything a worker needs to run any sample (picklable)."""

    setup: LoopSetup
    scenario: Scenario
    ranges: SweepRanges
    seed: int
    modes: tuple[str, ...] = MODES

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f'seed: must be an integer >= 0, got {self.seed!r}')
        if 'off' not in self.modes:
            raise ValueError('modes: off is the reference and must be run')


def sample_scenario(job: SweepJob, index: int) -> tuple[Scenario, dict[str, float]]:
    """Sample ``index``'s scenario and its sampled values (``noise_seed`` included).

    Raises:
        ValueError: The variant is not a valid machine (names the sample and the problem).
    """
    values, noise_seed = sample_values(job.ranges, job.seed, index)
    try:
        scenario = variant_scenario(job.scenario, job.ranges, values, noise_seed=noise_seed,
                                    index=index)
        scenario.plant_params(job.setup.plant_params)  # validates the machine
    except ValueError as exc:
        raise ValueError(f'sample {index} (seed {job.seed}): {exc}') from exc
    return scenario, {**values, 'noise_seed': float(noise_seed)}


def run_sample(job: SweepJob, index: int) -> dict[str, Any]:
    """Sample ``index``: its values and per controlled mode the suite row of the variant.

    Raises:
        ValueError: The variant is not a valid machine, or one of its runs failed (the
            message names the sample and the seed, so the sample can be rerun alone).
    """
    scenario, values = sample_scenario(job, index)
    try:
        row = suite_summary(run_comparison(job.setup, scenario=scenario, modes=job.modes))
    except (ValueError, ArithmeticError) as exc:  # e.g. the plant's state became non-finite
        raise ValueError(f'sample {index} (seed {job.seed}): {type(exc).__name__}: {exc}'
                         ) from exc
    return {'sample': index, 'values': values, 'modes': row['modes']}


def run_chunk(args: tuple[SweepJob, tuple[int, ...]]) -> list[dict[str, Any]]:
    """The samples of one chunk, in order (the function the pool and Dask workers run)."""
    job, indices = args
    return [run_sample(job, index) for index in indices]


def chunk_indices(n_samples: int, workers: int) -> list[tuple[int, ...]]:
    """Consecutive index chunks: about ``4 x workers`` of them (at most one per sample)."""
    if n_samples < 1:
        raise ValueError(f'samples: must be >= 1, got {n_samples}')
    size = max(1, math.ceil(n_samples / (max(workers, 1) * _CHUNKS_PER_WORKER)))
    return [tuple(range(start, min(start + size, n_samples)))
            for start in range(0, n_samples, size)]


def default_workers() -> int:
    """Every core this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


class SweepProgress:
    """A progress bar with the time left, on a stream (stderr by default).

    On a terminal the bar is redrawn in place; otherwise one line is written at most every
    ``interval_s`` and at the end. The estimate of the time left is the mean time per
    finished sample so far times the samples left.
    """

    def __init__(self, total: int, *, stream: TextIO | None = None,
                 clock: Callable[[], float] = time.monotonic, interval_s: float = 5.0,
                 width: int = 30) -> None:
        self.total = total
        self.done = 0
        self._stream = stream if stream is not None else sys.stderr
        self._clock = clock
        self._start = clock()
        self._interval_s = interval_s
        self._last = -math.inf
        self._width = width
        self._tty = bool(getattr(self._stream, 'isatty', lambda: False)())

    def remaining_s(self) -> float:
        """Estimated seconds left (nan before the first sample finishes)."""
        if self.done == 0:
            return math.nan
        return (self._clock() - self._start) / self.done * (self.total - self.done)

    def line(self) -> str:
        """The progress text, e.g. ``[=====     ] 5/10 samples, 12 s elapsed, ~12 s left``."""
        filled = round(self._width * self.done / self.total) if self.total else self._width
        left = self.remaining_s()
        left_text = '?' if math.isnan(left) else _duration(left)
        return (f'sweep [{"=" * filled}{" " * (self._width - filled)}] {self.done}/'
                f'{self.total} samples, {_duration(self._clock() - self._start)} elapsed, '
                f'~{left_text} left')

    def advance(self, n: int) -> None:
        """Count ``n`` more finished samples and redraw when due."""
        self.done += n
        now = self._clock()
        final = self.done >= self.total
        if self._tty:
            self._stream.write('\r' + self.line() + ('\n' if final else ''))
        elif final or now - self._last >= self._interval_s:
            self._stream.write(self.line() + '\n')
            self._last = now
        self._stream.flush()


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f'{seconds:.0f} s'
    if seconds < 3600:
        return f'{seconds / 60:.1f} min'
    return f'{seconds / 3600:.2f} h'


def _local(chunks: Sequence[tuple[SweepJob, tuple[int, ...]]], workers: int
           ) -> Iterator[list[dict[str, Any]]]:
    if workers <= 1 or len(chunks) <= 1:
        for chunk in chunks:
            yield run_chunk(chunk)
        return
    with ProcessPoolExecutor(max_workers=min(workers, len(chunks))) as pool:
        futures = [pool.submit(run_chunk, chunk) for chunk in chunks]
        try:
            for future in as_completed(futures):
                yield future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _dask_client(address: str) -> Any:
    try:
        from distributed import Client  # noqa: PLC0415 - distributed loads only for --scheduler (a heavy import)
    except ImportError as exc:  # pragma: no cover - distributed is in requirements.txt
        raise RuntimeError('--scheduler needs the distributed package '
                           '(pip install distributed)') from exc
    return Client(address, set_as_default=False)  # type: ignore[no-untyped-call]


def _dask(client: Any, chunks: Sequence[tuple[SweepJob, tuple[int, ...]]]
          ) -> Iterator[list[dict[str, Any]]]:
    from distributed import as_completed as dask_completed  # noqa: PLC0415 - distributed loads only for --scheduler (a heavy import)

    futures = client.map(run_chunk, list(chunks), pure=False)
    try:
        for future in dask_completed(futures, loop=client.loop):  # type: ignore[no-untyped-call]
            yield future.result()
    except BaseException:
        client.cancel(futures)
        raise


def run_sweep(job: SweepJob, n_samples: int, *, workers: int | None = None,
              scheduler: str | None = None, progress: SweepProgress | None = None
              ) -> list[dict[str, Any]]:
    """Every sample's row, sorted by index.

    Every variant is built and validated here first, so a bad one is an error before any
    run. Args: ``workers`` (local processes, default every core; 1 runs in this process),
    ``scheduler`` (a Dask scheduler address: the chunks go there instead), ``progress``.

    Raises:
        ValueError: Bad sample count, or a sample that is not a valid machine.
    """
    for index in range(n_samples):
        sample_scenario(job, index)
    n_workers = workers if workers is not None else default_workers()
    if n_workers < 1:
        raise ValueError(f'workers: must be >= 1, got {n_workers}')
    rows: list[dict[str, Any]] = []

    def collect(results: Iterable[list[dict[str, Any]]]) -> None:
        for part in results:
            rows.extend(part)
            if progress is not None:
                progress.advance(len(part))

    if scheduler is not None:
        with _dask_client(scheduler) as client:
            n_workers = max(1, sum(client.nthreads().values()))
            collect(_dask(client, [(job, c) for c in chunk_indices(n_samples, n_workers)]))
    else:
        collect(_local([(job, c) for c in chunk_indices(n_samples, n_workers)], n_workers))
    rows.sort(key=lambda row: int(row['sample']))
    return rows
