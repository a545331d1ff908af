"""The lockstep chain of the three cores in one process, exactly as the nodes order it.

The lab's stepper (``boomstab_lab.stepper.LoopStepper``, which every in-process run uses): step k
at t_k = (k * dt_ns) / 1e9 s, the time a ROS stamp carries: plant sample; estimator update with
the measured work-port pressures, the operator command of t_k and the valve command of step
k-1 (0 at step 0); controller update at t_k; the plant integrates [t_k, t_k+1] holding that
command.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from boomstab_controller.core import Controller, load_controller_params
from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_lab.stepper import LoopStepper
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import load_scenario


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
    stepper = LoopStepper(plant, dt=dt, estimator=Estimator(load_estimator_params()),
                          controller=Controller(load_controller_params()),
                          operator=lambda t, _sample: scenario.operator_command(t))
    n_steps = round(scenario.duration_s / dt)
    record = ChainRecord()
    for k in range(n_steps + 1):
        t_ns = k * stepper.dt_ns
        result = stepper.step(advance=k < n_steps)
        sample, estimate = result.sample, result.estimate
        record.stamps_ns.append(t_ns)
        record.p_work_extend.append(sample.p_work_extend)
        record.p_work_retract.append(sample.p_work_retract)
        record.u_operator.append(result.u_operator)
        record.estimate.append({name: float(getattr(estimate, name)) for name in (
            'p_chamber_piston', 'p_chamber_rod', 'x_hat', 'v_hat', 'x_ideal', 'x_error',
            'dx_error', 'x_error_norm', 'dx_error_norm', 'mode')})
        record.u_valve.append(result.u_valve)
        record.fallback.append(result.output.fallback)
        record.p_chamber_piston_true.append(sample.p_chamber_piston)
    return record
