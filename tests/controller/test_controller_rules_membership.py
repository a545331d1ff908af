"""Rule tables (seed Tables 3-4) and membership functions (seed Figures 8-10)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boomstab_controller.core.membership import (
    INPUT_SET_FEET,
    INPUT_SET_PEAKS,
    big_inverse,
    input_memberships,
    mu_big,
    mu_small,
    small_inverse,
    triangle,
)
from boomstab_controller.core.rules import (
    INPUT_SET_NAMES,
    KD_TABLE,
    KP_TABLE,
    PAPER_RULE_BASE,
    RuleBase,
)

# The seed's Tables 3 and 4 as its text copy prints them: one string per x̄_error row NB..PB,
# one letter per Δx̄_error column NB..PB. Independent transcription of the tuples in rules.py.
SEED_TABLE_3 = ['BBBBBBB', 'SBBBBBS', 'SSBBBSS', 'SSSBSSS', 'SSBBBSS', 'SBBBBBS', 'BBBBBBB']
SEED_TABLE_4 = ['SSSSSSS', 'BBSSSBB', 'BBBSBBB', 'BBBBBBB', 'BBBSBBB', 'BBSSSBB', 'SSSSSSS']


def test_tables_match_the_seed_transcription() -> None:
    assert [''.join(row) for row in KP_TABLE] == SEED_TABLE_3
    assert [''.join(row) for row in KD_TABLE] == SEED_TABLE_4


@pytest.mark.parametrize('table', [KP_TABLE, KD_TABLE])
def test_tables_are_even_in_both_inputs(table: tuple[tuple[str, ...], ...]) -> None:
    grid = np.array(table)
    assert (grid == grid[::-1, :]).all()  # x̄ -> -x̄
    assert (grid == grid[:, ::-1]).all()  # Δx̄ -> -Δx̄


def test_tables_are_not_transpose_symmetric() -> None:
    # Row/column orientation matters: a transposed reading would change the rule base.
    assert np.array(KP_TABLE).tolist() != np.array(KP_TABLE).T.tolist()
    assert np.array(KD_TABLE).tolist() != np.array(KD_TABLE).T.tolist()


def test_rule_list_reads_like_the_tables() -> None:
    rules = PAPER_RULE_BASE.rules
    assert len(rules) == 49
    zo_zo = next(rule for rule in rules if rule.x_set == 'ZO' and rule.dx_set == 'ZO')
    assert (zo_zo.kp_set, zo_zo.kd_set) == ('B', 'B')
    nb_zo = next(rule for rule in rules if rule.x_set == 'NB' and rule.dx_set == 'ZO')
    assert (nb_zo.kp_set, nb_zo.kd_set) == ('B', 'S')
    zo_pm = next(rule for rule in rules if rule.x_set == 'ZO' and rule.dx_set == 'PM')
    assert (zo_pm.kp_set, zo_pm.kd_set) == ('S', 'B')
    assert PAPER_RULE_BASE.kp_big().sum() == sum(row.count('B') for row in SEED_TABLE_3)


def test_rule_base_rejects_malformed_tables() -> None:
    with pytest.raises(ValueError, match=r'^kp_table: must be 7 rows'):
        RuleBase(kp_table=KP_TABLE[:6])
    bad = tuple(tuple('M' if (i, j) == (2, 3) else v for j, v in enumerate(row))
                for i, row in enumerate(KD_TABLE))
    with pytest.raises(ValueError, match=r"^kd_table: entry \(NS, ZO\) is 'M'"):
        RuleBase(kd_table=bad)


def test_input_sets_are_seven_triangles_every_third() -> None:
    assert len(INPUT_SET_PEAKS) == len(INPUT_SET_NAMES) == 7
    assert INPUT_SET_PEAKS[0] == -1.0 and INPUT_SET_PEAKS[3] == 0.0 and INPUT_SET_PEAKS[6] == 1.0
    for peak, (foot_low, foot_high) in zip(INPUT_SET_PEAKS, INPUT_SET_FEET, strict=True):
        assert foot_low == pytest.approx(peak - 1 / 3)
        assert foot_high == pytest.approx(peak + 1 / 3)


def test_triangle_follows_the_seed_equation_case_by_case() -> None:
    a, b, c = -0.5, 0.0, 1.0
    values = triangle([-1.0, -0.5, -0.25, 0.0, 0.5, 1.0, 2.0, math.nan], a, b, c)
    assert values[:7].tolist() == pytest.approx([0.0, 0.0, 0.5, 1.0, 0.5, 0.0, 0.0])
    assert math.isnan(values[7])


def test_memberships_at_hand_picked_points() -> None:
    # x̄ = 0.1: between ZO (peak 0) and PS (peak 1/3): ZO = 1 - 0.3, PS = 0.3.
    members = input_memberships(0.1)
    assert members.tolist() == pytest.approx([0, 0, 0, 0.7, 0.3, 0, 0])
    assert input_memberships(-0.5).tolist() == pytest.approx([0, 0.5, 0.5, 0, 0, 0, 0])
    assert input_memberships(1.0).tolist() == pytest.approx([0, 0, 0, 0, 0, 0, 1])


def test_shoulders_saturate_beyond_the_universe() -> None:
    members = input_memberships([-7.0, -1.0, 1.0, 3.5, math.inf, -math.inf])
    assert members[:, 0].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    assert members[:, 6].tolist() == [0.0, 0.0, 1.0, 1.0, 1.0, 0.0]


def test_memberships_partition_unity_with_at_most_two_active() -> None:
    x = np.linspace(-1.5, 1.5, 3001)
    members = input_memberships(x)
    assert members.shape == (3001, 7)
    np.testing.assert_allclose(members.sum(axis=-1), 1.0, rtol=0, atol=1e-15)
    assert ((members > 0).sum(axis=-1) <= 2).all()
    assert (members >= 0).all() and (members <= 1).all()


def test_output_sets_and_their_inverses() -> None:
    assert mu_small(1.0) == 0.0 and mu_big(0.0) == 0.0
    assert mu_small(math.exp(-4)) == pytest.approx(1.0)
    assert mu_big(1 - math.exp(-4)) == pytest.approx(1.0)
    assert mu_small(0.0) == 1.0 and mu_big(1.0) == 1.0  # capped, no inf
    assert mu_small(math.exp(-2)) == pytest.approx(0.5)
    mu = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(mu_small(small_inverse(mu)), mu, atol=1e-12)
    np.testing.assert_allclose(mu_big(big_inverse(mu)), mu, atol=1e-12)
    assert small_inverse(1.0) == pytest.approx(math.exp(-4))
    assert big_inverse(1.0) == pytest.approx(1 - math.exp(-4))


def test_output_set_inverses_are_strictly_monotonic() -> None:
    mu = np.linspace(0.0, 1.0, 1001)
    assert (np.diff(small_inverse(mu)) < 0).all()
    assert (np.diff(big_inverse(mu)) > 0).all()
    k = np.linspace(0.02, 0.98, 97)
    assert (np.diff(mu_small(k)) < 0).all()
    assert (np.diff(mu_big(k)) > 0).all()
