"""The lockstep chain of the three cores in one process, exactly as the nodes order it.

Step k at t_k = (k * dt_ns) / 1e9 s, the time a ROS stamp carries: plant sample; estimator
update with the measured work-port pressures, the operator command of t_k and the valve command
of step k-1 (0 at step 0); controller update at t_k; the plant integrates [t_k, t_k+1] holding
that command. ``boomstab_lab.closed_loop.run_closed_loop`` has the same order but uses
t_k = k * dt, which differs from the stamp time by one ulp in about 13 % of the steps (see
docs/nodes.md), so the bit-for-bit comparison is made against this chain.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from boomstab_controller.core import Controller, ControllerInput, load_controller_params
from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import load_scenario

NS_PER_S = 1_000_000_000  # [ns/s] definition


@dataclass
class ChainRecord:
    """Per-step signals of one in-process run, indexed by stamp (ns)."""

    stamps_ns: list[int] = field(default_factory=list)
    p_work_extend: list[float] = field(default_factory=list)
    p_work_retract: list[float] = field(default_factory=list)
    u_operator: list[float] = field(default_factory=list)
    estimate: list[dict[str, float]] = field(default_factory=list)
    u_valve: list[float] = field(default_factory=list)
    fallback: list[bool] = field(default_factory=list)
    p_chamber_piston_true: list[float] = field(default_factory=list)


def run_chain(scenario_file: str | Path, *, dt: float = 1e-3) -> ChainRecord:
    """Run the scenario through the shipped-parameter cores in lockstep order."""
    scenario = load_scenario(scenario_file)
    plant = Plant(scenario.plant_params(load_plant_params()), mass_scale=scenario.mass_scale,
                  noise=scenario.noise, seed=scenario.seed)
    estimator = Estimator(load_estimator_params())
    controller = Controller(load_controller_params())
    dt_ns = round(dt * NS_PER_S)
    n_steps = round(scenario.duration_s / dt)
    record = ChainRecord()
    u_valve = 0.0
    for k in range(n_steps + 1):
        t_ns = k * dt_ns
        t_k = t_ns / NS_PER_S
        sample = plant.sample()
        u_operator = scenario.operator_command(t_k)
        estimate = estimator.update(t_k, sample.p_work_extend, sample.p_work_retract,
                                    u_operator, u_valve)
        output = controller.update(t_k, u_operator, ControllerInput.from_estimate(estimate))
        u_valve = output.u_valve
        record.stamps_ns.append(t_ns)
        record.p_work_extend.append(sample.p_work_extend)
        record.p_work_retract.append(sample.p_work_retract)
        record.u_operator.append(u_operator)
        record.estimate.append({name: float(getattr(estimate, name)) for name in (
            'p_chamber_piston', 'p_chamber_rod', 'x_hat', 'v_hat', 'x_ideal', 'x_error',
            'dx_error', 'x_error_norm', 'dx_error_norm', 'mode')})
        record.u_valve.append(u_valve)
        record.fallback.append(output.fallback)
        record.p_chamber_piston_true.append(sample.p_chamber_piston)
        if k < n_steps:
            plant.advance(u_valve, dt)
    return record
