"""In-process closed loop against real time, with its baselines measured in the same run.

Issue 13, target 3: the paper scenario's closed loop (plant, estimator, fuzzy PD; shipped
parameter files) through ``lab.closed_loop.run_closed_loop`` runs at least 200 times real time
on one core (this process is pinned to one CPU). Baselines of the same run:

- ``per-step plant loop``: the plant alone stepped period by period in Python
  (``Plant.advance``, numba ROS2, 10 sub-steps per 1 ms) with the closed loop's recorded valve
  command: what any per-step loop around this plant costs before an estimator or controller.
- ``solve_ivp Radau``: the same right-hand side (``model.plant_rhs``, the compiled one the
  integrator calls) through ``scipy.integrate.solve_ivp(method='Radau')``, restarted every
  period with that period's valve command held (the command changes every 1 ms), over a window
  of the scenario (``--radau-window``, default 2.0-3.0 s: the start of the extension, CBVs
  opening). Its tolerance is matched to the fixed-step integrator's accuracy in the same run,
  per period (what a tolerance controls; over many periods both trajectories' differences
  grow through the poppets' stop-and-go, whatever the tolerance): from each period's state of
  the shipped trajectory, ROS2 (10 sub-steps) and Radau are compared with ROS2 at 10x the
  sub-steps (error 100x smaller for a second-order method), error = max over periods and
  states of ``|x - x_ref| / STATE_SCALE``; the loosest ``rtol`` in 1e-3 ... 1e-8 (``atol =
  rtol * STATE_SCALE``) whose error is no larger than ROS2's is used, and that run is timed.
  The counterbalance poppets' inelastic impacts on their stops (``model.seat_impacts``) come
  where ROS2 applies them, after each 0.1 ms sub-step: a period in which a poppet reached a
  stop is integrated again in those sub-steps with the impacts between.

Prints ``name: value`` lines: each real-time factor (plant seconds per wall second), the
closed loop's factor against the 200x target (met / MISSED) and against each baseline.

Usage: python bench/bench_in_process.py [--radau-window T0 T1] [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence

import numpy as np
from scipy.integrate import solve_ivp

from boomstab_controller.core import Controller
from boomstab_estimator.core import Estimator
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.experiments import (
    LoopSetup,
    controller_params_for,
    estimator_params_for,
)
from boomstab_sim.core import model as m
from boomstab_sim.core.integrator import STATE_SCALE, advance, plant_rhs_jit
from boomstab_sim.core.plant import Plant

TARGET_FACTOR = 200.0  # x real time (issue 13, target 3)
DT = 1e-3  # s, control period (seed Section 7: 1 kHz)
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)


def _closed_loop(setup: LoopSetup) -> tuple[float, np.ndarray]:
    knobs = setup.shipped_knobs('fuzzy_pd')
    estimator = Estimator(estimator_params_for(setup.estimator_params, knobs))
    controller = Controller(controller_params_for(setup.controller_params, knobs))
    began = time.perf_counter()
    record = run_closed_loop(setup.scenario, plant_params=setup.plant_params,
                             estimator=estimator, controller=controller, dt=DT)
    return time.perf_counter() - began, np.asarray(record['u_valve'])


def _plant_loop(setup: LoopSetup, u_valve: np.ndarray) -> tuple[float, np.ndarray]:
    """The plant alone, period by period; returns the wall time and the state at each t_k."""
    scenario = setup.scenario
    plant = Plant(scenario.plant_params(setup.plant_params), mass_scale=scenario.mass_scale,
                  noise=scenario.noise, seed=scenario.seed)
    states = np.empty((len(u_valve), m.N_STATES))
    began = time.perf_counter()
    for k in range(len(u_valve) - 1):
        states[k] = plant._state  # the state itself, no copy (timing)
        plant.advance(float(u_valve[k]), DT)
    wall = time.perf_counter() - began
    states[-1] = plant.state
    return wall, states


def _ros2_local(states: np.ndarray, u: np.ndarray, params: np.ndarray, substeps: int,
                jacobian_interval: int) -> np.ndarray:
    """ROS2 over each period from that period's state of the trajectory ``states``."""
    return np.array([advance(states[k], float(u_k), params, DT, substeps, jacobian_interval)
                     for k, u_k in enumerate(u)])


def _radau_segment(x: np.ndarray, u: float, params: np.ndarray, span: float, rtol: float,
                   atol: np.ndarray) -> tuple[np.ndarray, bool]:
    """``x`` after ``span`` s of Radau holding ``u``; whether a poppet left [0, 1] on the way."""
    solution = solve_ivp(lambda t, y: plant_rhs_jit(t, y, u, params), (0.0, span), x,
                         method='Radau', rtol=rtol, atol=atol)
    if not solution.success:
        raise RuntimeError(f'Radau failed: {solution.message}')
    strokes = solution.y[[i_y for i_y, _ in m.POPPET_STATES]]
    crossed = bool(np.any(strokes < 0.0) or np.any(strokes > 1.0))
    return solution.y[:, -1].copy(), crossed


def _radau_local(states: np.ndarray, u: np.ndarray, params: np.ndarray, rtol: float,
                 substeps: int) -> tuple[float, np.ndarray]:
    """Radau over each period from that period's state, timed.

    The poppets' impacts on their stops (``model.seat_impacts``) come where ROS2 applies them,
    after each of its sub-steps: a period in which a poppet reached a stop is integrated again
    as ``substeps`` segments with the impacts between.
    """
    out = np.empty((len(u), m.N_STATES))
    atol = rtol * STATE_SCALE
    began = time.perf_counter()
    for k, u_k in enumerate(u):
        end, crossed = _radau_segment(states[k], float(u_k), params, DT, rtol, atol)
        if crossed:
            end = states[k]
            for _ in range(substeps):
                end = m.seat_impacts(_radau_segment(end, float(u_k), params, DT / substeps,
                                                    rtol, atol)[0])
        out[k] = end
    return time.perf_counter() - began, out


def _error(states: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.abs(states - reference) / STATE_SCALE))


def _verdict(factor: float) -> str:
    return 'met' if factor >= TARGET_FACTOR else 'MISSED'


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--radau-window', type=float, nargs=2, default=(2.0, 3.0),
                        metavar=('T0', 'T1'), help='scenario window of the Radau baseline (s)')
    parser.add_argument('--repeats', type=int, default=3,
                        help='closed-loop and plant-loop runs (the fastest of each is kept)')
    args = parser.parse_args(argv)
    if hasattr(os, 'sched_setaffinity'):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core

    setup = LoopSetup.load()
    duration = setup.scenario.duration_s
    _closed_loop(setup)  # load the compiled plant, warm every cache
    loop_wall, u_valve = min((_closed_loop(setup) for _ in range(args.repeats)),
                             key=lambda pair: pair[0])
    plant_wall, states = min((_plant_loop(setup, u_valve) for _ in range(args.repeats)),
                             key=lambda pair: pair[0])
    plant = setup.scenario.plant_params(setup.plant_params)
    params = Plant(plant, mass_scale=setup.scenario.mass_scale).params_array

    k0, k1 = (round(t / DT) for t in args.radau_window)
    window = u_valve[k0:k1]
    reference = _ros2_local(states[k0:k1], window, params, 10 * plant.integrator_substeps,
                            plant.integrator_jacobian_interval)
    ros2_error = _error(states[k0 + 1:k1 + 1], reference)  # the trajectory is ROS2's own
    chosen: tuple[float, float, float] | None = None
    for rtol in RTOLS:
        wall, radau = _radau_local(states[k0:k1], window, params, rtol,
                                   plant.integrator_substeps)
        error = _error(radau, reference)
        print(f'radau rtol {rtol:.0e}: error per period {error:.3e} (ROS2 {ros2_error:.3e}), '
              f'{(k1 - k0) * DT / wall:.3f}x real time')
        if error <= ros2_error:
            chosen = (rtol, wall, error)
            break
    window_s = (k1 - k0) * DT

    loop_factor = duration / loop_wall
    plant_factor = duration / plant_wall
    print(f'scenario: {setup.scenario.name}, {duration:.1f} s, fuzzy PD, shipped files, '
          f'one core')
    print(f'closed loop run_closed_loop wall: {loop_wall:.3f} s')
    print(f'closed loop real-time factor: {loop_factor:.1f}x (target >= {TARGET_FACTOR:.0f}x: '
          f'{_verdict(loop_factor)})')
    print(f'baseline per-step plant loop real-time factor: {plant_factor:.1f}x '
          f'({1e6 * plant_wall / (len(u_valve) - 1):.1f} us per period)')
    print(f'closed loop / per-step plant loop: {loop_factor / plant_factor:.2f}')
    print(f'ROS2 error per period vs 10x sub-steps over {args.radau_window[0]:.1f}-'
          f'{args.radau_window[1]:.1f} s: {ros2_error:.3e} (scaled by STATE_SCALE)')
    if chosen is None:
        print(f'baseline solve_ivp Radau: no rtol down to {RTOLS[-1]:.0e} reached the ROS2 '
              f'error')
        return
    rtol, wall, error = chosen
    radau_factor = window_s / wall
    print(f'baseline solve_ivp Radau (rtol {rtol:.0e}, atol rtol*STATE_SCALE, error '
          f'{error:.3e}) real-time factor: {radau_factor:.2f}x')
    print(f'closed loop / solve_ivp Radau: {loop_factor / radau_factor:.0f}')


if __name__ == '__main__':
    main()
