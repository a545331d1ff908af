"""Table 5 with the controller: dominant poles of plant + estimator + controller, linearised.

The seed's Section 6 linearises the system at a +100 % command step (boom velocity as output)
with and without its controller. Here the loop of
:func:`boomstab_lab.closed_loop.run_closed_loop` is linearised as it runs, one control
period at a time:

1. The loop (same order as ``run_closed_loop``: sample, estimator, controller, advance) runs the
   scenario's command up to the operating point (default 1.5 s into the +100 % extension, the
   plant engineer's ``OPERATING_POINT_S``) with the controller in its real mode.
2. The scheduled gains are frozen there: the fuzzy PD's ``kp``, ``kd`` at that instant become
   the fixed gains of a ``pd`` controller with the same headroom (the seed: "linearized at a
   particular operating point").
3. The state of the discrete loop is the plant's state vector, every float the estimator keeps
   between calls (found by walking its object graph: filter states, spool models, low-passes,
   held pressures and position; mode and integer counters stay frozen) and the last valve
   command (the estimator's input). ``z_{k+1} = F(z_k, u_operator)`` is differentiated by
   central differences; the eigenvalues ``mu`` of ``dF/dz`` map to continuous poles
   ``s = ln(mu) / dt``. Floats that do not evolve (constants, time stamps) give ``mu = 1`` or
   ``0`` and, because ``dF/dz`` is block-triangular in them, cannot move any other pole; they
   are dropped.
   Plant states a hard stop holds (a counterbalance poppet seated or at its full stroke and
   pressed there, :func:`boomstab_sim.core.model.states_held_on_stop`, at the operating point
   and one control period later) are held fixed: they leave the perturbed state set, so the
   Jacobian describes the motion that can happen. Differentiating across the stop instead
   mixes a clamped side with a free one and gives a spurious pole (on the shipped plant near
   ``mu = -4.4e4`` from the rod-side poppet at full stroke during the extension).
4. The dominant pair is, as in :func:`boomstab_sim.core.linearize.dominant_pole_pair`, the
   complex pair with the largest ``|residue| / |Re(s)|`` of the response from the operator's
   command to the boom velocity, excluding the valve spool's own poles.

``off`` through the same procedure gives the "without control" column on the same machine;
the plant engineer's continuous linearisation (``boomstab poles``) gives it for the
plant alone.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from boomstab_controller.core import Controller, ControllerInput, ControllerParams
from boomstab_controller.core.params import CORRECTING_MODES
from boomstab_estimator.core import Estimator
from boomstab_lab.experiments import LoopSetup, controller_params_for, estimator_params_for
from boomstab_sim.core import model as m
from boomstab_sim.core.calibration import OPERATING_POINT_S
from boomstab_sim.core.paper import PAPER_TABLE5
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import Scenario

__all__ = [
    'ClosedLoopPoles',
    'closed_loop_poles',
    'pole_table_text',
    'table5_poles',
]

Array = npt.NDArray[np.float64]

#: Seed Table 5: dominant pair without control (-5.36 +- 100i) and with control (-5.51 +- 101i).

_REL_STEP: Final = 1e-7  # relative finite-difference step (reasoning: states span 1e-6..1e7)
_U_STEP: Final = 1e-6  # step of the operator command (fraction of full scale)


@dataclass(frozen=True, kw_only=True)
class ClosedLoopPoles:
    """The linearised loop's dominant pair and what it was linearised with.

    Attributes:
        mode: The controller mode the operating point was reached with.
        real: Re of the dominant pole (1/s).
        imag: Im (> 0, rad/s).
        wn_rad_s: |pole| (rad/s).
        zeta: -Re/|pole|.
        kp: Frozen proportional gain (1/m), 0 for ``off``.
        kd: Frozen derivative gain (s/m), 0 for ``off``.
        t_operating_s: Time of the operating point (s).
        x_error_norm: Normalised error the schedule saw there (0 for ``off``).
        dx_error_norm: Normalised error derivative the schedule saw there.
        poles: Every finite pole of the loop, slowest first.
        held_states: Names of the plant states held fixed on a hard stop (not perturbed).
    """

    mode: str
    real: float
    imag: float
    wn_rad_s: float
    zeta: float
    kp: float
    kd: float
    t_operating_s: float
    x_error_norm: float
    dx_error_norm: float
    poles: tuple[complex, ...]
    held_states: tuple[str, ...] = ()


class _Loop:
    """The discrete closed loop as run_closed_loop steps it, with a settable state."""

    def __init__(self, scenario: Scenario, plant_params: PlantParams, estimator: Estimator,
                 controller: Controller, dt: float) -> None:
        self.scenario = scenario
        self.params = scenario.plant_params(plant_params)
        self.plant = Plant(self.params, mass_scale=scenario.mass_scale, noise=None,
                           seed=scenario.seed)
        self.estimator = estimator
        self.controller = controller
        self.dt = dt
        self.t = 0.0
        self.u_valve = 0.0
        self.last_output: Any = None
        estimator.reset()

    def step(self, u_operator: float | None = None) -> None:
        sample = self.plant.sample()
        u_op = self.scenario.operator_command(self.t) if u_operator is None else u_operator
        estimate = self.estimator.update(self.t, sample.p_work_extend, sample.p_work_retract,
                                         u_op, self.u_valve)
        output = self.controller.update(self.t, u_op, ControllerInput.from_estimate(estimate))
        self.last_output = output
        self.u_valve = float(output.u_valve)
        self.plant.advance(self.u_valve, self.dt)
        self.t = round(self.t / self.dt + 1) * self.dt

    def with_plant_state(self, state: Array) -> None:
        self.plant = Plant(self.params, mass_scale=self.scenario.mass_scale, noise=None,
                           x0=state)


def _float_leaves(obj: Any, path: tuple[Any, ...] = (), depth: int = 0
                  ) -> Iterator[tuple[tuple[Any, ...], float]]:
    """(path, value) of every finite float kept in an object's attributes, recursively.

    Skips dataclass instances (parameters, the last Estimate), enums, ints and bools; walks
    plain objects, lists, tuples and 1-D numpy arrays.
    """
    if depth > 6:
        return
    if isinstance(obj, bool | int) or dataclasses.is_dataclass(obj):
        return
    if isinstance(obj, float):
        if math.isfinite(obj):
            yield path, obj
        return
    if isinstance(obj, np.ndarray):
        if obj.ndim == 1 and obj.dtype == np.float64:
            for index, value in enumerate(obj):
                if math.isfinite(float(value)):
                    yield (*path, index), float(value)
        return
    if isinstance(obj, list | tuple):
        for index, item in enumerate(obj):
            yield from _float_leaves(item, (*path, index), depth + 1)
        return
    if hasattr(obj, '__dict__') and not isinstance(obj, type):
        for name, value in vars(obj).items():
            if name in ('params', '_log', '_settings'):
                continue
            yield from _float_leaves(value, (*path, name), depth + 1)


def _set_leaf(root: Any, path: tuple[Any, ...], value: float) -> None:
    parents = [root]
    for key in path[:-1]:
        holder = parents[-1]
        parents.append(holder[key] if isinstance(key, int) else getattr(holder, key))
    last = path[-1]
    container = parents[-1]
    if isinstance(container, np.ndarray | list):
        container[last] = value
    elif isinstance(container, tuple):
        items = list(container)
        items[last] = value
        _replace(parents[-2], path[-2], tuple(items))
    else:
        setattr(container, last, value)


def _replace(holder: Any, key: Any, value: Any) -> None:
    if isinstance(key, int):
        holder[key] = value
    else:
        setattr(holder, key, value)


def _stateful(loop: _Loop) -> list[Any]:
    """The state kept between steps besides the plant's.

    The estimator's, and the controller's load-pressure high-pass (mode pressure_feedback).
    """
    return [loop.estimator, loop.controller._highpass]


def _state_of(loop: _Loop, paths: list[tuple[Any, ...]]) -> Array:
    leaves = dict(_float_leaves(_stateful(loop)))
    est = [leaves.get(path, math.nan) for path in paths]
    return np.concatenate([loop.plant.state, np.array(est), [loop.u_valve]])


def _loop_with(base: _Loop, z: Array, paths: list[tuple[Any, ...]]) -> _Loop:
    loop = copy.deepcopy(base)
    n = m.N_STATES
    loop.with_plant_state(z[:n])
    for path, value in zip(paths, z[n:n + len(paths)], strict=True):
        _set_leaf(_stateful(loop), path, float(value))
    loop.u_valve = float(z[-1])
    return loop


def _next_state(base: _Loop, z: Array, paths: list[tuple[Any, ...]], u_operator: float
                ) -> Array:
    loop = _loop_with(base, z, paths)
    loop.step(u_operator)
    return _state_of(loop, paths)


def _held_on_stop(loop: _Loop, z0: Array, z1: Array) -> tuple[int, ...]:
    """Plant states a hard stop holds at the operating point and one period later.

    The plant's own model decides (:func:`boomstab_sim.core.model.states_held_on_stop`, the
    states its seat and stroke-end stops clamp), each time with the valve command the plant
    is then driven with (the last element of the loop state).
    """
    params = loop.plant.params_array
    n = m.N_STATES
    before = set(m.states_held_on_stop(z0[:n], float(z0[-1]), params))
    after = set(m.states_held_on_stop(z1[:n], float(z1[-1]), params))
    return tuple(sorted(before & after))


def _linearise(loop: _Loop, u_operator: float
               ) -> tuple[Array, Array, Array, Array, tuple[int, ...]]:
    """``dF/dz``, ``dF/du``, the velocity output and ``z0`` over the free states.

    The states a hard stop holds (``held``, returned last) are neither perturbed nor kept:
    the arrays are over the remaining states, in their order.
    """
    paths = [path for path, _ in _float_leaves(_stateful(loop))]
    z0 = _state_of(loop, paths)
    held = _held_on_stop(loop, z0, _next_state(loop, z0, paths, u_operator))
    free = np.array([j for j in range(z0.size) if j not in held])
    n = free.size
    jac = np.empty((n, n))
    scale = np.abs(z0)
    for column, j in enumerate(free):
        step = _REL_STEP * max(float(scale[j]), 1e-3)
        plus = z0.copy()
        minus = z0.copy()
        plus[j] += step
        minus[j] -= step
        jac[:, column] = (_next_state(loop, plus, paths, u_operator)[free]
                          - _next_state(loop, minus, paths, u_operator)[free]) / (2.0 * step)
    u_hi = min(u_operator + _U_STEP, 1.0)
    u_lo = u_hi - 2.0 * _U_STEP
    b = ((_next_state(loop, z0, paths, u_hi) - _next_state(loop, z0, paths, u_lo))[free]
         / (u_hi - u_lo))
    c = (free == m.S_V).astype(np.float64)
    return jac, b, c, z0[free], held


def _dominant(jac: Array, b: Array, c: Array, dt: float, spool_wn_rad_s: float
              ) -> tuple[complex, tuple[complex, ...]]:
    mu, right = np.linalg.eig(jac)
    left = np.linalg.pinv(right)
    residues = (c @ right) * (left @ b)
    poles: list[complex] = []
    best: tuple[float, complex] | None = None
    for z, residue in zip(mu, residues, strict=True):
        if abs(z) < 1e-12 or abs(z - 1.0) < 1e-9:
            continue
        s = complex(np.log(complex(z))) / dt
        poles.append(s)
        if s.imag <= 1e-6:
            continue
        if abs(abs(s) - spool_wn_rad_s) < 0.02 * spool_wn_rad_s:
            continue
        dominance = abs(residue) / max(abs(s.real), 1e-9)
        if best is None or dominance > best[0]:
            best = (dominance, s)
    if best is None:
        raise ValueError('jac: no complex pole pair besides the spool')
    poles.sort(key=abs)
    return best[1], tuple(poles)


def closed_loop_poles(
    scenario: Scenario,
    *,
    plant_params: PlantParams,
    estimator: Estimator,
    controller_params: ControllerParams,
    t_operating_s: float = OPERATING_POINT_S,
    dt: float = 1e-3,
) -> ClosedLoopPoles:
    """Linearise the loop at ``t_operating_s`` of ``scenario`` and return its dominant pair.

    Args:
        scenario: The command profile up to the operating point (e.g. the paper's, already on
            the machine of the files); sensor noise is ignored (the linearisation needs a
            deterministic step).
        plant_params: Base plant parameters (the scenario's overrides are applied).
        estimator: The estimator core (reset here).
        controller_params: The controller's parameters; ``fuzzy_pd`` gains are frozen at the
            operating point, ``off`` linearises the uncontrolled loop.
        t_operating_s: Operating point (s); the command there must be steady.
        dt: Control period (s).

    Raises:
        ValueError: No complex pair other than the spool's.
    """
    loop = _Loop(scenario, plant_params, estimator, Controller(controller_params), dt)
    n_steps = round(t_operating_s / dt)
    for _ in range(n_steps):
        loop.step()
    kp = kd = x_norm = dx_norm = 0.0
    mode = controller_params.mode
    if mode != 'off':
        loop.step()  # one more step to read the gains the schedule gives at the point
        kp = float(loop.last_output.kp)
        kd = float(loop.last_output.kd)
        x_norm = float(loop.last_output.x_error_norm)
        dx_norm = float(loop.last_output.dx_error_norm)
        if mode == 'fuzzy_pd':  # freeze the schedule; pd and pressure_feedback are linear
            frozen = dataclasses.replace(controller_params, mode='pd', kp_fixed=kp, kd_fixed=kd)
            loop.controller = Controller(frozen)
    u_operator = scenario.operator_command(loop.t)
    jac, b, c, _, held = _linearise(loop, u_operator)
    pole, poles = _dominant(jac, b, c, dt, loop.params.spool_wn_rad_s)
    return ClosedLoopPoles(mode=mode, real=pole.real, imag=pole.imag, wn_rad_s=abs(pole),
                           zeta=-pole.real / abs(pole), kp=kp, kd=kd,
                           t_operating_s=loop.t, x_error_norm=x_norm, dx_error_norm=dx_norm,
                           poles=poles, held_states=tuple(m.STATE_NAMES[j] for j in held))


#: Table 5's columns: no control, the proposed controller, then the baselines.
_TABLE5_MODES: Final = ('off', 'fuzzy_pd',
                        *(mode for mode in CORRECTING_MODES if mode != 'fuzzy_pd'))


def table5_poles(setup: LoopSetup, *, modes: tuple[str, ...] = _TABLE5_MODES
                 ) -> dict[str, ClosedLoopPoles]:
    """Table 5 of the shipped parameter files: the loop's dominant pair per controller mode.

    Every mode runs on the machine of the parameter files, from the setup's scenario (default
    the paper's) to its operating point.

    Args:
        setup: Scenario and parameter files (``LoopSetup.load()`` for the shipped ones).
        modes: Which modes to linearise.
    """
    out: dict[str, ClosedLoopPoles] = {}
    for mode in modes:
        knobs = setup.shipped_knobs(mode)
        out[mode] = closed_loop_poles(
            setup.scenario, plant_params=setup.plant_params,
            estimator=Estimator(estimator_params_for(setup.estimator_params, knobs)),
            controller_params=controller_params_for(setup.controller_params, knobs))
    return out


def pole_table_text(without: ClosedLoopPoles, with_control: ClosedLoopPoles) -> str:
    """Table 5's layout: both columns of the model beside the paper's (plain text)."""
    def row(label: str, real: float, imag: float) -> str:
        wn = math.hypot(real, imag)
        return f'{label:34s} {real:9.2f} +-{imag:8.2f}i {wn:9.1f} {-real / wn:8.4f}'

    lines = [f'Table 5: dominant poles at t = {without.t_operating_s:.3f} s (+100 % extension), '
             'output boom velocity, discrete loop linearised',
             f'{"":34s} {"pole":>22s} {"wn rad/s":>9s} {"damping":>8s}',
             row('model, without control (off)', without.real, without.imag),
             row(f'model, with control ({with_control.mode})', with_control.real,
                 with_control.imag),
             row('paper, without control', *PAPER_TABLE5['no_control']),
             row('paper, with control', *PAPER_TABLE5['proposed']),
             f'frozen gains: kp {with_control.kp:.4g} 1/m, kd {with_control.kd:.4g} s/m']
    return '\n'.join(lines)
