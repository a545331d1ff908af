"""Tuning helpers against the real plant, estimator and controller: mapping, scores, search."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from boomstab_bringup.cli import main
from boomstab_controller.core import load_controller_params
from boomstab_lab.experiments import (
    Knobs,
    LoopSetup,
    evaluate,
    off_knobs,
    run_knobs,
    suite_paths,
)
from boomstab_lab.objective import (
    FINAL_SHIFT_LIMIT_M,
    PAPER_REDUCTIONS,
    case_cost,
    never_worse_violations,
)
from boomstab_lab.search import Dimension, SearchSpace, search

EXTEND = """name: extend_only
duration_s: 1.6
command:
  - {t: 0.0, u: 0.0}
  - {t: 0.2, u: 1.0}
  - {t: 1.2, u: 0.0}
"""


@pytest.fixture(name='setup')
def fixture_setup(tmp_path: Path) -> LoopSetup:
    path = tmp_path / 'extend.yaml'
    path.write_text(EXTEND)
    return LoopSetup.load(path)


def test_paper_reductions_are_the_issue_targets() -> None:
    overshoot = [round(v[0], 1) for v in PAPER_REDUCTIONS.values()]
    settling = [round(v[1], 1) for v in PAPER_REDUCTIONS.values()]
    assert overshoot == [17.4, 30.2, 18.1, 47.1]
    assert settling == [32.4, 30.1, 30.3, 27.9]


def test_headroom_is_the_operator_mapping_on_the_unchanged_valve(setup: LoopSetup) -> None:
    """h = 0.8 maps the operator's 100 % to 80 % of the plant file's valve (off included):
    the machine is slower, nothing resizes the valve, and the estimator is told the mapping."""
    full = run_knobs(setup, Knobs(mode='off', command_headroom=1.0))
    mapped = run_knobs(setup, Knobs(mode='off', command_headroom=0.8))
    assert mapped.plant_params.valve_max_flow_m3s == setup.plant_params.valve_max_flow_m3s
    steady = (full.t > 0.8) & (full.t < 1.2)
    v_full = float(np.mean(full['velocity'][steady]))
    v_mapped = float(np.mean(mapped['velocity'][steady]))
    assert v_full > 0.05
    assert v_mapped < 0.9 * v_full
    assert np.max(np.abs(mapped['u_valve'])) == pytest.approx(0.8)
    # x_ideal follows the flow of the mapped command: it ends near the slower boom's position.
    assert mapped.estimator['x_ideal'][-1] < full.estimator['x_ideal'][-1]


def test_suites_are_disjoint_and_training_starts_with_the_paper() -> None:
    training = suite_paths('training')
    evaluation = suite_paths('evaluation')
    assert training[0].name == 'paper.yaml'
    assert len(training) >= 3 and len(evaluation) >= 12
    assert not {p.name for p in training} & {p.name for p in evaluation}
    assert all(p.name.startswith('eval_') for p in evaluation)
    with pytest.raises(ValueError, match='suite'):
        suite_paths('everything')


def _summary(overshoots: list[float], settlings: list[float], *, final: float = 0.1,
             saturated: float = 0.0) -> dict[str, object]:
    names = ['extend_start', 'extend_stop', 'retract_start', 'retract_stop']
    return {'events': [{'name': n, 't_s': float(i), 'overshoot_pct': o, 'settling_time_s': s}
                       for i, (n, o, s) in enumerate(zip(names, overshoots, settlings,
                                                         strict=True))],
            'final_position_m': final, 'max_abs_valve_command': 1.0,
            'saturated_fraction': saturated}


def test_case_cost_rewards_reductions_and_penalises_limits() -> None:
    off = _summary([50, 40, 70, 30], [0.4, 0.7, 0.6, 0.6])
    same = case_cost(off, off)
    better = case_cost(off, _summary([30, 20, 40, 10], [0.2, 0.3, 0.3, 0.3]))
    assert better < same
    assert same == pytest.approx(5.0 * np.mean([t for v in PAPER_REDUCTIONS.values()
                                                for t in v]))
    shifted = case_cost(off, _summary([30, 20, 40, 10], [0.2, 0.3, 0.3, 0.3],
                                      final=0.1 + FINAL_SHIFT_LIMIT_M + 2e-3))
    assert shifted == pytest.approx(better + 40.0)
    # A correction clipped at the valve's range is no penalty: the clip is by design.
    clipped = case_cost(off, _summary([30, 20, 40, 10], [0.2, 0.3, 0.3, 0.3], saturated=0.1))
    assert clipped == pytest.approx(better)


def test_never_worse_flags_each_event_beyond_two_percent() -> None:
    off = _summary([50, 40, 70, 30], [0.4, 0.7, 0.6, 0.6])
    assert never_worse_violations(off, off) == []
    # 2 % relative (plus the metric's resolution) is allowed, more is not.
    slightly = _summary([50.9, 40.8, 71.4, 30.6], [0.407, 0.713, 0.611, 0.611])
    assert never_worse_violations(off, slightly) == []
    worse = _summary([52, 40, 70, 30], [0.4, 0.7, 0.6, 0.65])
    found = never_worse_violations(off, worse)
    assert len(found) == 2
    assert found[0].startswith('extend_start at 0 s: overshoot')
    assert found[1].startswith('retract_stop at 3 s: settling')
    assert case_cost(off, worse) > case_cost(off, slightly)


def test_search_refines_the_grid_and_returns_its_best(setup: LoopSetup) -> None:
    """Grid (0, -2), then compass steps of 2 and 1 inside [-2, 0]: at most 3 candidates."""
    space = SearchSpace(mode='pd', dimensions=(
        Dimension(name='kd_fixed', grid=(0.0, -2.0), low=-2.0, high=0.0, step=2.0),),
        fixed={'command_headroom': 1.0})
    result = search(setup, space, min_step_fraction=0.5, log=lambda _: None)
    tried = [e.knobs.kd_fixed for e in result.history]
    assert tried[:2] == [0.0, -2.0]
    assert set(tried) <= {0.0, -1.0, -2.0} and len(tried) == len(set(tried))
    assert result.best.cost == min(e.cost for e in result.history)
    zero = result.history[0]
    assert zero.reductions()['extend_start'] == (0.0, 0.0)  # no gain = the off run
    assert result.best.knobs.kd_fixed != 0.0
    assert result.best.cost < zero.cost
    assert not result.stopped_by_time


def test_evaluate_off_reference_is_on_the_same_valve(setup: LoopSetup) -> None:
    knobs = Knobs(mode='pd', kd_fixed=-1.0, command_headroom=0.7, highpass_cutoff_rad_s=15.0)
    reference = off_knobs(knobs)
    assert (reference.mode, reference.command_headroom, reference.highpass_cutoff_rad_s) == (
        'off', 0.7, 15.0)
    result = evaluate(setup, knobs)
    assert result.off_summary['max_abs_valve_command'] == pytest.approx(0.7)
    assert result.summary['max_abs_valve_command'] <= 1.0
    assert result.summary['fallback_samples'] == 0


def test_tune_command_writes_loadable_files(tmp_path: Path, setup: LoopSetup,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    scenario = Path(str(setup.scenario.source))
    out = tmp_path / 'tune'
    assert main(['tune', '--quick', '--budget-s', '1', '--scenario', str(scenario),
                 '--out', str(out)]) == 0
    best = json.loads((out / 'best.json').read_text())
    assert set(best) == {'fuzzy_pd', 'pd', 'pressure_feedback'}
    params = load_controller_params(out / 'controller_node.yaml')
    assert params.mode == 'fuzzy_pd'
    assert params.kd_max == pytest.approx(best['fuzzy_pd']['kd_max'])
    assert params.kd_fixed == pytest.approx(best['pd']['kd_fixed'])
    assert params.pressure_feedback_gain == pytest.approx(
        best['pressure_feedback']['pf_gain_per_pa'])
    # One machine: every mode keeps the shipped operator mapping (not searched).
    shipped = load_controller_params()
    assert {best[m]['command_headroom'] for m in best} == {shipped.command_headroom}
    assert params.command_headroom == shipped.command_headroom
    text = (out / 'controller_node.yaml').read_text()
    assert text.count('Source: boomstab tune') >= 8
    assert (out / 'search.md').read_text().startswith('# boomstab tune')
    assert 'best fuzzy_pd' in capsys.readouterr().out
    # A warm start from that file evaluates its points first.
    again = tmp_path / 'again'
    assert main(['tune', '--quick', '--budget-s', '1', '--mode', 'pd', '--scenario',
                 str(scenario), '--start', str(out / 'best.json'), '--out', str(again)]) == 0
    first_line = (again / 'history.jsonl').read_text().splitlines()[0]
    assert json.loads(first_line)['knobs']['kd_fixed'] == best['pd']['kd_fixed']
