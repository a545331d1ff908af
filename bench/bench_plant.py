"""Real-time factor of the plant step: numba-compiled ROS2 vs the same step in plain Python.

Both are measured in this run on the paper scenario's state trajectory; the plain-Python
baseline runs a shorter stretch (it is ~100x slower) and is scaled per simulated second.
Also reports one full 15 s paper run through the in-process closed loop.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from boomstab_lab.closed_loop import run_closed_loop
from boomstab_sim.core.integrator import advance, advance_py
from boomstab_sim.core.params import PlantParams, load_plant_params, pack_params
from boomstab_sim.core.plant import initial_state
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

DT = 1e-3


def _stepping_time(step: Callable[..., Any], params: PlantParams, seconds: float) -> float:
    plant_params = params
    arr = pack_params(plant_params)
    x = initial_state(plant_params)
    n = round(seconds / DT)
    began = time.perf_counter()
    for k in range(n):
        u = 1.0 if k * DT >= 0.05 else 0.0
        x = step(x, u, arr, DT, params.integrator_substeps, params.integrator_jacobian_interval)
    return time.perf_counter() - began


def main() -> None:
    params = load_plant_params()
    advance(initial_state(params), 0.0, pack_params(params), DT, 1, 1)  # compile / load cache
    compiled_span = 2.0  # simulated seconds
    plain_span = 0.1
    compiled = _stepping_time(advance, params, compiled_span)
    plain = _stepping_time(advance_py, params, plain_span)
    rtf_compiled = compiled_span / compiled
    rtf_plain = plain_span / plain
    print(f'sub-steps per 1 ms: {params.integrator_substeps}, Jacobian every '
          f'{params.integrator_jacobian_interval}')
    print(f'plain Python step : {1e6 * plain / round(plain_span / DT):9.1f} us per 1 ms step, '
          f'real-time factor {rtf_plain:7.3f}x')
    print(f'numba step        : {1e6 * compiled / round(compiled_span / DT):9.1f} us per 1 ms '
          f'step, real-time factor {rtf_compiled:7.1f}x')
    print(f'speed-up numba / plain: {rtf_compiled / rtf_plain:.0f}x')
    scenario = load_scenario(paper_scenario_path())
    began = time.perf_counter()
    run_closed_loop(scenario, plant_params=params)
    wall = time.perf_counter() - began
    print(f'paper scenario (15 s) through run_closed_loop: {wall:.2f} s wall, '
          f'{scenario.duration_s / wall:.1f}x real time')


if __name__ == '__main__':
    main()
