"""The bringup's bag at both ends of a run: a clean folder before, a complete bag after.

:func:`finalise_bag` makes a bag whose recorder was killed before closing it complete again
(``reindex``: the messages written so far, indexed).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from boomstab_bringup.children import COMPOSED, RECORDER
from boomstab_bringup.recording import BagRecoveryError, reindex_bag
from boomstab_bringup.supervisor import Supervisor

__all__ = ['finalise_bag', 'prepare_out']


def prepare_out(out: Path) -> Path:
    """Create ``out``; remove an earlier bag in ``out/bag`` and metrics.json; the bag path.

    Raises:
        FileExistsError: ``out/bag`` holds files that are not a bag's.
    """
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


def finalise_bag(bag: Path, supervisor: Supervisor, log: list[str]) -> dict[str, int]:
    """Make sure the bag is complete: closed by the recorder, or reindexed if it was killed."""
    if (bag / 'metadata.yaml').is_file():
        return {}
    if not bag.is_dir():
        log.append(f'no bag was written ({bag} does not exist)')
        return {}
    recorder = next((supervisor.exited(name) for name in supervisor.pids
                     if name in (RECORDER, COMPOSED)), None)
    how = 'killed' if recorder is None or recorder.returncode != 0 else 'stopped'
    try:
        counts = reindex_bag(bag)
    except BagRecoveryError as exc:
        log.append(f'the recorder was {how} before it closed the bag, and reindex failed: {exc}')
        return {}
    log.append(f'the recorder was {how} before it closed the bag: reindexed {bag} '
               f'({sum(counts.values())} messages recovered)')
    return counts
