"""The one closed-loop stepper of the in-process lab: step k at t_k = k dt on the stamp grid.

Order of one step, the nodes' lockstep order: the plant's sample at t_k; the operator's command
of t_k; the work-port readings (the sample's measured pressures, or what a fault schedule makes
of them, :meth:`LoopStepper.readings`); the estimator's update with those readings, the command
of t_k and the valve command of step k-1 (0 at step 0); the controller's answer at t_k (none:
the valve gets the operator's command); the plant integrates [t_k, t_k+1] holding it.

Time: the integer step k is the state; ``t_k = (k dt_ns) / 1e9`` s with ``dt_ns`` the period
in whole nanoseconds, the time a ROS stamp carries
(:func:`boomstab_sim.core.scenario.control_times`), so the lab's runs, fault runs, poles,
estimator studies and the test chains see the instants the nodes see.

Every in-process loop runs on this class: :func:`.closed_loop.run_closed_loop`,
:func:`.faultloop.run_faulty_chain` (a subclass with the fault schedule's readings, message
faults and supervision), :mod:`.poles` (it sets the state between steps, and keeps
``t_k = k dt``: see there), :func:`.estimator_study.drift_run` and
``tests/nodes/inprocess_chain.py``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from boomstab_sim.core.plant import Plant, PlantSample

__all__ = ['LoopStepper', 'Readings', 'StepResult', 'step_time']

_NS_PER_S = 1_000_000_000  # ns/s, definition

#: This step's work-port readings (P_we, P_wr), Pa abs; None where none came.
Readings = tuple[float | None, float | None]


class _Estimating(Protocol):
    def update(self, t: float, p_work_extend: float, p_work_retract: float,
               u_operator: float, u_valve: float) -> Any: ...


class _Controlling(Protocol):
    def update(self, t: float, u_operator: float, estimate: Any) -> Any: ...


def step_time(k: int, dt_ns: int) -> float:
    """``t_k`` (s) of step ``k``: the stamp ``k dt_ns`` (ns) in seconds."""
    return (k * dt_ns) / _NS_PER_S


@dataclass(frozen=True, slots=True)
class StepResult:
    """What one step saw and sent."""

    k: int
    t: float  # s
    sample: PlantSample  # the plant at t_k (before the advance)
    u_operator: float  # fraction
    readings: Readings  # the readings the estimator got (Pa abs)
    estimate: Any  # the estimator's output, None without one (or without readings)
    output: Any  # the controller's output, None without one
    u_valve: float  # fraction, held over [t_k, t_k+1]


class LoopStepper:
    """Plant, estimator and controller stepped in the nodes' order.

    Args:
        plant: The plant, at step 0.
        dt: Control period (s).
        estimator: Fed the readings (``update(t, P_we, P_wr, u_operator, u_valve)``).
        controller: Answers ``update(t, u_operator, estimate)``; None: the valve gets the
            operator's command.
        operator: The operator's command from ``(t_k, sample)`` when :meth:`step` is given none.

    Raises:
        ValueError: dt not positive.
    """

    def __init__(self, plant: Plant, *, dt: float, estimator: _Estimating | None = None,
                 controller: _Controlling | None = None,
                 operator: Callable[[float, PlantSample], float] | None = None) -> None:
        if not math.isfinite(dt) or dt <= 0:
            raise ValueError(f'dt: must be finite and > 0, got {dt!r}')
        self.plant = plant
        self.dt = dt
        self.dt_ns = round(dt * _NS_PER_S)
        self.estimator = estimator
        self.controller = controller
        self.operator = operator
        self.k = 0
        self.u_valve = 0.0  # the valve command of the previous step (0 before step 0)

    @property
    def t(self) -> float:
        """``t_k`` (s) of the next step."""
        return self.time_of(self.k)

    def time_of(self, k: int) -> float:
        """``t_k`` (s) of step ``k``: the stamp time (:func:`step_time`)."""
        return step_time(k, self.dt_ns)

    def readings(self, k: int, sample: PlantSample) -> Readings:
        """The work-port readings of step ``k``: the sample's measured pressures."""
        return sample.p_work_extend, sample.p_work_retract

    def estimate(self, k: int, t: float, readings: Readings, u_operator: float) -> Any:
        """The estimator's update with this step's readings (None without one or them)."""
        p_we, p_wr = readings
        if self.estimator is None or p_we is None or p_wr is None:
            return None
        return self.estimator.update(t, p_we, p_wr, u_operator, self.u_valve)

    def control(self, k: int, t: float, u_operator: float, estimate: Any,
                readings: Readings) -> tuple[float, Any]:
        """``(u_valve, output)`` of step ``k``: the controller's, or the operator's command."""
        if self.controller is None:
            return u_operator, None
        output = self.controller.update(t, u_operator, estimate)
        return float(output.u_valve), output

    def step(self, u_operator: float | None = None, *, advance: bool = True) -> StepResult:
        """Run step k and (``advance``) integrate the plant to t_k+1.

        Args:
            u_operator: The operator's command; None: ``operator(t_k, sample)``.
            advance: Integrate the plant over the period (False at a run's last instant).

        Raises:
            ValueError: No command given and no operator; a valve command outside [-1, 1] or
                non-finite.
        """
        k = self.k
        t = self.time_of(k)
        sample = self.plant.sample()
        if u_operator is None:
            if self.operator is None:
                raise ValueError('u_operator: none given and the stepper has no operator')
            u_operator = self.operator(t, sample)
        readings = self.readings(k, sample)
        estimate = self.estimate(k, t, readings, u_operator)
        u_valve, output = self.control(k, t, u_operator, estimate, readings)
        if not math.isfinite(u_valve) or abs(u_valve) > 1.0 + 1e-12:
            raise ValueError(f'u_valve: controller returned {u_valve!r} at t={t:.3f} s')
        self.u_valve = u_valve
        if advance:
            self.plant.advance(u_valve, self.dt)
        self.k = k + 1
        return StepResult(k=k, t=t, sample=sample, u_operator=u_operator, readings=readings,
                          estimate=estimate, output=output, u_valve=u_valve)
