"""The speed work leaves every output unchanged: each closed-loop case of golden_cases.py gives,
bit for bit, the estimates, controller outputs and recorded signals of the golden run (written
from main before the estimator, controller and run_closed_loop were made faster)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from golden_cases import GOLDEN_PATH, cases, digest, float_probe

GOLDEN = json.loads(GOLDEN_PATH.read_text(encoding='utf-8'))
CASES = dict(cases(Path('.')))


def test_every_case_has_a_golden() -> None:
    assert sorted(GOLDEN) == sorted([*CASES, 'float_probe'])


def test_golden_was_recorded_with_this_machines_rounding() -> None:
    # The digests hold bits: on a machine whose BLAS kernel or libm rounds otherwise, main
    # itself gives other bits. Record a golden there from the commit before the change
    # (tests/perf_golden/record_golden.py); this test says which of the two differs.
    assert float_probe() == GOLDEN['float_probe'], (
        "this machine's floating point differs from the golden's: re-record golden.json "
        'here from the commit before the speed change')


@pytest.mark.slow
@pytest.mark.parametrize('name', sorted(CASES))
def test_outputs_bit_identical_to_golden(name: str, tmp_path: Path) -> None:
    run = dict(cases(tmp_path))[name]
    got = digest(run())
    want = GOLDEN[name]
    assert sorted(got) == sorted(want), 'the set of recorded fields changed'
    changed = {field: {'golden': want[field]['sample'], 'now': got[field]['sample']}
               for field in want
               if (got[field]['sha256'], got[field]['n']) != (want[field]['sha256'],
                                                              want[field]['n'])}
    assert not changed, f'{len(changed)} fields differ from the golden run: {changed}'
