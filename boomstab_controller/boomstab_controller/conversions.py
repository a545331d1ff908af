"""controller_node's messages <-> the controller core's dataclasses (copies, no maths)."""

from __future__ import annotations

from typing import Any

from boomstab_controller.core import ControllerInput, ControllerOutput
from boomstab_middleware import message_type, stamp_to_seconds
from boomstab_middleware.nodekit import set_stamp_ns

__all__ = ['controller_input_from_message', 'controller_state_message', 'valve_command_message']

_STATE_FIELDS = ('kp', 'kd', 'x_error_norm', 'dx_error_norm', 'correction', 'u_operator',
                 'u_valve')


def controller_input_from_message(msg: Any) -> ControllerInput:
    """The controller's inputs from a boomstab_msgs/Estimate (t from its header stamp)."""
    return ControllerInput(t=stamp_to_seconds(msg.header.stamp), x_error=float(msg.x_error),
                           dx_error=float(msg.dx_error), x_error_norm=float(msg.x_error_norm),
                           dx_error_norm=float(msg.dx_error_norm), degraded=bool(msg.degraded),
                           p_chamber_piston=float(msg.p_chamber_piston),
                           p_chamber_rod=float(msg.p_chamber_rod), mode=int(msg.mode))


def valve_command_message(stamp_ns: int, output: ControllerOutput, *, mode: str) -> Any:
    """boomstab_msgs/ValveCommand for one controller output.

    Source: FALLBACK when the core fell back to the operator's command, OPERATOR in mode
    ``'off'`` (the conventional system: the operator's command, headroom-scaled), otherwise
    CONTROLLER.
    """
    valve_command = message_type('boomstab_msgs/msg/ValveCommand')
    msg = valve_command()
    set_stamp_ns(msg.header.stamp, stamp_ns)
    msg.command = float(output.u_valve)
    if output.fallback:
        msg.source = valve_command.FALLBACK
    elif mode == 'off':
        msg.source = valve_command.OPERATOR
    else:
        msg.source = valve_command.CONTROLLER
    return msg


def controller_state_message(stamp_ns: int, output: ControllerOutput) -> Any:
    """boomstab_msgs/ControllerState for one controller output."""
    msg = message_type('boomstab_msgs/msg/ControllerState')()
    set_stamp_ns(msg.header.stamp, stamp_ns)
    for name in _STATE_FIELDS:
        setattr(msg, name, float(getattr(output, name)))
    msg.fallback = bool(output.fallback)
    return msg
