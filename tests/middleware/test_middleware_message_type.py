"""message_type is looked up once per name: the same class every call, the backend's own."""

from __future__ import annotations

from boomstab_middleware import backend_name, message_type
from boomstab_middleware.dds_types import message_class


def test_message_type_is_the_backends_class_every_time() -> None:
    dds = backend_name() == 'dds'  # .venv has no rclpy
    for name in ('sensor_msgs/msg/FluidPressure', 'boomstab_msgs/msg/ValveCommand'):
        first = message_type(name)
        assert message_type(name) is first
        assert not dds or first is message_class(name)
    assert message_type('sensor_msgs/msg/FluidPressure') is not message_type(
        'boomstab_msgs/msg/ValveCommand')
