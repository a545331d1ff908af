"""plant_node's real-time accounting wiring, fed through its callbacks on a DDS node without
peers (the counts that do not depend on how fast this machine is)."""

from __future__ import annotations

import random
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from boomstab_middleware import message_type
from boomstab_middleware.dds_backend import DdsContext, DdsNode
from boomstab_middleware.nodekit import set_stamp_ns
from boomstab_sim.plant_node import PlantNode

STEP_NS = 1_000_000  # 1 ms


@pytest.fixture
def context() -> Iterator[DdsContext]:
    ctx = DdsContext(domain_id=random.randint(1, 230))
    try:
        yield ctx
    finally:
        ctx.close()


def plant_node(context: DdsContext, tmp_path: Path, *, lockstep: bool) -> Any:
    scenario = tmp_path / 'scenario.yaml'
    scenario.write_text('name: s\nduration_s: 0.01\ncommand: [{t: 0.0, u: 0.5}]\n',
                        encoding='utf-8')
    node = DdsNode('plant_node', ['--ros-args', '-r', '__ns:=/boom', '-p',
                                  f'scenario_file:={scenario}', '-p',
                                  f'lockstep:={str(lockstep).lower()}'], context=context)
    return PlantNode(node)


def command(t_ns: int, value: float = 0.25) -> Any:
    msg = message_type('boomstab_msgs/msg/ValveCommand')(command=value, source=1)
    set_stamp_ns(msg.header.stamp, t_ns)
    return msg


def test_real_time_plant_counts_the_commands_it_receives(context: DdsContext,
                                                         tmp_path: Path) -> None:
    plant = plant_node(context, tmp_path, lockstep=False)
    start = time.monotonic() - 1.0  # a schedule 1 s in the past: every latency is > 0
    for k in range(3):  # what _run_realtime does per period, on a schedule in the past
        plant._publish_step(k)
        plant.deadlines.start_period(k, due_s=start + k * 1e-3, published_s=start + k * 1e-3)
    plant._on_valve_command(command(0))
    plant._on_valve_command(command(2 * STEP_NS))
    plant._on_valve_command(command(2 * STEP_NS))  # a second answer to step 2
    plant._on_valve_command(command(STEP_NS + 1))  # a stamp off the 1 ms grid
    plant._on_valve_command(command(7 * STEP_NS))  # a step never published
    plant._on_valve_command(command(STEP_NS, value=float('nan')))  # rejected: no answer
    summary = plant.deadlines.summary(now_s=time.monotonic() + 10.0)
    assert summary.periods == 3
    assert summary.unanswered == 1  # step 1: its only command was rejected
    assert summary.unexpected == 3
    assert summary.latency_max_s >= summary.latency_p50_s > 0.0
    assert plant.counters['rejected_valve_commands'] == 1


def test_warm_up_leaves_the_nodes_plant_as_it_was(context: DdsContext, tmp_path: Path) -> None:
    plant = plant_node(context, tmp_path, lockstep=False)
    before = plant.plant.sample()
    plant._warm_up()
    assert plant.plant.sample() == before


def test_lockstep_plant_counts_no_deadlines(context: DdsContext, tmp_path: Path) -> None:
    plant = plant_node(context, tmp_path, lockstep=True)
    plant._publish_step(0)
    plant._on_valve_command(command(0))
    summary = plant.deadlines.summary(now_s=1e9)
    assert (summary.periods, summary.unexpected) == (0, 0)
