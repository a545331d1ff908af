"""Replay of a paper-scenario bag through the estimator against real time.

Issue 13, target 5: ``boomstab replay`` (``boomstab_bringup.replay.replay_bag``: read the bag,
run every sample through the estimator core, write the output bag with every input message
and the replayed estimates, accuracy.json) at least 200 times real time.

The bag is made here by the project's own in-process recording path: the paper scenario
(Figure 14, shipped files, fuzzy PD) through ``run_closed_loop``, written by
``recording.loopbag.write_run_bag`` in the bringup's layout (MCAP, the same topics the recorder
node writes: 15,001 stamps x 9 topics). Baselines of the same run, on that bag: reading it
alone (``read_bag`` and a pass over its messages), and reading it plus decoding the four
input topics' messages.

Prints ``name: value`` lines; the replay's real-time factor beside the 200x target.

Usage: python bench/bench_replay.py [--repeats N] [--keep DIR]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from boomstab_bringup.recording.bagread import read_bag
from boomstab_bringup.recording.loopbag import write_run_bag
from boomstab_bringup.replay import DEFAULT_TOPIC_MAP, replay_bag
from boomstab_lab.experiments import LoopSetup, run_knobs

TARGET_FACTOR = 200.0  # x real time (issue 13, target 5)


def _best(call: Callable[[], object], repeats: int) -> float:
    walls = []
    for _ in range(repeats):
        began = time.perf_counter()
        call()
        walls.append(time.perf_counter() - began)
    return min(walls)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=3, help='runs of each (fastest kept)')
    parser.add_argument('--keep', type=Path, help='write the bag and replays here')
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        setup = LoopSetup.load()
        record = run_knobs(setup, setup.shipped_knobs('fuzzy_pd'))
        bag = write_run_bag(record, folder / 'paper_fuzzy_pd_bag')
        duration = float(record.t[-1] - record.t[0])
        inputs = {source.topic for source in DEFAULT_TOPIC_MAP.inputs.values()}

        def read_only() -> None:
            contents = read_bag(bag)
            for _conn, _t_ns, _raw in contents.iter_messages():
                pass

        def read_and_decode() -> None:
            contents = read_bag(bag)
            typestore = contents.typestore
            for conn, _t_ns, raw in contents.iter_messages():
                if conn.topic in inputs:
                    typestore.deserialize_cdr(raw, conn.msgtype)

        runs = iter(range(10 ** 6))

        def replay() -> None:
            replay_bag(bag, folder / f'replay_{next(runs)}')

        replay()  # warm: imports, typestore
        read_wall = _best(read_only, args.repeats)
        decode_wall = _best(read_and_decode, args.repeats)
        replay_wall = _best(replay, args.repeats)
        messages = len(read_bag(bag).messages)

    factor = duration / replay_wall
    verdict = 'met' if factor >= TARGET_FACTOR else 'MISSED'
    print(f'bag: paper scenario, fuzzy PD, {duration:.1f} s, {messages} messages '
          f'(write_run_bag, MCAP)')
    print(f'baseline read bag alone: {read_wall:.3f} s = {duration / read_wall:.0f}x real time')
    print(f'baseline read + decode inputs: {decode_wall:.3f} s = '
          f'{duration / decode_wall:.0f}x real time')
    print(f'replay_bag wall: {replay_wall:.3f} s')
    print(f'replay real-time factor: {factor:.1f}x (target >= {TARGET_FACTOR:.0f}x: {verdict})')
    print(f'replay / read alone: {replay_wall / read_wall:.1f}x the time')


if __name__ == '__main__':
    main()
