"""The lab's one stepper: the nodes' order, the stamp time base, the valve command's checks."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pytest

from boomstab_lab.stepper import LoopStepper, step_time
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import control_times


@dataclass
class _Echo:
    """An estimator that records what it is given and returns it."""

    calls: list[tuple[float, ...]] = field(default_factory=list)

    def update(self, t: float, p_work_extend: float, p_work_retract: float,
               u_operator: float, u_valve: float) -> tuple[float, ...]:
        self.calls.append((t, p_work_extend, p_work_retract, u_operator, u_valve))
        return self.calls[-1]


@dataclass
class _Constant:
    """A controller that sends a fixed offset to the operator's command."""

    offset: float
    seen: list[Any] = field(default_factory=list)

    def update(self, t: float, u_operator: float, estimate: Any) -> Any:
        self.seen.append(estimate)
        return type('Output', (), {'u_valve': u_operator + self.offset})()


def test_steps_in_the_nodes_order_on_the_stamp_grid():
    plant = Plant(load_plant_params())
    estimator, controller = _Echo(), _Constant(0.1)
    stepper = LoopStepper(plant, dt=1e-3, estimator=estimator, controller=controller,
                          operator=lambda t, _sample: 0.5)
    results = [stepper.step(advance=k < 29) for k in range(30)]
    assert [r.t for r in results] == control_times(0.029, 1e-3).tolist()
    assert [r.t for r in results] == [step_time(k, 1_000_000) for k in range(30)]
    # The estimator sees the valve command of the step before (0 at step 0).
    assert [call[4] for call in estimator.calls] == [0.0] + [0.6] * 29
    assert controller.seen == estimator.calls  # the controller gets this step's estimate
    assert all(r.u_valve == pytest.approx(0.6) for r in results)
    assert plant.t == pytest.approx(0.029)  # the last instant is not integrated
    assert results[3].sample.p_work_extend > results[0].sample.p_work_extend  # the valve fed


def test_without_a_controller_the_valve_gets_the_operator_command():
    stepper = LoopStepper(Plant(load_plant_params()), dt=1e-3)
    assert stepper.step(-0.3).u_valve == -0.3
    assert stepper.step(0.2).estimate is None


@pytest.mark.parametrize('offset', [0.7, float('nan')])
def test_a_valve_command_outside_the_valve_is_an_error(offset):
    stepper = LoopStepper(Plant(load_plant_params()), dt=1e-3, controller=_Constant(offset))
    with pytest.raises(ValueError, match='u_valve'):
        stepper.step(0.5)


def test_bad_arguments_are_errors():
    with pytest.raises(ValueError, match='dt'):
        LoopStepper(Plant(load_plant_params()), dt=0.0)
    with pytest.raises(ValueError, match='operator'):
        LoopStepper(Plant(load_plant_params()), dt=1e-3).step()
