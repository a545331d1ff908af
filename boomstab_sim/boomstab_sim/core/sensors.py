"""Work-port pressure transducers (seed Figure 1, items 8.1 and 8.2).

Each transducer is an optional first-order lag (exactly discretised at the sample period)
followed by additive white noise from a seeded ``numpy.random.Generator``: the same seed gives
bit-identical readings.
"""

from __future__ import annotations

import math

import numpy as np

from boomstab_sim.core.params import NoiseParams

__all__ = ['WorkPortSensors']


class WorkPortSensors:
    """The two work-port transducers, P_we and P_wr (Pa absolute)."""

    def __init__(self, noise: NoiseParams | None, *, seed: int,
                 p_work_extend: float, p_work_retract: float) -> None:
        """Start both transducers settled at the given pressures.

        Args:
            noise: Noise and lag; None for ideal transducers.
            seed: Seed of the noise generator.
            p_work_extend: Initial true P_we (Pa).
            p_work_retract: Initial true P_wr (Pa).
        """
        self._noise = noise if noise is not None else NoiseParams()
        self._rng = np.random.default_rng(seed)
        self._filtered = [float(p_work_extend), float(p_work_retract)]
        self._reading = (0.0, 0.0)
        self._draw()

    def _draw(self) -> None:
        std = self._noise.pressure_std_pa
        if std > 0.0:
            noise = self._rng.normal(0.0, std, size=2)
            self._reading = (self._filtered[0] + float(noise[0]),
                             self._filtered[1] + float(noise[1]))
        else:
            self._reading = (self._filtered[0], self._filtered[1])

    def update(self, p_work_extend: float, p_work_retract: float, dt: float) -> None:
        """Advance the transducers by one sample period dt (s) to the new true pressures."""
        tau = self._noise.filter_time_constant_s
        weight = 1.0 if tau <= 0.0 else 1.0 - math.exp(-dt / tau)
        self._filtered[0] += weight * (float(p_work_extend) - self._filtered[0])
        self._filtered[1] += weight * (float(p_work_retract) - self._filtered[1])
        self._draw()

    @property
    def reading(self) -> tuple[float, float]:
        """Current measured (P_we, P_wr) in Pa."""
        return self._reading
