"""The boomstab command line: every subcommand is registered and its help renders."""

from __future__ import annotations

from pathlib import Path

import pytest

from boomstab_bringup.cli import build_parser, main

COMMANDS = ('bringup', 'calibrate', 'compare', 'demo', 'poles', 'ranges', 'reindex', 'replay',
            'rig', 'sim', 'tune')


def test_top_level_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(['--help'])
    assert info.value.code == 0
    listed = capsys.readouterr().out
    for command in COMMANDS:
        assert f'    {command} ' in listed


@pytest.mark.parametrize('command', COMMANDS)
def test_each_command_help_renders(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args([command, '--help'])
    assert info.value.code == 0
    assert f'boomstab {command}' in capsys.readouterr().out


def test_bad_file_is_one_line_and_status_2(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = tmp_path / 'bad.yaml'
    scenario.write_text('name: x\nduration_s: 1.0\ncommand:\n  - {t: 0.0, u: 1.5}\n')
    assert main(['sim', '--scenario', str(scenario), '--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(scenario) in err[0] and 'Traceback' not in err[0]
