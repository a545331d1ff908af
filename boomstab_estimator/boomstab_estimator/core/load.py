"""Static load from the chamber estimates, for the stop modes (an addition to the seed).

While the boom moves, the chamber estimates come from the work ports on one side and the
build-up on the other, and the mean of the net pressure force ``(P1 - P_atm) A1 -
(P2 - P_atm) A2`` is the load ``F_L`` of Eq. 11 (the oscillation's inertia force averages out;
friction biases it by ~1 %). After a stop, a chamber sealed by its counterbalance valve is only
known through the build-up integral (Eq. 24), which keeps any offset it picked up while a valve
was relieving. The force balance at standstill, ``P1 A1 - P2 A2 = F_L``, gives the pressure the
sealed chamber must settle to, and :meth:`LoadEstimator.static_pressure` is that target; the
estimator pulls the built-up chamber towards it with a time constant far longer than a boom
period, so the oscillation stays and only the mean is corrected. The per-sample maths is the
compiled kernel's (:func:`.kernel.static_balance`); this class is its Python face.
"""

from __future__ import annotations

from boomstab_estimator.core import kernel as kn

__all__ = ['LoadEstimator']


class LoadEstimator:
    """Exponential average of the net pressure force over the motion phases (N)."""

    def __init__(self, *, piston_area_m2: float, rod_side_area_m2: float,
                 atmospheric_pa: float, average_time_s: float) -> None:
        self._a1 = piston_area_m2
        self._a2 = rod_side_area_m2
        self._atm = atmospheric_pa
        self._tau = average_time_s
        self.force_n = 0.0

    def net_force(self, p_chamber_piston: float, p_chamber_rod: float) -> float:
        """``(P1 - P_atm) A1 - (P2 - P_atm) A2`` (N, + extends)."""
        return float(kn.net_force(p_chamber_piston, p_chamber_rod, self._atm, self._a1, self._a2))

    def reset(self, p_chamber_piston: float, p_chamber_rod: float) -> None:
        """Start from the balance of the given (initial) pressures."""
        self.force_n = self.net_force(p_chamber_piston, p_chamber_rod)

    def update(self, p_chamber_piston: float, p_chamber_rod: float, dt: float) -> None:
        """Fold one sample taken during a motion into the average."""
        self.force_n = float(kn.load_average(self.force_n, self.net_force(p_chamber_piston,
                                                                          p_chamber_rod),
                                             dt, self._tau))

    def static_pressure(self, *, side: str, p_other: float) -> float:
        """Pressure (Pa abs) of ``side`` ('piston' or 'rod') that balances the load at rest."""
        if side == 'piston':
            return float(kn.static_pressure_piston(self.force_n, p_other, self._atm, self._a1,
                                                   self._a2))
        if side == 'rod':
            return float(kn.static_pressure_rod(self.force_n, p_other, self._atm, self._a1,
                                                self._a2))
        raise ValueError(f"side: must be 'piston' or 'rod', got {side!r}")
