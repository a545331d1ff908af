"""Membership functions of the seed's Section 5 (Jose et al. 2025, Figures 8-10).

Inputs: seven triangular sets NB..PB on the normalised universe [-1, 1] (Figure 8), each the
triangle of the seed's triangular-membership equation (Figure 9) with feet ``a``, ``c`` and
peak ``b``. Peaks sit every 1/3 (NB at -1, ZO at 0, PB at +1) and neighbouring triangles cross at
0.5, so for any input in [-1, 1] at most two sets are non-zero and their memberships add up to 1.
The outer sets are shoulders: an input beyond +-1 is saturated to +-1 first, so NB (PB) keeps
membership 1 for every input <= -1 (>= +1).

Outputs: the normalised gains K' in [0, 1] have the two logarithmic sets of Figure 10 and the
seed's output-membership equations (the same as Zhao, Tomizuka and Isaka 1993)::

    mu_small(K') = -ln(K') / 4          mu_big(K') = -ln(1 - K') / 4

both capped at 1. They are monotonic, so each has an inverse on mu in [0, 1]:
``K' = exp(-4 mu)`` (small) and ``K' = 1 - exp(-4 mu)`` (big). A rule that fires with strength
mu therefore names one crisp gain, which is what the inference in :mod:`.inference` uses.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import numpy.typing as npt

__all__ = [
    'INPUT_SET_FEET',
    'INPUT_SET_PEAKS',
    'OUTPUT_SET_EXPONENT',
    'big_inverse',
    'input_memberships',
    'mu_big',
    'mu_small',
    'small_inverse',
    'triangle',
]

FloatArray = npt.NDArray[np.float64]

_STEPS: Final = 3  # sets per half-universe: peaks at k/3, k = -3..3 (seed Figure 8)

#: Peak ``b`` of each input set NB..PB (normalised units, seed Figure 8).
INPUT_SET_PEAKS: Final = tuple(k / _STEPS for k in range(-_STEPS, _STEPS + 1))

#: Feet ``(a, c)`` of each input set: the neighbouring peaks (outside +-1 for the shoulders).
INPUT_SET_FEET: Final = tuple(((k - 1) / _STEPS, (k + 1) / _STEPS)
                              for k in range(-_STEPS, _STEPS + 1))

_PEAKS: Final = np.array(INPUT_SET_PEAKS)
_FEET_LOW: Final = np.array([foot for foot, _ in INPUT_SET_FEET])
_FEET_HIGH: Final = np.array([foot for _, foot in INPUT_SET_FEET])

#: The 4 in ``mu = -ln(K')/4`` of the seed's output-membership equations (Figure 10).
OUTPUT_SET_EXPONENT: Final = 4.0


def triangle(
    x: npt.ArrayLike, a: npt.ArrayLike, b: npt.ArrayLike, c: npt.ArrayLike,
) -> FloatArray:
    """Triangular membership of the seed's Figure 9 equation.

    ``0`` for ``x <= a``, ``(x - a)/(b - a)`` for ``a < x <= b``, ``(c - x)/(c - b)`` for
    ``b < x <= c`` and ``0`` for ``x > c``.

    Args:
        x: Input value(s).
        a: Left foot(s) (``a < b``), broadcastable with ``x``.
        b: Peak(s).
        c: Right foot(s) (``b < c``).

    Returns:
        Membership in [0, 1] with the broadcast shape; NaN where ``x`` is NaN.
    """
    x_array = np.asarray(x, dtype=np.float64)
    a, b, c = (np.asarray(v, dtype=np.float64) for v in (a, b, c))
    # For a < b < c the four cases are min(rising, falling) clipped at 0: on (a, b] the rising
    # side is <= 1 <= the falling side, on (b, c] the other way round, outside both <= 0.
    rising = (x_array - a) / (b - a)
    falling = (c - x_array) / (c - b)
    return np.maximum(np.minimum(rising, falling), 0.0)


def input_memberships(x_norm: npt.ArrayLike) -> FloatArray:
    """Memberships of a normalised input in the seven sets NB..PB.

    Args:
        x_norm: Normalised input(s); values beyond +-1 saturate (shoulder sets).

    Returns:
        Array of shape ``x_norm.shape + (7,)``; the last axis follows
        :data:`~.rules.INPUT_SET_NAMES`. Rows sum to 1 for finite inputs.
    """
    clipped = np.clip(np.asarray(x_norm, dtype=np.float64), -1.0, 1.0)[..., None]
    return triangle(clipped, _FEET_LOW, _PEAKS, _FEET_HIGH)


def mu_small(k_norm: npt.ArrayLike) -> FloatArray:
    """Membership of a normalised gain in the output set *small*: ``min(1, -ln(K')/4)``.

    Args:
        k_norm: Normalised gain(s) K' in [0, 1]; 0 maps to membership 1.
    """
    k_array = np.asarray(k_norm, dtype=np.float64)
    with np.errstate(divide='ignore'):
        return np.minimum(1.0, -np.log(k_array) / OUTPUT_SET_EXPONENT)


def mu_big(k_norm: npt.ArrayLike) -> FloatArray:
    """Membership of a normalised gain in the output set *big*: ``min(1, -ln(1 - K')/4)``.

    Args:
        k_norm: Normalised gain(s) K' in [0, 1]; 1 maps to membership 1.
    """
    k_array = np.asarray(k_norm, dtype=np.float64)
    with np.errstate(divide='ignore'):
        return np.minimum(1.0, -np.log1p(-k_array) / OUTPUT_SET_EXPONENT)


def small_inverse(mu: npt.ArrayLike) -> FloatArray:
    """The normalised gain at which *small* has membership ``mu``: ``K' = exp(-4 mu)``.

    Args:
        mu: Rule strength(s) in [0, 1]; the result lies in [exp(-4), 1], decreasing in mu.
    """
    return np.exp(-OUTPUT_SET_EXPONENT * np.asarray(mu, dtype=np.float64))


def big_inverse(mu: npt.ArrayLike) -> FloatArray:
    """The normalised gain at which *big* has membership ``mu``: ``K' = 1 - exp(-4 mu)``.

    Args:
        mu: Rule strength(s) in [0, 1]; the result lies in [0, 1 - exp(-4)], increasing in mu.
    """
    return -np.expm1(-OUTPUT_SET_EXPONENT * np.asarray(mu, dtype=np.float64))
