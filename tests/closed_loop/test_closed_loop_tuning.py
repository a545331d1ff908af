"""Tuning helpers against the real plant, estimator and controller: mapping, scores, search."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from boomstab_bringup.cli import main
from boomstab_controller.core import ControllerParams, default_params_path, load_controller_params
from boomstab_lab.experiments import (
    Knobs,
    LoopSetup,
    evaluate,
    off_knobs,
    run_knobs,
    suite_paths,
)
from boomstab_lab.objective import (
    COST_TERMS,
    FINAL_SHIFT_LIMIT_M,
    OVERSHOOT_FLOOR_PCT,
    PAPER_REDUCTIONS,
    SETTLING_FLOOR_S,
    case_cost,
    case_cost_terms,
    end_stop_events,
    never_worse_violations,
    ratchet_violations,
    reductions,
    scored_events,
)
from boomstab_lab.search import (
    VARIANTS,
    Dimension,
    SearchSpace,
    convergence_csv,
    default_search_space,
    render_controller_file,
    search,
)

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
    # 2 % relative (and at least the floors: 1 point, 20 ms) is allowed, more is not.
    slightly = _summary([50.9, 40.8, 71.4, 30.6], [0.407, 0.713, 0.611, 0.611])
    assert never_worse_violations(off, slightly) == []
    worse = _summary([52, 40, 70, 30], [0.4, 0.7, 0.6, 0.65])
    found = never_worse_violations(off, worse)
    assert len(found) == 2
    assert found[0].startswith('extend_start at 0 s: overshoot')
    assert found[1].startswith('retract_stop at 3 s: settling')
    assert case_cost(off, worse) > case_cost(off, slightly)


def test_floors_make_small_differences_equal() -> None:
    """Below 1 point of overshoot or 20 ms of settling a difference is none (never-worse and
    the reductions); above them the relative reading holds."""
    assert (OVERSHOOT_FLOOR_PCT, SETTLING_FLOOR_S) == (1.0, 0.020)
    off = _summary([0.0, 1.4, 70, 30], [0.4, 0.039, 0.6, 0.6])
    small = _summary([0.2, 2.3, 70, 30], [0.4, 0.058, 0.6, 0.6])
    assert never_worse_violations(off, small) == []
    assert reductions(off, small)['extend_start'] == (0.0, 0.0)
    assert reductions(off, small)['extend_stop'] == (0.0, 0.0)
    big = _summary([1.2, 4.2, 70, 30], [0.4, 0.096, 0.6, 0.6])
    found = never_worse_violations(off, big)
    assert [text.split(':')[1].split()[0] for text in found] == ['overshoot', 'overshoot',
                                                                 'settling']
    assert reductions(off, big)['extend_stop'][1] == pytest.approx(100 * (0.039 - 0.096)
                                                                   / 0.039)


def test_end_stop_events_are_scored_apart() -> None:
    """A stop on an end stop leaves Table 6 and costs 1 per bar of P1 added there."""
    off = _summary([50, 40, 70, 30], [0.4, 0.7, 0.6, 0.6])
    for event in off['events']:  # type: ignore[attr-defined]
        event.update(p_final_pa=40e5, overshoot_level_pct=10.0)
    off['events'][3]['end_stop'] = True  # type: ignore[index]
    run = json.loads(json.dumps(off))
    run['events'][3].update(settling_time_s=0.174, p_final_pa=75e5)
    assert [e.name for e in scored_events(off, run)] == ['extend_start', 'extend_stop',
                                                         'retract_start']
    assert never_worse_violations(off, run) == []
    (stop,) = end_stop_events(off, run)
    # 35 bar of level shift (less the 1 bar floor) and 7.5 - 4 bar more swing (less 1 bar).
    assert stop.added_pa == pytest.approx(34e5 + 2.5e5)
    terms = case_cost_terms(off, run)
    assert tuple(terms) == COST_TERMS
    assert terms['end_stop'] == pytest.approx(36.5)
    assert case_cost(off, run) == pytest.approx(sum(terms.values()))
    assert case_cost(off, off) == pytest.approx(case_cost(off, run) - 36.5)


def test_a_pressure_ratchet_beyond_ten_percent_costs_and_is_listed() -> None:
    off = _summary([50, 40, 70, 30], [0.4, 0.7, 0.6, 0.6])
    off['pre_start_pressures_pa'] = [[10.0, 64e5, 28e5]]
    within = dict(off, pre_start_pressures_pa=[[10.0, 70e5, 30.8e5]])  # +9.4 %, +10 %
    assert ratchet_violations(off, within) == []
    assert case_cost_terms(off, within)['ratchet'] == 0.0
    pumped = dict(off, pre_start_pressures_pa=[[10.0, 64e5, 42e5]])  # P2 +50 %
    assert ratchet_violations(off, pumped) == [
        'P2 before the start at 10 s: 42.0 bar vs off 28.0 bar']
    assert case_cost_terms(off, pumped)['ratchet'] == pytest.approx(5.0 * 40.0)


def test_search_is_cma_es_and_reports_its_convergence(setup: LoopSetup) -> None:
    """A capped search: every generation recorded, the best is the least cost, and a search
    stopped by its evaluation cap says it did not converge."""
    space = SearchSpace(mode='pd', variant='pd', dimensions=(
        Dimension(name='kd_fixed', low=-4.0, high=0.0, start=0.0),
        Dimension(name='kp_fixed', low=-400.0, high=0.0, start=0.0)),
        fixed={'command_headroom': 1.0})
    result = search(setup, space, max_evaluations=4, popsize=2, log=lambda _: None)
    assert result.history[0].knobs.mode == 'pd'
    assert len(result.history) >= 4
    assert result.best.cost == min(e.cost for e in result.history)
    assert [p.evaluations for p in result.convergence] == [2 * (i + 1) for i in
                                                          range(len(result.convergence))]
    best_so_far = [p.best_cost for p in result.convergence]
    assert best_so_far == sorted(best_so_far, reverse=True)
    assert not result.converged and 'maxfevals' in result.stop_reasons
    assert convergence_csv(result).splitlines()[0].startswith('generation,evaluations,best')
    tried = {(e.knobs.kd_fixed, e.knobs.kp_fixed) for e in result.history}
    assert len(tried) == len(result.history)  # CMA-ES samples, no grid


def test_search_space_covers_gains_scales_highpass_and_gate() -> None:
    names = {d.name for d in default_search_space('fuzzy_pd').dimensions}
    assert {'kp_max', 'kd_max', 'kp_ratio', 'kd_ratio', 'x_error_norm_scale',
            'dx_error_norm_scale',
            'highpass_cutoff_rad_s', 'gate_retract_delay_s', 'gate_ring_threshold_m',
            'gate_stop_max_s'} <= names
    kp_constant = default_search_space('fuzzy_kp_constant')
    assert 'kp_ratio' not in {d.name for d in kp_constant.dimensions}
    knobs = kp_constant.knobs(kp_constant.start_point())
    assert knobs.kp_min == knobs.kp_max
    both = default_search_space('fuzzy_both_constant').knobs(
        default_search_space('fuzzy_both_constant').start_point())
    assert (both.kp_min, both.kd_min) == (both.kp_max, both.kd_max)
    assert set(VARIANTS) >= {'pd', 'pressure_feedback', 'fuzzy_pd', 'fuzzy_kd_constant'}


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
    assert main(['tune', '--max-evaluations', '2', '--popsize', '2', '--scenario',
                 str(scenario), '--out', str(out)]) == 0
    best = json.loads((out / 'best.json').read_text())
    assert set(best) == {'fuzzy_pd', 'pd', 'pressure_feedback'}
    params = load_controller_params(out / 'controller_node.yaml')
    assert params.mode == 'fuzzy_pd'
    assert params.kd_max == pytest.approx(best['fuzzy_pd']['kd_max'])
    assert params.kd_fixed == pytest.approx(best['pd']['kd_fixed'])
    assert params.pressure_feedback_gain == pytest.approx(
        best['pressure_feedback']['pressure_feedback_gain'])
    # One machine: every mode keeps the shipped operator mapping (not searched).
    shipped = load_controller_params()
    assert {best[m]['command_headroom'] for m in best} == {shipped.command_headroom}
    assert params.command_headroom == shipped.command_headroom
    text = (out / 'controller_node.yaml').read_text()
    assert text.count('Source: boomstab tune') >= 8
    assert (out / 'search.md').read_text().startswith('# boomstab tune')
    printed = capsys.readouterr().out
    assert 'best fuzzy_pd' in printed
    assert 'NOT converged (maxfevals)' in printed and 'cost terms: reward' in printed
    assert (out / 'convergence_fuzzy_pd.csv').read_text().count('\n') >= 2
    assert 'highpass_cutoff_rad_s' in (out / 'estimator_overlay.yaml').read_text()
    # A capped search is no converged one: --install refuses it.
    assert main(['tune', '--max-evaluations', '2', '--popsize', '2', '--mode', 'pd',
                 '--scenario', str(scenario), '--out', str(tmp_path / 'x'), '--install']) == 1
    # A warm start from that file evaluates its points first.
    again = tmp_path / 'again'
    assert main(['tune', '--max-evaluations', '2', '--popsize', '2', '--mode', 'pd',
                 '--scenario', str(scenario), '--start', str(out / 'best.json'), '--out',
                 str(again)]) == 0
    first_line = (again / 'history.jsonl').read_text().splitlines()[0]
    assert json.loads(first_line)['knobs']['kd_fixed'] == best['pd']['kd_fixed']


def test_the_file_tune_writes_is_the_dataclass_with_the_shipped_descriptions() -> None:
    shipped = default_params_path().read_text(encoding='utf-8').splitlines()
    written = render_controller_file({}, provenance=['nothing searched']).splitlines()
    start = written.index('/**/controller_node:')
    # Nothing searched: every key, value and description is the shipped file's, in the
    # dataclass's order.
    assert written[start:] == shipped[shipped.index('/**/controller_node:'):]
    keys = [line.split(':')[0].strip() for line in written[start + 2:]]
    assert keys == [f.name for f in dataclasses.fields(ControllerParams)]
