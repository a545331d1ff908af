"""rosbag2 MCAP recording (streamed, bounded loss on a crash) and recovery of killed bags."""

from boomstab_bringup.recording.bag_writer import (
    QOS_RELIABLE_DEFAULT,
    QOS_SENSOR_DATA,
    BagRecorder,
    qos_profile,
)
from boomstab_bringup.recording.reindex import BagRecoveryError, reindex_bag, scan_mcap

__all__ = [
    'QOS_RELIABLE_DEFAULT',
    'QOS_SENSOR_DATA',
    'BagRecorder',
    'BagRecoveryError',
    'qos_profile',
    'reindex_bag',
    'scan_mcap',
]
