"""Evaluation of the seed's rule base (Section 5, Tables 3-4) as Zhao et al. (1993) defuzzify it.

The reading implemented here (see docs/controller.md for why):

1. Fuzzify: memberships ``mu_A_i(x̄)`` and ``mu_B_j(Δx̄)`` in the seven triangular sets
   (:func:`.membership.input_memberships`; inputs beyond +-1 saturate).
2. Rule strength: the product ``mu_ij = mu_A_i(x̄) * mu_B_j(Δx̄)`` (seed, truth value of rule i).
3. Each rule's crisp normalised gain is the inverse of its output set at its strength:
   ``K'_ij = exp(-4 mu_ij)`` for S, ``K'_ij = 1 - exp(-4 mu_ij)`` for B (the output sets are
   monotonic, so the inverse exists; Zhao, Tomizuka and Isaka, IEEE Trans. SMC 23(5), 1993).
4. Output: the strength-weighted mean ``K' = sum(mu_ij K'_ij) / sum(mu_ij)``.
5. Gains: ``Kp = Kp_min + K'_p (Kp_max - Kp_min)``, the same for Kd (seed, normalised gains).

Three implementations give the same numbers (tests hold them to 1e-12):
:meth:`FuzzyGainScheduler.normalised_gains` evaluates all 49 rules for arrays of inputs with
numpy; :meth:`FuzzyGainScheduler.normalised_gains_scalar` evaluates only the (at most four) rules
whose strength can be non-zero, for the one-sample-per-step control loop (it is the compiled
kernel's :func:`.kernel.normalised_gains`, which the controller's step runs); and
:func:`normalised_gains_reference` is the straightforward per-rule Python loop, kept as the
reference the other two are checked against.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from . import kernel as kn
from .membership import (
    INPUT_SET_FEET,
    INPUT_SET_PEAKS,
    OUTPUT_SET_EXPONENT,
    big_inverse,
    input_memberships,
    small_inverse,
)
from .rules import PAPER_RULE_BASE, RuleBase

__all__ = [
    'FuzzyGainScheduler',
    'denormalise_gain',
    'normalised_gains_reference',
    'put_rule_base',
]

FloatArray = npt.NDArray[np.float64]

_LAST_SET: Final = len(INPUT_SET_PEAKS) - 1


def denormalise_gain(k_norm: npt.ArrayLike, k_min: float, k_max: float) -> FloatArray:
    """Physical gain from a normalised one: ``k_min + K' (k_max - k_min)`` (seed Section 5).

    Args:
        k_norm: Normalised gain(s) K' in [0, 1].
        k_min: Gain at K' = 0 (any unit, any sign).
        k_max: Gain at K' = 1.
    """
    return k_min + np.asarray(k_norm, dtype=np.float64) * (k_max - k_min)


def put_rule_base(k: FloatArray, rule_base: RuleBase) -> None:
    """Store the rule tables, the output sets' exponent and the input cells in constants ``k``."""
    k[kn.K_KP_BIG:kn.K_KP_BIG + kn.N_SETS ** 2] = rule_base.kp_big().ravel()
    k[kn.K_KD_BIG:kn.K_KD_BIG + kn.N_SETS ** 2] = rule_base.kd_big().ravel()
    k[kn.K_OUTPUT_EXPONENT] = OUTPUT_SET_EXPONENT
    k[kn.K_CELLS:kn.K_CELLS + 4 * len(_CELLS)] = np.array(_CELLS).ravel()


class FuzzyGainScheduler:
    """The Tables 3-4 rule base, ready to evaluate.

    Args:
        rule_base: The two rule tables; default the seed's.
    """

    def __init__(self, rule_base: RuleBase = PAPER_RULE_BASE) -> None:
        self.rule_base = rule_base
        self._kp_big = rule_base.kp_big()
        self._kd_big = rule_base.kd_big()
        self._constants = np.zeros(kn.N_CONSTANTS)
        put_rule_base(self._constants, rule_base)

    def normalised_gains(
        self, x_error_norm: npt.ArrayLike, dx_error_norm: npt.ArrayLike,
    ) -> tuple[FloatArray, FloatArray]:
        """K'_p and K'_d for arrays of inputs, all 49 rules at once (vectorised numpy).

        Args:
            x_error_norm: Normalised error(s) x̄_error (saturated to [-1, 1]).
            dx_error_norm: Normalised error derivative(s) Δx̄_error, broadcastable with the first.

        Returns:
            ``(kp_norm, kd_norm)`` in [0, 1] with the broadcast shape; NaN where an input is NaN.
        """
        x_array, dx_array = np.broadcast_arrays(np.asarray(x_error_norm, dtype=np.float64),
                                                np.asarray(dx_error_norm, dtype=np.float64))
        strength = (input_memberships(x_array)[..., :, None]
                    * input_memberships(dx_array)[..., None, :])
        rising = big_inverse(strength)
        falling = small_inverse(strength)
        total = strength.sum(axis=(-2, -1))
        kp_norm = (strength * np.where(self._kp_big, rising, falling)).sum(axis=(-2, -1)) / total
        kd_norm = (strength * np.where(self._kd_big, rising, falling)).sum(axis=(-2, -1)) / total
        return kp_norm, kd_norm

    def normalised_gains_scalar(
        self, x_error_norm: float, dx_error_norm: float,
    ) -> tuple[float, float]:
        """K'_p and K'_d for one pair of inputs, from the at most four rules that can fire.

        With neighbouring triangles crossing at 0.5, an input in [-1, 1] lies between two
        adjacent peaks and only those two sets can have non-zero membership; the rules outside
        that 2 x 2 cell have strength 0 and add nothing to either sum.

        Args:
            x_error_norm: Normalised error x̄_error (saturated to [-1, 1]).
            dx_error_norm: Normalised error derivative Δx̄_error (saturated to [-1, 1]).

        Raises:
            ValueError: An input is not finite.
        """
        if not (math.isfinite(x_error_norm) and math.isfinite(dx_error_norm)):
            raise ValueError(
                f'x_error_norm: inputs must be finite, got {x_error_norm!r}, {dx_error_norm!r}')
        kp_norm, kd_norm = kn.normalised_gains(x_error_norm, dx_error_norm, self.constants)
        return float(kp_norm), float(kd_norm)

    @property
    def constants(self) -> FloatArray:
        """The kernel's constants array with this rule base (and the set geometry) filled in."""
        return self._constants


# Per cell (lower set index): the lower set's right foot and its falling side's run
# ``foot_high - peak_low``, the upper set's left foot and its rising side's run
# ``peak_high - foot_low`` (the breakpoints of the two memberships kernel.cell evaluates).
_CELLS: Final = tuple(
    (INPUT_SET_FEET[lower][1], INPUT_SET_FEET[lower][1] - INPUT_SET_PEAKS[lower],
     INPUT_SET_FEET[lower + 1][0], INPUT_SET_PEAKS[lower + 1] - INPUT_SET_FEET[lower + 1][0])
    for lower in range(_LAST_SET))


def _triangle_scalar(x: float, a: float, b: float, c: float) -> float:
    """The seed's triangular membership equation for one float, written out case by case."""
    if x <= a:
        return 0.0
    if x <= b:
        return (x - a) / (b - a)
    if x <= c:
        return (c - x) / (c - b)
    return 0.0


def normalised_gains_reference(
    x_error_norm: float, dx_error_norm: float, rule_base: RuleBase = PAPER_RULE_BASE,
) -> tuple[float, float]:
    """K'_p and K'_d by a straightforward loop over all 49 rules (the reference implementation).

    Args:
        x_error_norm: Normalised error x̄_error (saturated to [-1, 1]).
        dx_error_norm: Normalised error derivative Δx̄_error (saturated to [-1, 1]).
        rule_base: The two rule tables; default the seed's.
    """
    x_clipped = min(1.0, max(-1.0, x_error_norm))
    dx_clipped = min(1.0, max(-1.0, dx_error_norm))
    total = kp_sum = kd_sum = 0.0
    for rule in rule_base.rules:
        x_foot_low, x_foot_high = INPUT_SET_FEET[rule.row]
        dx_foot_low, dx_foot_high = INPUT_SET_FEET[rule.column]
        strength = (
            _triangle_scalar(x_clipped, x_foot_low, INPUT_SET_PEAKS[rule.row], x_foot_high)
            * _triangle_scalar(dx_clipped, dx_foot_low, INPUT_SET_PEAKS[rule.column],
                               dx_foot_high))
        kp_rule = (1.0 - math.exp(-4.0 * strength) if rule.kp_set == 'B'
                   else math.exp(-4.0 * strength))
        kd_rule = (1.0 - math.exp(-4.0 * strength) if rule.kd_set == 'B'
                   else math.exp(-4.0 * strength))
        total += strength
        kp_sum += strength * kp_rule
        kd_sum += strength * kd_rule
    return kp_sum / total, kd_sum / total
