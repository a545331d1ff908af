"""``boomstab sweep`` with bad input: one line on stderr, exit status 2, nothing run."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from boomstab_bringup import cli
from boomstab_lab.sweep import SweepProgress

SHORT = Path(__file__).resolve().parent / 'short.yaml'


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith('boomstab sweep: error: ')
    return err[0]


def test_a_missing_scenario_is_a_clear_error(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / 'nope.yaml'
    line = _error(capsys, ['sweep', '--scenario', str(missing), '--samples', '1',
                           '--out', str(tmp_path / 'out')])
    assert str(missing) in line and 'cannot read file' in line
    assert not (tmp_path / 'out').exists()


def test_a_malformed_scenario_is_a_clear_error(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / 'bad.yaml'
    bad.write_text(SHORT.read_text(encoding='utf-8').replace('mass_scale: 1.0',
                                                             'mass_scale: heavy'),
                   encoding='utf-8')
    line = _error(capsys, ['sweep', '--scenario', str(bad), '--samples', '1',
                           '--out', str(tmp_path / 'out')])
    assert "key 'mass_scale'" in line


def test_a_bad_ranges_file_is_a_clear_error(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    ranges = tmp_path / 'ranges.yaml'
    # 1.5 x the 190.3 bar piston-side setting: beyond the cartridge's 280 bar maximum
    ranges.write_text('plant_scales: {cbv: {fields: [cbv_piston_crack_pa], min: 1.0, '
                      'max: 1.5}}\n', encoding='utf-8')
    line = _error(capsys, ['sweep', '--scenario', str(SHORT), '--samples', '1',
                           '--ranges', str(ranges), '--out', str(tmp_path / 'out')])
    assert "key 'plant_scales.cbv.max'" in line and '280 bar' in line


@pytest.mark.parametrize(('option', 'value', 'key'), [
    ('--samples', '0', '--samples'), ('--workers', '0', '--workers'),
    ('--controllers', 'off,lqr', '--controllers'), ('--seed', '-1', '--seed')])
def test_bad_options_are_clear_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      option: str, value: str, key: str) -> None:
    argv = ['sweep', '--scenario', str(SHORT), '--samples', '1', '--out', str(tmp_path)]
    argv[argv.index(option) + 1 if option in argv else len(argv):] = (
        [value, *argv[argv.index(option) + 2:]] if option in argv else [option, value])
    line = _error(capsys, argv)
    assert f"key '{key}'" in line


def test_progress_reports_the_time_left_from_an_injected_clock() -> None:
    now = [100.0]
    stream = io.StringIO()
    progress = SweepProgress(4, stream=stream, clock=lambda: now[0], interval_s=0.0)
    assert 'nan' not in progress.line() and '~? left' in progress.line()
    now[0] = 110.0
    progress.advance(1)
    assert progress.remaining_s() == pytest.approx(30.0)
    assert '1/4 samples, 10 s elapsed, ~30 s left' in stream.getvalue()
    now[0] = 140.0
    progress.advance(3)
    assert progress.remaining_s() == 0.0
    assert stream.getvalue().splitlines()[-1].endswith('4/4 samples, 40 s elapsed, ~0 s left')


def test_an_invalid_sampled_machine_stops_the_sweep_before_any_run(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Each end is valid alone; Coulomb above breakaway in between (static >= Coulomb).
    ranges = tmp_path / 'ranges.yaml'
    ranges.write_text('plant_scales:\n'
                      '  c: {fields: [coulomb_friction_n], min: 1.0, max: 2.2}\n'
                      '  s: {fields: [static_friction_n], min: 0.5, max: 1.0}\n',
                      encoding='utf-8')
    line = _error(capsys, ['sweep', '--scenario', str(SHORT), '--samples', '20',
                           '--ranges', str(ranges), '--out', str(tmp_path / 'out')])
    assert line.startswith('boomstab sweep: error: sample ') and 'static_friction_n' in line
    assert not (tmp_path / 'out').exists()


def test_sweep_is_registered_and_its_help_renders(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        cli.main(['--help'])
    assert info.value.code == 0
    assert '    sweep ' in capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        cli.build_parser().parse_args(['sweep', '--help'])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for option in ('--scenario', '--samples', '--out', '--seed', '--ranges', '--workers',
                   '--scheduler', '--controllers'):
        assert option in text
