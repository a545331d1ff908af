"""report.md from two runs' bags, and boomstab demo end to end (idempotent output folder)."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]

from boomstab_bringup import cli
from boomstab_bringup.recording.loopbag import write_run_bag
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.sim import build_controller
from boomstab_lab.report import ReportRun, write_report
from boomstab_sim.core.paper import PAPER_NO_CONTROL, PAPER_PROPOSED
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.run_record import summary_metrics, write_metrics
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

FIGURES = ['fig15_pressure.png', 'fig16_velocity.png', 'fig17_kp.png', 'fig18_kd.png',
           'fig19_position.png', 'fig20_position.png']


def synthetic_run(out: Path, controller: str, duration_s: float) -> Path:
    """A run folder as the bringup leaves it (bag/, metrics.json), from the in-process loop."""
    scenario = dataclasses.replace(load_scenario(paper_scenario_path()), duration_s=duration_s)
    estimator = control = None
    if controller != 'off':
        estimator, control = build_controller('fuzzy_pd')
    record = run_closed_loop(scenario, plant_params=load_plant_params(), estimator=estimator,
                             controller=control)
    write_run_bag(record, out / 'bag')
    write_metrics(out / 'metrics.json', summary_metrics(record, controller=controller))
    return out


@pytest.mark.slow
def test_report_has_table6_beside_the_paper_figures_and_bags(tmp_path: Path) -> None:
    runs = [ReportRun(label='No control', controller='off',
                      run_dir=synthetic_run(tmp_path / 'no_control', 'off', 15.0)),
            ReportRun(label='Fuzzy PD', controller='fuzzy_pd',
                      run_dir=synthetic_run(tmp_path / 'fuzzy_pd', 'fuzzy_pd', 15.0),
                      replay_dir=tmp_path / 'replay' / 'fuzzy_pd')]
    assert cli.main(['replay', str(runs[1].run_dir / 'bag'), '--out',
                     str(runs[1].replay_dir)]) == 0
    report = write_report(tmp_path, runs).read_text()
    ours = {run: {e['name']: e for e in json.loads(
        (tmp_path / run / 'metrics.json').read_text())['events']}
        for run in ('no_control', 'fuzzy_pd')}
    lines = report.splitlines()
    for (name, overshoot, settling), (_, overshoot_on, settling_on) in zip(
            PAPER_NO_CONTROL, PAPER_PROPOSED, strict=True):
        # Every one of the four events: its row holds our computed values beside the paper's.
        off, on = ours['no_control'][name], ours['fuzzy_pd'][name]
        row = next(i for i, line in enumerate(lines) if f'({off["t_s"]:g} s) | No control' in line)
        assert (f'| {off["overshoot_pct"]:.1f} | {overshoot:.1f} | '
                f'{off["settling_time_s"]:.2f} | {settling:.2f} |') in lines[row], name
        assert (f'| Fuzzy PD | {on["overshoot_pct"]:.1f} | {overshoot_on:.1f} | '
                f'{on["settling_time_s"]:.2f} | {settling_on:.2f} |') in lines[row + 1], name
        reduction = 100.0 * (off['overshoot_pct'] - on['overshoot_pct']) / off['overshoot_pct']
        assert lines[row + 2].startswith(f'| | reduction | {reduction:.0f} % |'), name
    for figure in FIGURES:
        assert (tmp_path / 'figures' / figure).stat().st_size > 1000
        assert f'](figures/{figure})' in report
    for bag in ('no_control/bag', 'fuzzy_pd/bag', 'replay/fuzzy_pd/bag'):
        assert re.search(rf'\| `{bag}` \| \d+ \| [0-9.]+ (KiB|MiB) \|', report), bag
    # Estimator accuracy from the replay, a dash where the run was not replayed.
    assert re.search(r'\| Fuzzy PD \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \|', report)
    assert '| No control | - | - | - | - | - |' in report


@pytest.mark.slow
def test_demo_writes_everything_and_replaces_only_its_own_entries(tmp_path: Path) -> None:
    out = tmp_path / 'demo'
    (out / 'figures').mkdir(parents=True)
    (out / 'figures' / 'stale.png').write_text('old')
    (out / 'report.md').write_text('old report')
    (out / 'mine.txt').write_text('not the demo\'s')
    scenario = tmp_path / 'short.yaml'
    scenario.write_text('name: short\nduration_s: 0.4\ncommand:\n  - {t: 0.0, u: 0.0}\n'
                        '  - {t: 0.05, u: 1.0}\n  - {t: 0.2, u: 0.0}\n  - {t: 0.25, u: -1.0}\n'
                        '  - {t: 0.35, u: 0.0}\n')
    domains = {fresh_domain_id()}
    while len(domains) < 2:  # the two runs go side by side, one domain each
        domains.add(fresh_domain_id())
    assert cli.main(['demo', '--out', str(out), '--scenario', str(scenario), '--domain-id',
                     *map(str, sorted(domains)), '--quiet']) == 0
    assert (out / 'mine.txt').read_text() == 'not the demo\'s'
    assert not (out / 'figures' / 'stale.png').exists()
    assert sorted(p.name for p in (out / 'figures').iterdir()) == sorted(FIGURES)
    assert 'Table 6' in (out / 'report.md').read_text()
    for run in ('no_control', 'fuzzy_pd'):
        assert (out / run / 'bag' / 'metadata.yaml').exists()
        assert json.loads((out / run / 'metrics.json').read_text())['controller'] in (
            'off', 'fuzzy_pd')
        accuracy = json.loads((out / 'replay' / run / 'accuracy.json').read_text())
        assert accuracy['recorded_estimate_max_abs_diff']['x_hat'] == 0.0
    stages = json.loads((out / 'demo.json').read_text())['wall_time']
    assert stages['total_s'] > 0
