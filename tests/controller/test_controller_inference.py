"""Rule-base evaluation: hand-computed values, the three implementations, surface properties."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from boomstab_controller.core.inference import (
    FuzzyGainScheduler,
    denormalise_gain,
    normalised_gains_reference,
)
from boomstab_controller.core.rules import KP_TABLE, RuleBase

E = math.e
SCHEDULER = FuzzyGainScheduler()
BENCH_FILE = Path(__file__).resolve().parents[2] / 'bench' / 'bench_fuzzy.py'


def all_three(x: float, dx: float) -> list[tuple[float, float]]:
    kp, kd = SCHEDULER.normalised_gains(x, dx)
    return [(float(kp), float(kd)), SCHEDULER.normalised_gains_scalar(x, dx),
            normalised_gains_reference(x, dx)]


# (x̄, Δx̄, K'p, K'd), each computed by hand from Tables 3-4 and K' = sum(mu K'_i)/sum(mu):
HAND_VALUES = [
    # only ZO/ZO fires (strength 1): Kp B, Kd B -> 1 - e^-4 for both
    (0.0, 0.0, 1 - E**-4, 1 - E**-4),
    # only PB/PB fires: Kp B, Kd S -> 1 - e^-4, e^-4
    (1.0, 1.0, 1 - E**-4, E**-4),
    # only PS/ZO fires: Kp B, Kd S
    (1 / 3, 0.0, 1 - E**-4, E**-4),
    # only ZO/PM fires: Kp S, Kd B
    (0.0, 2 / 3, E**-4, 1 - E**-4),
    # ZO/ZO (Kp B, Kd B) and ZO/PS (Kp S, Kd B) at 0.5 each:
    # Kp = 0.5 (1 - e^-2) + 0.5 e^-2 = 0.5, Kd = 1 - e^-2
    (0.0, 1 / 6, 0.5, 1 - E**-2),
    # ZO/ZO and PS/ZO (both Kp B; Kd B and S) at 0.5: Kp = 1 - e^-2, Kd = 0.5
    (1 / 6, 0.0, 1 - E**-2, 0.5),
    # NS/NS, NS/ZO, ZO/NS, ZO/ZO at 0.25: Kp B, B, S, B and Kd B, S, B, B
    # -> 0.25 (3 (1 - e^-1) + e^-1) = 0.75 - 0.5 e^-1 for both
    (-1 / 6, -1 / 6, 0.75 - 0.5 / E, 0.75 - 0.5 / E),
    # beyond the universe the shoulders saturate: same as PB/NB (Kp B, Kd S)
    (4.0, -9.0, 1 - E**-4, E**-4),
    # x̄ = 0.1: ZO 0.7, PS 0.3; Δx̄ = 0: rules ZO/ZO (Kp B, Kd B) 0.7 and PS/ZO (Kp B, Kd S) 0.3
    (0.1, 0.0, 0.7 * (1 - E**-2.8) + 0.3 * (1 - E**-1.2),
     0.7 * (1 - E**-2.8) + 0.3 * E**-1.2),
]


@pytest.mark.parametrize(('x', 'dx', 'kp_expected', 'kd_expected'), HAND_VALUES)
def test_hand_computed_values(x: float, dx: float, kp_expected: float,
                              kd_expected: float) -> None:
    for kp, kd in all_three(x, dx):
        assert kp == pytest.approx(kp_expected, abs=1e-12)
        assert kd == pytest.approx(kd_expected, abs=1e-12)


def grid_with_edges() -> tuple[np.ndarray, np.ndarray]:
    axis = np.unique(np.concatenate([np.linspace(-1.3, 1.3, 53), np.arange(-8, 9) / 6.0,
                                     np.arange(-3, 4) / 3.0 + 1e-13,
                                     np.arange(-3, 4) / 3.0 - 1e-13]))
    x, dx = np.meshgrid(axis, axis, indexing='ij')
    return x.ravel(), dx.ravel()


def test_vectorised_scalar_and_loop_agree_to_1e12() -> None:
    x, dx = grid_with_edges()
    kp, kd = SCHEDULER.normalised_gains(x, dx)
    for index in range(x.size):
        reference = normalised_gains_reference(float(x[index]), float(dx[index]))
        scalar = SCHEDULER.normalised_gains_scalar(float(x[index]), float(dx[index]))
        assert abs(kp[index] - reference[0]) <= 1e-12
        assert abs(kd[index] - reference[1]) <= 1e-12
        assert abs(scalar[0] - reference[0]) <= 1e-12
        assert abs(scalar[1] - reference[1]) <= 1e-12


def load_bench() -> ModuleType:
    pytest.importorskip('skfuzzy')
    spec = importlib.util.spec_from_file_location('bench_fuzzy', BENCH_FILE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_skfuzzy_antecedents_give_identical_gains() -> None:
    """scikit-fuzzy's memberships and product strengths + the same consequent step."""
    bench = load_bench()
    x, dx = grid_with_edges()
    skf_kp, skf_kd = bench.SkfuzzyRuleBase().normalised_gains(x, dx)
    kp, kd = SCHEDULER.normalised_gains(x, dx)
    np.testing.assert_allclose(skf_kp, kp, rtol=0, atol=1e-12)
    np.testing.assert_allclose(skf_kd, kd, rtol=0, atol=1e-12)


def test_skfuzzy_rule_strengths_match_ours() -> None:
    bench = load_bench()
    strengths = bench.SkfuzzyRuleBase().strengths([0.1, -0.5], [0.0, 0.9])
    assert strengths.shape == (2, 7, 7)
    assert strengths[0, 3, 3] == pytest.approx(0.7) and strengths[0, 4, 3] == pytest.approx(0.3)
    assert strengths[1, 1, 5] == pytest.approx(0.5 * 0.3)
    np.testing.assert_allclose(strengths.sum(axis=(1, 2)), 1.0, atol=1e-14)


def test_generic_centroid_is_a_different_reading() -> None:
    bench = load_bench()
    centroid = bench.SkfuzzyRuleBase().mamdani_centroid(0.0, 0.0)
    # Only ZO/ZO fires at strength 1: Zhao's reading gives 1 - e^-4 = 0.98; the centroid of the
    # whole 'big' set is far lower.
    assert centroid[0] < 0.9


def test_surfaces_are_even_in_both_inputs() -> None:
    x, dx = grid_with_edges()
    kp, kd = SCHEDULER.normalised_gains(x, dx)
    for mirrored in [(-x, dx), (x, -dx), (-x, -dx)]:
        kp_m, kd_m = SCHEDULER.normalised_gains(*mirrored)
        np.testing.assert_allclose(kp_m, kp, atol=1e-12)
        np.testing.assert_allclose(kd_m, kd, atol=1e-12)


def test_surfaces_reach_their_bounds_at_set_centres_only() -> None:
    x, dx = grid_with_edges()
    for gains in SCHEDULER.normalised_gains(x, dx):
        assert gains.min() == pytest.approx(E**-4, abs=1e-12)
        assert gains.max() == pytest.approx(1 - E**-4, abs=1e-12)
    centres = np.arange(-3, 4) / 3.0
    cx, cdx = np.meshgrid(centres, centres, indexing='ij')
    kp, _ = SCHEDULER.normalised_gains(cx, cdx)
    expected = np.where(np.array(KP_TABLE) == 'B', 1 - E**-4, E**-4)
    np.testing.assert_allclose(kp, expected, atol=1e-12)


def test_gain_falls_monotonically_from_a_big_centre_to_a_small_one() -> None:
    # Kp along x̄ = 0 from ZO/ZO (B) to ZO/PS (S) falls strictly; from ZO/PS (S) to ZO/PM (S)
    # (two S rules) it rises to e^-2 midway and falls back.
    path = np.linspace(0.0, 1 / 3, 201)
    kp, _ = SCHEDULER.normalised_gains(np.zeros_like(path), path)
    assert (np.diff(kp) < 0).all()
    kp_ss, _ = SCHEDULER.normalised_gains(np.zeros_like(path), path + 1 / 3)
    assert kp_ss[0] == pytest.approx(E**-4) and kp_ss[-1] == pytest.approx(E**-4)
    assert kp_ss[100] == pytest.approx(E**-2)  # two S rules at 0.5: e^-2


def test_two_big_rules_dip_to_one_minus_e_minus_two_midway() -> None:
    path = np.linspace(0.0, 1 / 3, 201)
    kp, _ = SCHEDULER.normalised_gains(path, np.zeros_like(path))
    assert kp[100] == pytest.approx(1 - E**-2)
    np.testing.assert_allclose(kp, kp[::-1], atol=1e-12)  # symmetric about the midpoint
    assert (np.diff(kp[:101]) < 0).all() and (np.diff(kp[100:]) > 0).all()


def test_nan_propagates_in_the_vectorised_path_and_is_rejected_in_the_scalar_one() -> None:
    kp, kd = SCHEDULER.normalised_gains([0.0, math.nan], [0.0, 0.0])
    assert math.isfinite(kp[0]) and math.isnan(kp[1]) and math.isnan(kd[1])
    with pytest.raises(ValueError, match='must be finite'):
        SCHEDULER.normalised_gains_scalar(math.nan, 0.0)


def test_custom_rule_base_changes_the_result() -> None:
    all_small = RuleBase(kp_table=tuple(('S',) * 7 for _ in range(7)))
    kp, kd = FuzzyGainScheduler(all_small).normalised_gains_scalar(0.0, 0.0)
    assert kp == pytest.approx(E**-4) and kd == pytest.approx(1 - E**-4)
    assert normalised_gains_reference(0.0, 0.0, all_small)[0] == pytest.approx(E**-4)


def test_denormalise_gain_keeps_sign_and_range() -> None:
    assert denormalise_gain(0.0, 0.0, -100.0) == 0.0
    assert denormalise_gain(1.0, 0.0, -100.0) == -100.0
    assert denormalise_gain(0.25, 2.0, 10.0) == pytest.approx(4.0)
