"""QoS of the DDS backend: a seam QosProfile as Cyclone DDS Qos, as rmw_cyclonedds_cpp sets it.

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`).
"""

from __future__ import annotations

from typing import Any

from cyclonedds.core import Policy, Qos
from cyclonedds.util import duration

from boomstab_middleware.qos import Durability, History, QosProfile, Reliability
from boomstab_middleware.typestore import type_hash


def dds_qos(profile: QosProfile, *, user_data: bytes) -> Qos:
    """Reader/writer QoS for a profile.

    As rmw_cyclonedds_cpp's create_readwrite_qos sets it, with XCDR1 pinned.
    """
    if profile.history is History.KEEP_ALL:
        history = Policy.History.KeepAll
    else:
        history = Policy.History.KeepLast(depth=profile.depth)
    policies: list[Any] = [
        Policy.WriterDataLifecycle(autodispose=False),
        history,
        (Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True))
         if profile.reliability is Reliability.RELIABLE else Policy.Reliability.BestEffort),
        Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)),
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.Userdata(data=user_data),
    ]
    if profile.durability is Durability.TRANSIENT_LOCAL:
        policies.append(Policy.Durability.TransientLocal)
        policies.append(Policy.DurabilityService(
            cleanup_delay=0, history=history, max_samples=-1, max_instances=-1,
            max_samples_per_instance=-1))
    else:
        policies.append(Policy.Durability.Volatile)
    return Qos(*policies)


def _typehash_user_data(ros_type: str) -> bytes:
    return f'typehash={type_hash(ros_type)};'.encode('ascii')


