"""fastcdr: the same bytes as cyclonedds' own serializer, and the same messages back."""

from __future__ import annotations

import math
import random
from typing import Any

import pytest

from boomstab_middleware.dds_types import message_class
from boomstab_middleware.fastcdr import decoder, encoder, supported
from boomstab_middleware.nodekit import diagnostic_array, set_stamp_ns

LOOP_TYPES = ('rosgraph_msgs/msg/Clock', 'sensor_msgs/msg/FluidPressure',
              'boomstab_msgs/msg/ValveCommand', 'boomstab_msgs/msg/Estimate',
              'boomstab_msgs/msg/ControllerState', 'boomstab_msgs/msg/BoomState',
              'diagnostic_msgs/msg/DiagnosticArray')


def cyclone_bytes(msg: Any) -> bytes:
    """What cyclonedds' DataWriter.write sends: XCDR1 with its header, padded to 4."""
    data = msg.serialize(use_version_2=False)
    return data.ljust((len(data) + 3) & ~3, b'\0')


def random_message(name: str, rng: random.Random) -> Any:
    if name == 'diagnostic_msgs/msg/DiagnosticArray':
        return diagnostic_array(
            rng.randrange(0, 10**12), name=f'/boom/n{rng.random()}: ü', hardware_id='x' * 7,
            level=rng.choice(('OK', 'WARN', 'ERROR')), message='',
            values={f'k{i}': rng.random() for i in range(rng.randrange(0, 6))})
    msg = message_class(name)()
    for field, value in vars(msg).items():
        if field in ('header', 'clock'):
            stamp = value.stamp if field == 'header' else value
            set_stamp_ns(stamp, rng.randrange(0, 10**12))
            if field == 'header':
                value.frame_id = rng.choice(('', 'boom', 'bööm'))
        elif isinstance(value, bool):
            setattr(msg, field, rng.random() < 0.5)
        elif isinstance(value, int):
            setattr(msg, field, rng.randrange(0, 256))
        elif isinstance(value, float):
            setattr(msg, field, rng.choice((rng.uniform(-1e8, 1e8), -0.0, math.inf,
                                            rng.uniform(-1, 1))))
    return msg


@pytest.mark.parametrize('name', LOOP_TYPES)
def test_every_loop_type_takes_the_fast_path(name: str) -> None:
    assert supported(name)
    assert encoder(name) is not None and decoder(name) is not None


def test_types_with_arrays_keep_cyclonedds_code() -> None:
    assert not supported('rmw_dds_common/msg/ParticipantEntitiesInfo')  # uint8[16] gids
    assert encoder('rmw_dds_common/msg/ParticipantEntitiesInfo') is None


@pytest.mark.parametrize('name', LOOP_TYPES)
def test_same_bytes_and_same_message_back(name: str) -> None:
    rng = random.Random(name)
    encode, decode = encoder(name), decoder(name)
    assert encode is not None and decode is not None
    for _ in range(200):
        msg = random_message(name, rng)
        expected = cyclone_bytes(msg)
        assert encode(msg) == expected
        back = decode(expected)
        assert type(back) is type(msg)
        assert back == type(msg).deserialize(expected)
        assert cyclone_bytes(back) == expected


def test_nan_travels_as_cyclonedds_sends_it() -> None:
    msg = message_class('sensor_msgs/msg/FluidPressure')(fluid_pressure=math.nan)
    encode, decode = encoder('sensor_msgs/msg/FluidPressure'), decoder(
        'sensor_msgs/msg/FluidPressure')
    assert encode is not None and decode is not None
    assert encode(msg) == cyclone_bytes(msg)
    assert math.isnan(decode(cyclone_bytes(msg)).fluid_pressure)


def test_bad_data_is_a_value_error() -> None:
    decode = decoder('boomstab_msgs/msg/Estimate')
    assert decode is not None
    with pytest.raises(ValueError, match='Estimate'):
        decode(b'\x00\x01\x00\x00\x01')
    with pytest.raises(ValueError, match='not plain CDR'):
        decode(b'\x00\x07\x00\x00' + bytes(96))
