"""Sweeps give the same table for the same seed: in process, on a pool, on Dask, from the CLI.

A short scenario (tests/sweep/short.yaml: one start and one stop, 1.1 s) and two samples keep
this quick; the numbers are the real closed loop's (plant, estimator, every controller).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest

from boomstab_bringup import cli
from boomstab_lab.compare import CONTROLLED
from boomstab_lab.experiments import LoopSetup
from boomstab_lab.sweep import SweepJob, SweepProgress, run_sweep
from boomstab_lab.sweep_ranges import load_sweep_ranges
from boomstab_lab.sweep_report import summarise, table_csv, write_report

SHORT = Path(__file__).resolve().parent / 'short.yaml'
SEED = 20261217
N = 2


@pytest.fixture(scope='module')
def job() -> SweepJob:
    setup = LoopSetup.load(SHORT)
    ranges = load_sweep_ranges(scenario=setup.scenario, plant_params=setup.plant_params)
    return SweepJob(setup=setup, scenario=setup.scenario, ranges=ranges, seed=SEED)


@pytest.fixture(scope='module')
def serial_rows(job: SweepJob) -> list[dict[str, Any]]:
    return run_sweep(job, N, workers=1)


def test_rows_hold_every_controller_and_the_sampled_values(
        job: SweepJob, serial_rows: list[dict[str, Any]]) -> None:
    assert [row['sample'] for row in serial_rows] == list(range(N))
    for row in serial_rows:
        assert set(row['modes']) == set(CONTROLLED)
        assert set(row['values']) == {*job.ranges.names, 'noise_seed'}
        for mode in CONTROLLED:
            events = row['modes'][mode]['events']
            assert [e['name'] for e in events] == ['extend_start', 'extend_stop']
    # two variants are two machines: their no-control overshoots differ
    off = [row['modes']['pd']['events'][0]['off_overshoot_pct'] for row in serial_rows]
    assert off[0] != off[1]
    summary = summarise(serial_rows)
    for mode in CONTROLLED:
        mean = summary[mode]['reductions']['mean']
        assert mean['worst_pct'] <= mean['p5_pct'] <= mean['median_pct']
        assert mean['worst_pct'] == min(r['modes'][mode]['mean_reduction_pct']
                                        for r in serial_rows)


def test_a_process_pool_gives_the_same_table(job: SweepJob,
                                             serial_rows: list[dict[str, Any]]) -> None:
    stream = io.StringIO()
    pooled = run_sweep(job, N, workers=2, progress=SweepProgress(N, stream=stream))
    assert table_csv(pooled) == table_csv(serial_rows)
    assert pooled == serial_rows
    assert f'{N}/{N} samples' in stream.getvalue()


def test_a_dask_local_cluster_gives_the_same_table(job: SweepJob,
                                                   serial_rows: list[dict[str, Any]]) -> None:
    import distributed  # noqa: PLC0415 (pinned in requirements.txt: missing is a failure)

    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = run_sweep(job, N, scheduler=cluster.scheduler_address)
    assert table_csv(on_dask) == table_csv(serial_rows)
    assert on_dask == serial_rows


def test_the_cli_writes_the_same_report_for_the_same_seed(
        tmp_path: Path, job: SweepJob, serial_rows: list[dict[str, Any]],
        capsys: pytest.CaptureFixture[str]) -> None:
    # One sample, off and fuzzy PD only: a mode's numbers do not depend on the other modes run
    out = tmp_path / 'cli'
    status = cli.main(['sweep', '--scenario', str(SHORT), '--samples', '1', '--seed',
                       str(SEED), '--workers', '1', '--controllers', 'fuzzy_pd',
                       '--out', str(out), '--no-plots'])
    assert status == 0
    assert '1/1 samples' in capsys.readouterr().err  # the progress line
    first = serial_rows[0]
    expected_rows = [{**first, 'modes': {'fuzzy_pd': first['modes']['fuzzy_pd']}}]
    expected = tmp_path / 'expected'
    write_report(expected_rows, expected, scenario=job.scenario.name, seed=SEED,
                 ranges=job.ranges, plots=False)
    for name in ('table.csv', 'sweep.json', 'report.md'):
        assert (out / name).read_bytes() == (expected / name).read_bytes(), name
    document = json.loads((out / 'sweep.json').read_text(encoding='utf-8'))
    assert document['seed'] == SEED and document['samples'] == 1
    assert list(document['summary']) == ['fuzzy_pd']


def test_plots_are_written(tmp_path: Path, job: SweepJob,
                           serial_rows: list[dict[str, Any]]) -> None:
    paths = write_report(serial_rows, tmp_path, scenario=job.scenario.name, seed=SEED,
                         ranges=job.ranges)
    pngs = [p for p in paths if p.suffix == '.png']
    assert {p.name for p in pngs} == {*(f'reductions_{m}.png' for m in CONTROLLED),
                                      'mean_reduction.png'}
    for path in pngs:
        assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert '![mean_reduction](mean_reduction.png)' in (tmp_path / 'report.md').read_text(
        encoding='utf-8')
