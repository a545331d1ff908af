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
3. The state of the discrete loop is the plant's state vector, the estimator's and the
   controller's evolving real-valued states (their ``continuous_states()`` entries of
   ``state()``, set back through ``with_state()``: filter states, spool models, low-passes,
   held pressures and position, time stamps; modes, flags and counters stay frozen) and the
   last valve command (the estimator's input). ``z_{k+1} = F(z_k, u_operator)`` is
   differentiated by central differences; the eigenvalues ``mu`` of ``dF/dz`` map to
   continuous poles ``s = ln(mu) / dt``. Floats that do not evolve (time stamps) give ``mu = 1`` or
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
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import scipy.linalg

from boomstab_controller.core import Controller, ControllerParams
from boomstab_controller.core import kernel as controller_kernel
from boomstab_controller.core.params import CORRECTING_MODES
from boomstab_estimator.core import Estimator
from boomstab_lab.experiments import LoopSetup, controller_params_for, estimator_params_for
from boomstab_lab.stepper import LoopStepper, StepResult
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


class _Loop(LoopStepper):
    """The discrete closed loop on the lab's stepper, with a settable state."""

    estimator: Estimator
    controller: Controller

    def __init__(self, scenario: Scenario, plant_params: PlantParams, estimator: Estimator,
                 controller: Controller, dt: float) -> None:
        self.scenario = scenario
        self.params = scenario.plant_params(plant_params)
        super().__init__(Plant(self.params, mass_scale=scenario.mass_scale, noise=None,
                               seed=scenario.seed),
                         dt=dt, estimator=estimator, controller=controller,
                         operator=lambda t, _sample: scenario.operator_command(t))
        self.last_output: Any = None
        estimator.reset()

    def step(self, u_operator: float | None = None, *, advance: bool = True) -> StepResult:
        result = super().step(u_operator, advance=advance)
        self.last_output = result.output
        return result

    def time_of(self, k: int) -> float:
        """``t_k = k dt`` (s), not the stamp time: the shipped Table 5 is linearised on it.

        On the stamp grid (one ulp off at some k) the pressure_feedback pair moves from
        -20.48 +- 87.26i to -22.04 +- 87.24i and the fuzzy PD's from -8.457 to -8.459: the
        central differences of the pressure states carry rounding noise of that size.
        """
        return k * self.dt

    def with_plant_state(self, state: Array) -> None:
        self.plant = Plant(self.params, mass_scale=self.scenario.mass_scale, noise=None,
                           x0=state)


# Indices into the estimator's and the controller's state arrays that a linearisation perturbs.
_Indices = tuple[tuple[int, ...], tuple[int, ...]]


def _state_indices(loop: _Loop) -> _Indices:
    """The estimator's and the controller's evolving real-valued states (their own lists).

    The controller's correction low-pass (``correction_lowpass_rad_s``, shipped for
    pressure_feedback) is held, not perturbed: the shipped Table 5 is linearised that way.
    """
    return (loop.estimator.continuous_states(),
            loop.controller.continuous_states(correction_lowpass=False))


def _state_of(loop: _Loop, indices: _Indices) -> Array:
    estimator_indices, controller_indices = indices
    return np.concatenate([loop.plant.state, loop.estimator.state()[list(estimator_indices)],
                           loop.controller.state()[list(controller_indices)], [loop.u_valve]])


def _loop_with(base: _Loop, z: Array, indices: _Indices) -> _Loop:
    loop = copy.deepcopy(base)
    n = m.N_STATES
    loop.with_plant_state(z[:n])
    estimator_indices, controller_indices = indices
    estimator_state = loop.estimator.state()
    estimator_state[list(estimator_indices)] = z[n:n + len(estimator_indices)]
    loop.estimator.with_state(estimator_state)
    n += len(estimator_indices)
    controller_state = loop.controller.state()
    controller_state[list(controller_indices)] = z[n:n + len(controller_indices)]
    loop.controller.with_state(controller_state)
    loop.u_valve = float(z[-1])
    return loop


def _next_state(base: _Loop, z: Array, indices: _Indices, u_operator: float) -> Array:
    loop = _loop_with(base, z, indices)
    loop.step(u_operator)
    return _state_of(loop, indices)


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
    paths = _state_indices(loop)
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
    # Left and right eigenvectors of each eigenvalue (not the inverse of the right ones: the
    # held and time-stamp states make that matrix singular, cond ~1e17, and its residues
    # arbitrary): residue_i = (c v_i)(w_i^H b) / (w_i^H v_i).
    mu, left, right = scipy.linalg.eig(jac, left=True, right=True)
    residues = ((c @ right) * (left.conj().T @ b)
                / np.einsum('ij,ij->j', left.conj(), right))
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
            gate = slice(controller_kernel.S_GATE_SET, controller_kernel.N_STATE)
            reached = loop.controller.state()[gate]
            loop.controller = Controller(frozen)
            # The gate as the loop reached the point (open, 1.5 s into the extension): a new
            # controller's gate would start shut at rest.
            state = loop.controller.state()
            state[gate] = reached
            loop.controller.with_state(state)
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
