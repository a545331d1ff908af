"""estimator_node's messages <-> the estimator core's dataclasses (copies of fields, no maths)."""

from __future__ import annotations

from typing import Any

from boomstab_estimator.core import Estimate
from boomstab_middleware import message_type
from boomstab_middleware.nodekit import set_stamp_ns

__all__ = ['estimate_message']

_FLOAT_FIELDS = ('p_chamber_piston', 'p_chamber_rod', 'x_hat', 'v_hat', 'x_ideal', 'x_error',
                 'dx_error', 'x_error_norm', 'dx_error_norm')


def estimate_message(stamp_ns: int, estimate: Estimate) -> Any:
    """boomstab_msgs/Estimate for one estimator output, stamped with its sample time."""
    msg = message_type('boomstab_msgs/msg/Estimate')()
    set_stamp_ns(msg.header.stamp, stamp_ns)
    msg.mode = int(estimate.mode)
    for name in _FLOAT_FIELDS:
        setattr(msg, name, float(getattr(estimate, name)))
    msg.degraded = bool(estimate.degraded)
    msg.rejected_samples = int(estimate.rejected_samples)
    return msg
