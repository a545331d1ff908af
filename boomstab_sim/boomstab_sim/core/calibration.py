"""Calibration of the uncontrolled plant to the seed's Table 6 (no control) and Table 5.

:func:`evaluate` runs the paper scenario (compiled open loop, identical to the closed loop
with no controller) and returns the eight Table 6 numbers, the Table 5 pole pair and the
hard-constraint checks. :func:`calibrate` refits a chosen set of parameters from a stated
starting point with bounded Nelder-Mead or differential evolution, within a time box.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from boomstab_sim.core import model as m
from boomstab_sim.core.integrator import simulate_open_loop
from boomstab_sim.core.linearize import dominant_pole_pair, linearize
from boomstab_sim.core.metrics import EventMetric, command_events, event_metrics
from boomstab_sim.core.paper import PAPER_NO_CONTROL, PAPER_TABLE5
from boomstab_sim.core.params import PlantParams, pack_params
from boomstab_sim.core.plant import initial_state
from boomstab_sim.core.scenario import Scenario, control_times

__all__ = [
    'CalibrationResult',
    'FitParameter',
    'Target',
    'calibrate',
    'default_fit_parameters',
    'evaluate',
    'residual_table',
    'short_summary',
    'stop_follow_ratio',
]

Array = npt.NDArray[np.float64]
_LOG = logging.getLogger(__name__)

OVERSHOOT_TOLERANCE = 0.20  # relative (issue 2)
SETTLING_TOLERANCE = 0.30  # relative (issue 2)
WN_TOLERANCE = 0.10  # relative (issue 2)
ZETA_RANGE = (0.035, 0.075)  # issue 2
OPERATING_POINT_S = 3.5  # s, steady +100 % extension in the paper scenario (Table 5)
COST_MARGIN = 0.05  # fraction of a band's half-width a fit should keep from its edge
END_STOP_MARGIN_M = 0.002  # m, closer than this to a stop counts as reaching it
LOWERING_WINDOW_S = (11.0, 12.0)  # s, steady lowering in the paper scenario (-100 % from 10 s)
METERING_RANGE = (0.05, 0.95)  # the piston-side CBV's stroke must stay inside in lowering
RIPPLE_LIMIT_M_S = 0.005  # m/s, peak-to-peak velocity in the last 0.5 s of lowering
P2_RIPPLE_LIMIT_PA = 2e5  # Pa, peak-to-peak rod-side pressure in the last 0.5 s of lowering
HOLDING_WINDOWS_S = ((9.6, 10.0), (14.6, 15.0))  # s, the last 0.4 s after each stop
HOLDING_SPEED_LIMIT_M_S = 1e-4  # m/s, the boom counts as held below this (1 mm in 10 s)
# Section 4.1.2: (stop time s, (chamber, port, poppet) state triples) that must follow while
# the boom rings after the stop: both CBVs after the retraction stop, the rod-side one after
# the extension stop.
STOP_FOLLOW = ((12.0, ((m.S_P1, m.S_PWE, m.S_Y1), (m.S_P2, m.S_PWR, m.S_Y2))),
               (5.0, ((m.S_P2, m.S_PWR, m.S_Y2),)))
STOP_RING_WINDOW_S = (0.05, 0.35)  # s after the stop (issue 18)
STOP_FOLLOW_LIMIT = 0.10  # RMS of chamber minus port over the chamber's ring amplitude
CBV_OPEN_STROKE = 0.01  # a CBV counts as open above this stroke
CBV_SETTING_FACTOR = 1.3  # Sun: set the CBV at least 1.3 x the maximum load-induced pressure


@dataclass(frozen=True, kw_only=True)
class Target:
    """One calibration target with its tolerance and the model's value."""

    name: str
    paper: float
    model: float
    low: float
    high: float

    @property
    def met(self) -> bool:
        """True if the model value lies within [low, high]."""
        return self.low <= self.model <= self.high

    @property
    def relative_residual(self) -> float:
        """(model - paper) / paper."""
        return (self.model - self.paper) / abs(self.paper)


@dataclass(frozen=True, kw_only=True)
class CalibrationResult:
    """Everything a calibration step needs to know about one parameter set."""

    events: tuple[EventMetric, ...]
    wn_rad_s: float
    zeta: float
    pole_real: float
    pole_imag: float
    min_position_m: float
    max_position_m: float
    min_pressure_abs_pa: float
    end_stop_reached: bool
    cavitated: bool
    finite: bool
    lowering_opening: tuple[float, float, float] = (math.nan,) * 3  # min, mean, max stroke
    lowering_cbv_drop_share: float = math.nan  # (P1 - P_we) / (P1 - P_tank), mean
    lowering_ripple_m_s: float = math.nan  # peak-to-peak velocity, last 0.5 s of lowering
    lowering_p2_ripple_pa: float = math.nan  # peak-to-peak P2, last 0.5 s of lowering
    holding_speed_m_s: tuple[float, ...] = ()  # max |v| in each holding window
    holding_cbv_stroke: tuple[float, ...] = ()  # max CBV stroke (either side) in each window
    stop_follow_ratio: tuple[float, ...] = ()  # STOP_FOLLOW: RMS(chamber - port) / ring amp.
    stop_open_stroke: tuple[float, ...] = ()  # STOP_FOLLOW: least stroke of the poppet
    setting_ratio: float = math.nan  # piston-side CBV setting / holding pressure

    @property
    def metering_holds(self) -> bool:
        """The piston-side CBV meters the whole steady lowering and carries most of the drop."""
        low, _, high = self.lowering_opening
        return (METERING_RANGE[0] < low and high < METERING_RANGE[1]
                and self.lowering_cbv_drop_share > 0.5
                and self.lowering_ripple_m_s < RIPPLE_LIMIT_M_S
                and self.lowering_p2_ripple_pa < P2_RIPPLE_LIMIT_PA)

    @property
    def ports_follow(self) -> bool:
        """Section 4.1.2: after the stops the open CBVs let the ports see the ringing chambers."""
        n_follow = sum(len(pairs) for _, pairs in STOP_FOLLOW)
        return (len(self.stop_follow_ratio) == n_follow
                and all(r <= STOP_FOLLOW_LIMIT for r in self.stop_follow_ratio)
                and all(y > CBV_OPEN_STROKE for y in self.stop_open_stroke))

    @property
    def holding_holds(self) -> bool:
        """After each stop the boom is at rest (the CBVs may still be piloted open then).

        Section 4.1.2: after a stop the CBVs stay open while the boom rings and close once
        their pilots have decayed through the leakage, which takes longer than the paper
        scenario's windows; ``tests/sim/test_sim_after_a_stop.py`` checks that they close
        and hold.
        """
        return (len(self.holding_speed_m_s) == len(HOLDING_WINDOWS_S)
                and all(v < HOLDING_SPEED_LIMIT_M_S for v in self.holding_speed_m_s))

    def targets(self) -> list[Target]:
        """The ten targets (8 of Table 6, wn and zeta of Table 5)."""
        by_name = {event.name: event for event in self.events}
        out: list[Target] = []
        for name, overshoot, settling in PAPER_NO_CONTROL:
            event = by_name.get(name)
            os_model = event.overshoot_pct if event is not None else math.nan
            st_model = event.settling_time_s if event is not None else math.nan
            out.append(Target(name=f'{name} overshoot %', paper=overshoot, model=os_model,
                              low=overshoot * (1 - OVERSHOOT_TOLERANCE),
                              high=overshoot * (1 + OVERSHOOT_TOLERANCE)))
            out.append(Target(name=f'{name} settling s', paper=settling, model=st_model,
                              low=settling * (1 - SETTLING_TOLERANCE),
                              high=settling * (1 + SETTLING_TOLERANCE)))
        wn_paper = math.hypot(*PAPER_TABLE5['no_control'])
        out.append(Target(name='Table 5 wn rad/s', paper=wn_paper, model=self.wn_rad_s,
                          low=wn_paper * (1 - WN_TOLERANCE), high=wn_paper * (1 + WN_TOLERANCE)))
        out.append(Target(name='Table 5 zeta', paper=-PAPER_TABLE5['no_control'][0] / wn_paper,
                          model=self.zeta,
                          low=ZETA_RANGE[0], high=ZETA_RANGE[1]))
        return out

    @property
    def constraints_hold(self) -> bool:
        """No end stop, finite, metering in lowering, ports follow, held, setting >= 1.3x."""
        return (self.finite and not self.end_stop_reached and self.metering_holds
                and self.holding_holds and self.ports_follow
                and self.setting_ratio >= CBV_SETTING_FACTOR)

    def _constraint_penalty(self) -> float:
        """Penalties that grow with the violation of each physical constraint."""
        penalty = 0.0
        low, _, high = self.lowering_opening
        if not (math.isfinite(low) and math.isfinite(high)):
            return 100.0
        penalty += 20.0 * (max(METERING_RANGE[0] - low, 0.0) + max(high - METERING_RANGE[1], 0.0))
        if not METERING_RANGE[0] < low or not high < METERING_RANGE[1]:
            penalty += 3.0
        penalty += 10.0 * max(0.5 - self.lowering_cbv_drop_share, 0.0)
        penalty += 2.0 * max(self.lowering_ripple_m_s / RIPPLE_LIMIT_M_S - 1.0, 0.0)
        penalty += 2.0 * max(self.lowering_p2_ripple_pa / P2_RIPPLE_LIMIT_PA - 1.0, 0.0)
        for speed in self.holding_speed_m_s:
            penalty += max(speed / HOLDING_SPEED_LIMIT_M_S - 1.0, 0.0)
        for ratio in self.stop_follow_ratio:
            penalty += 10.0 * max(ratio - (1.0 - COST_MARGIN) * STOP_FOLLOW_LIMIT, 0.0)
        for stroke in self.stop_open_stroke:
            penalty += 20.0 * max(2.0 * CBV_OPEN_STROKE - stroke, 0.0)
        if not self.setting_ratio >= CBV_SETTING_FACTOR:
            penalty += 50.0
        return penalty

    def cost(self) -> float:
        """Tolerance-normalised misses (0 well inside every band) plus penalties.

        A miss is measured against the band shrunk by ``COST_MARGIN`` of its half-width, so a
        fit does not sit on a band edge where a step-size change would flip it; it counts
        linearly and quadratically (the linear part keeps a pull on small misses).
        """
        total = 0.0
        for target in self.targets():
            if not math.isfinite(target.model):
                total += 100.0
                continue
            half_width = 0.5 * (target.high - target.low)
            centre = 0.5 * (target.high + target.low)
            miss = max(abs(target.model - centre) - (1.0 - COST_MARGIN) * half_width,
                       0.0) / half_width
            # Table 6 first (weight 1), Table 5 second (0.5); a small pull towards the
            # paper's value inside the band breaks ties.
            weight = 0.5 if target.name.startswith('Table 5') else 1.0
            inside = min(abs(target.model - centre) / half_width, 1.0)
            total += weight * (miss * miss + 0.5 * miss + 0.05 * inside * inside)
        if self.end_stop_reached:
            total += 50.0
        if self.cavitated:
            total += 5.0
        total += self._constraint_penalty()
        if not self.finite:
            total += 1e3
        return total


def paper_scenario() -> Scenario:
    """The Figure 14 profile, independent of any file."""
    from boomstab_sim.core.scenario import CommandStep  # noqa: PLC0415 (avoid a cycle)

    return Scenario(name='paper', duration_s=15.0, command=(
        CommandStep(t=0.0, u=0.0), CommandStep(t=2.0, u=1.0), CommandStep(t=5.0, u=0.0),
        CommandStep(t=10.0, u=-1.0), CommandStep(t=12.0, u=0.0)))


def run_open_loop(params: PlantParams, scenario: Scenario, *, dt: float = 1e-3
                  ) -> tuple[Array, Array, Array]:
    """Compiled run with valve command = operator command: (t, states, commands)."""
    n_steps = round(scenario.duration_s / dt)
    array = pack_params(params, mass_scale=scenario.mass_scale)
    times = np.array([step.t for step in scenario.command])
    values = np.array([step.u for step in scenario.command])
    states, commands = simulate_open_loop(
        initial_state(params, mass_scale=scenario.mass_scale), array, times, values, dt=dt,
        n_steps=n_steps, substeps=params.integrator_substeps,
        jacobian_interval=params.integrator_jacobian_interval)
    return control_times(scenario.duration_s, dt), states, commands


def evaluate(params: PlantParams, *, scenario: Scenario | None = None,
             dt: float = 1e-3) -> CalibrationResult:
    """Table 6 metrics, Table 5 pair and constraint checks for one parameter set."""
    scenario = scenario if scenario is not None else paper_scenario()
    t, states, _ = run_open_loop(params, scenario, dt=dt)
    finite = bool(np.all(np.isfinite(states)))
    p_atm = params.atmospheric_pressure_abs_pa
    events = command_events([s.t for s in scenario.command], [s.u for s in scenario.command])
    metrics: tuple[EventMetric, ...] = ()
    wn = zeta = real = imag = math.nan
    if finite:
        metrics = tuple(event_metrics(t, states[:, m.S_P1] - p_atm, events,
                                      end_time_s=scenario.duration_s))
        k_op = round(OPERATING_POINT_S / dt)
        try:
            pair = dominant_pole_pair(
                linearize(states[k_op], 1.0, pack_params(params, mass_scale=scenario.mass_scale)),
                spool_wn_rad_s=params.spool_wn_rad_s)
            wn, zeta, real, imag = pair.wn_rad_s, pair.zeta, pair.real, pair.imag
        except (ValueError, np.linalg.LinAlgError):
            pass
    positions = states[:, m.S_X] if finite else np.array([math.nan])
    pressures = states[:, [m.S_P1, m.S_P2, m.S_PWE, m.S_PWR]] if finite else np.array([math.nan])
    min_position = float(np.min(positions))
    max_position = float(np.max(positions))
    min_pressure = float(np.min(pressures))
    extra = _constraint_figures(params, t, states, scenario) if finite else {}
    return CalibrationResult(
        **extra,
        events=metrics, wn_rad_s=wn, zeta=zeta, pole_real=real, pole_imag=imag,
        min_position_m=min_position, max_position_m=max_position,
        min_pressure_abs_pa=min_pressure,
        end_stop_reached=(not finite or min_position < END_STOP_MARGIN_M
                          or max_position > params.stroke_m - END_STOP_MARGIN_M),
        cavitated=(not finite or min_pressure
                   < params.cavitation_pressure_abs_pa + params.cavitation_knee_pa),
        finite=finite)


def _constraint_figures(params: PlantParams, t: Array, states: Array,
                        scenario: Scenario) -> dict[str, Any]:
    """Metering in steady lowering, holding after the stops, CBV setting over holding."""
    out: dict[str, Any] = {}
    p_tank = params.tank_pressure_abs_pa
    low = (t >= LOWERING_WINDOW_S[0]) & (t < LOWERING_WINDOW_S[1])
    if np.any(low) and t[-1] >= LOWERING_WINDOW_S[1]:
        y1 = states[low, m.S_Y1]
        out['lowering_opening'] = (float(np.min(y1)), float(np.mean(y1)), float(np.max(y1)))
        p1 = states[low, m.S_P1]
        share = (p1 - states[low, m.S_PWE]) / np.maximum(p1 - p_tank, 1.0)
        out['lowering_cbv_drop_share'] = float(np.mean(share))
        tail = (t >= LOWERING_WINDOW_S[1] - 0.5) & (t < LOWERING_WINDOW_S[1])
        v = states[tail, m.S_V]
        out['lowering_ripple_m_s'] = float(np.max(v) - np.min(v))
        p2 = states[tail, m.S_P2]
        out['lowering_p2_ripple_pa'] = float(np.max(p2) - np.min(p2))
    speeds = []
    strokes = []
    for start, end in HOLDING_WINDOWS_S:
        win = (t >= start) & (t <= end)
        if not np.any(win):
            continue
        speeds.append(float(np.max(np.abs(states[win, m.S_V]))))
        strokes.append(float(np.max(np.clip(states[win][:, [m.S_Y1, m.S_Y2]], 0.0, 1.0))))
    out['holding_speed_m_s'] = tuple(speeds)
    out['holding_cbv_stroke'] = tuple(strokes)
    ratios: list[float] = []
    open_strokes: list[float] = []
    for stop_s, triples in STOP_FOLLOW:
        if t[-1] < stop_s + STOP_RING_WINDOW_S[1]:
            continue
        win = (t >= stop_s + STOP_RING_WINDOW_S[0]) & (t <= stop_s + STOP_RING_WINDOW_S[1])
        for chamber, port, poppet in triples:
            ratios.append(stop_follow_ratio(t, states[:, chamber], states[:, port], stop_s))
            open_strokes.append(float(np.min(states[win, poppet])))
    out['stop_follow_ratio'] = tuple(ratios)
    out['stop_open_stroke'] = tuple(open_strokes)
    holding_pa = params.gravity_force_n * scenario.mass_scale / params.piston_area_m2
    out['setting_ratio'] = float(params.cbv_piston_crack_pa / holding_pa)
    return out


def stop_follow_ratio(t: Array, chamber: Array, port: Array, stop_s: float) -> float:
    """RMS of chamber minus port pressure over the ring window, over the ring amplitude.

    The window is ``STOP_RING_WINDOW_S`` after the stop; the ring amplitude is half the
    chamber pressure's peak to peak from the stop to the window's end (Section 4.1.2: the
    ports see the chambers through the open CBVs while the boom rings).
    """
    win = (t >= stop_s + STOP_RING_WINDOW_S[0]) & (t <= stop_s + STOP_RING_WINDOW_S[1])
    ring = (t >= stop_s) & (t <= stop_s + STOP_RING_WINDOW_S[1])
    amplitude = 0.5 * float(np.max(chamber[ring]) - np.min(chamber[ring]))
    rms = float(np.sqrt(np.mean((chamber[win] - port[win]) ** 2)))
    return rms / max(amplitude, 1.0)


@dataclass(frozen=True, kw_only=True)
class FitParameter:
    """One fitted field of :class:`PlantParams` with its bounds (searched in log space)."""

    name: str
    low: float
    high: float

    def __post_init__(self) -> None:
        if not 0 < self.low < self.high:
            raise ValueError(f'{self.name}: bounds must satisfy 0 < low < high')


def default_fit_parameters() -> tuple[FitParameter, ...]:
    """The parameters the seed leaves open, with the bounds the hardware allows.

    Each bound's source is beside the value in ``plant_node.yaml``.
    """
    return (
        FitParameter(name='mass_eff_kg', low=500.0, high=2000.0),
        FitParameter(name='gravity_force_n', low=6000.0, high=20000.0),
        FitParameter(name='bulk_modulus_pa', low=8e8, high=1.8e9),
        FitParameter(name='cbv_piston_crack_pa', low=70e5, high=280e5),
        FitParameter(name='cbv_piston_span_pa', low=10e5, high=150e5),
        FitParameter(name='cbv_rod_crack_pa', low=28e5, high=280e5),
        FitParameter(name='cbv_rod_span_pa', low=10e5, high=150e5),
        FitParameter(name='cbv_flow_gain', low=3e-7, high=2e-6),
        FitParameter(name='cbv_opening_exponent', low=1.0, high=3.0),
        FitParameter(name='cbv_poppet_wn_rad_s', low=600.0, high=3000.0),
        FitParameter(name='cbv_poppet_zeta', low=0.05, high=10.0),
        FitParameter(name='cbv_flow_force_coefficient', low=0.01, high=0.6),
        FitParameter(name='cbv_friction_pa', low=0.2e5, high=2e5),
        FitParameter(name='cbv_pilot_orifice_diameter_m', low=1.5e-4, high=8e-4),
        FitParameter(name='line_resistance_extend_pa_s_m3', low=5e8, high=6e9),
        FitParameter(name='line_resistance_retract_pa_s_m3', low=5e8, high=6e9),
        FitParameter(name='coulomb_friction_n', low=150.0, high=380.0),
        FitParameter(name='viscous_friction_n_s_m', low=100.0, high=5000.0),
        FitParameter(name='spool_full_stroke_time_s', low=12e-3, high=45e-3),
        FitParameter(name='spool_wn_rad_s', low=150.0, high=450.0),
        FitParameter(name='work_port_volume_m3', low=2e-5, high=5e-4),
        FitParameter(name='valve_max_flow_m3s', low=1.0e-4, high=2.05e-4),
        FitParameter(name='rod_dead_volume_m3', low=2e-5, high=5e-4),
        FitParameter(name='piston_dead_volume_m3', low=2e-5, high=5e-4),
    )


def _with_vector(base: PlantParams, fit: Sequence[FitParameter], z: Array) -> PlantParams:
    values: dict[str, Any] = {p.name: float(math.exp(v)) for p, v in zip(fit, z, strict=True)}
    if 'static_friction_n' not in values and 'coulomb_friction_n' in values:
        values['static_friction_n'] = max(base.static_friction_n, values['coulomb_friction_n'])
    return dataclasses.replace(base, **values)


def calibrate(
    start: PlantParams,
    *,
    fit: Sequence[FitParameter] | None = None,
    method: str = 'nelder-mead',
    time_limit_s: float = 600.0,
    seed: int = 0,
    progress: Callable[[float, PlantParams, CalibrationResult], None] | None = None,
    convergence: list[tuple[int, float]] | None = None,
    sigma0: float = 0.15,
) -> tuple[PlantParams, CalibrationResult]:
    """Refit ``fit`` parameters of ``start`` to Tables 5-6 within ``time_limit_s``.

    Args:
        start: Starting point (its values also fix every parameter not fitted).
        fit: Parameters and bounds; :func:`default_fit_parameters` when None.
        method: 'cma' (CMA-ES of the ``cma`` package, from ``start`` in the bounds' unit
            cube of log values, until its own stopping rules hold), 'nelder-mead' (local,
            from ``start``) or 'differential-evolution' (global, ``start`` seeds it).
        time_limit_s: Wall-clock budget; the best point so far is returned when it runs out.
        seed: Random seed of CMA-ES and differential evolution.
        progress: Called with (cost, params, result) at each improvement.
        convergence: If given, (evaluations, best cost) is appended at each improvement.
        sigma0: CMA-ES initial step, a fraction of each bound's log range.

    Raises:
        ValueError: Unknown method, or a start value outside its bounds.
    """
    from scipy import optimize  # noqa: PLC0415 (scipy is slow to import)

    fit = tuple(fit) if fit is not None else default_fit_parameters()
    z0 = np.array([math.log(getattr(start, p.name)) for p in fit])
    lower = np.array([math.log(p.low) for p in fit])
    upper = np.array([math.log(p.high) for p in fit])
    for p, value in zip(fit, z0, strict=True):
        if not math.log(p.low) - 1e-12 <= value <= math.log(p.high) + 1e-12:
            raise ValueError(f'{p.name}: start value {math.exp(value):g} outside its bounds')
    deadline = time.monotonic() + time_limit_s
    start_result = evaluate(start)
    best: dict[str, Any] = {'cost': start_result.cost(), 'params': start,
                            'result': start_result, 'evaluations': 1}
    if convergence is not None:
        convergence.append((1, best['cost']))
    if progress is not None:
        progress(best['cost'], start, start_result)

    class _TimeUpError(Exception):
        pass

    def objective(z: Array) -> float:
        z = np.clip(z, lower, upper)
        try:
            params = _with_vector(start, fit, z)
        except ValueError:
            return 1e6
        result = evaluate(params)
        cost = result.cost()
        best['evaluations'] += 1
        if cost < best['cost']:
            best.update(cost=cost, params=params, result=result)
            if convergence is not None:
                convergence.append((best['evaluations'], cost))
            if progress is not None:
                progress(cost, params, result)
        if time.monotonic() > deadline:
            raise _TimeUpError
        return cost

    try:
        if method == 'cma':
            _run_cma(objective, z0, lower, upper, sigma0=sigma0, seed=seed)
        elif method == 'nelder-mead':
            optimize.minimize(objective, z0, method='Nelder-Mead',
                              bounds=list(zip(lower, upper, strict=True)),
                              options={'maxfev': 100000, 'xatol': 1e-3, 'fatol': 1e-4,
                                       'initial_simplex': _initial_simplex(z0, lower, upper)})
        elif method == 'differential-evolution':
            optimize.differential_evolution(
                objective, list(zip(lower, upper, strict=True)), x0=z0, seed=seed,
                popsize=8, maxiter=100000, tol=1e-6, polish=False, init='sobol')
        else:
            raise ValueError(f'method: unknown {method!r}')
    except _TimeUpError:
        _LOG.info('calibration time box of %.0f s reached', time_limit_s)
    return best['params'], best['result']


def _run_cma(objective: Callable[[Array], float], z0: Array, lower: Array, upper: Array, *,
             sigma0: float, seed: int) -> None:
    """CMA-ES (``cma``) on the unit cube of the log bounds until its stopping rules hold."""
    import cma  # noqa: PLC0415 (optional heavy import)

    span = upper - lower
    strategy = cma.CMAEvolutionStrategy(
        (z0 - lower) / span, sigma0,
        {'bounds': [0.0, 1.0], 'seed': seed + 1, 'verbose': -9, 'tolfun': 1e-4,
         'tolx': 1e-4})
    while not strategy.stop():
        candidates = strategy.ask()
        strategy.tell(candidates, [objective(lower + np.asarray(c) * span)
                                   for c in candidates])


def _initial_simplex(z0: Array, lower: Array, upper: Array) -> Array:
    """Simplex of +-15 % (in log space, bounded) steps around the start."""
    n = z0.size
    simplex = np.tile(z0, (n + 1, 1))
    for i in range(n):
        step = 0.15 if z0[i] + 0.15 <= upper[i] else -0.15
        simplex[i + 1, i] = float(np.clip(z0[i] + step, lower[i], upper[i]))
    return simplex


def short_summary(result: CalibrationResult) -> str:
    """One line: overshoot/settling per event, wn, zeta, targets met, constraint figures."""
    events = ' '.join(f'{e.overshoot_pct:5.1f}%/{e.settling_time_s:4.2f}s' for e in result.events)
    met = sum(t.met for t in result.targets())
    return (f'{events} wn {result.wn_rad_s:5.1f} zeta {result.zeta:.3f} met {met}/10 '
            f'x {1e3 * result.min_position_m:.0f}-{1e3 * result.max_position_m:.0f} mm '
            f'pmin {result.min_pressure_abs_pa / 1e5:.2f} bar')


def residual_table(result: CalibrationResult) -> str:
    """Text table of every target: paper, model, band, relative residual, met."""
    lines = [f'{"target":30s} {"paper":>8s} {"model":>8s} {"band":>17s} {"resid":>7s}  met']
    for target in result.targets():
        lines.append(
            f'{target.name:30s} {target.paper:8.3f} {target.model:8.3f} '
            f'[{target.low:7.3f},{target.high:7.3f}] {100 * target.relative_residual:6.1f}%  '
            f'{"yes" if target.met else "NO"}')
    met = sum(t.met for t in result.targets())
    low, mean, high = result.lowering_opening
    lines.append(
        f'lowering 11-12 s: piston-side CBV stroke {low:.3f}-{high:.3f} (mean {mean:.3f}, must '
        f'lie in {METERING_RANGE}), CBV share of the P1-to-tank drop '
        f'{result.lowering_cbv_drop_share:.2f}, velocity ripple '
        f'{1e3 * result.lowering_ripple_m_s:.2f} mm/s, P2 ripple '
        f'{result.lowering_p2_ripple_pa / 1e5:.2f} bar; holding after the stops: max |v| '
        + ', '.join(f'{1e3 * v:.3f}' for v in result.holding_speed_m_s) + ' mm/s, max CBV stroke '
        + ', '.join(f'{y:.3f}' for y in result.holding_cbv_stroke)
        + f'; CBV setting / holding pressure {result.setting_ratio:.2f} (>= {CBV_SETTING_FACTOR})'
        + '; after the stops RMS(chamber - port) / ring amplitude '
        + ', '.join(f'{r:.3f}' for r in result.stop_follow_ratio)
        + f' (<= {STOP_FOLLOW_LIMIT}), least CBV stroke '
        + ', '.join(f'{y:.3f}' for y in result.stop_open_stroke)
        + f'; constraints hold: {result.constraints_hold}')
    lines.append(
        f'{met}/10 targets met; stroke {1e3 * result.min_position_m:.1f}-'
        f'{1e3 * result.max_position_m:.1f} mm (end stop reached: {result.end_stop_reached}); '
        f'min pressure {result.min_pressure_abs_pa / 1e5:.2f} bar abs '
        f'(cavitation: {result.cavitated})')
    return '\n'.join(lines)
