"""``boomstab reindex BAG``: recover a bag whose recorder was killed before it closed the bag."""

from __future__ import annotations

import argparse
from pathlib import Path

from boomstab_bringup.recording import BagRecoveryError, reindex_bag

NAME = 'reindex'
HELP = 'recover a rosbag2 MCAP bag left without summary and metadata.yaml by a killed recorder'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's options."""
    parser.add_argument('bag', type=Path, help='bag folder (holds one .mcap file)')


def run(args: argparse.Namespace) -> int:
    """Rebuild the bag and print what was recovered per topic."""
    try:
        counts = reindex_bag(args.bag)
    except BagRecoveryError as exc:
        print(f'boomstab reindex: error: {exc}')
        return 1
    for topic, count in sorted(counts.items()):
        print(f'{count:>8}  {topic}')
    print(f'recovered {sum(counts.values())} messages into {args.bag} '
          f'(damaged original kept beside it as *.mcap.damaged)')
    return 0
