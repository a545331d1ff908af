"""The speed work leaves every output unchanged: each closed-loop case of golden_cases.py gives,
bit for bit, the estimates, controller outputs and recorded signals of the golden run (written
from main before the estimator, controller and run_closed_loop were made faster).

The digests hold bits, and bits depend on the machine's rounding (OpenBLAS picks its 3x3
kernels per CPU; libm). Where this machine's float probe equals the golden's, every field must
match bit for bit; elsewhere each field's nine stored sample values must match to 1e-6
relative (a faithful port of the cores differs from the golden by rounding, far below that).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from golden_cases import GOLDEN_PATH, cases, digest, float_probe

GOLDEN = json.loads(GOLDEN_PATH.read_text(encoding='utf-8'))
CASES = dict(cases(Path('.')))


def test_every_case_has_a_golden() -> None:
    assert sorted(GOLDEN) == sorted([*CASES, 'float_probe'])


@pytest.mark.slow
@pytest.mark.parametrize('name', sorted(CASES))
def test_outputs_bit_identical_to_golden(name: str, tmp_path: Path) -> None:
    run = dict(cases(tmp_path))[name]
    got = digest(run())
    want = GOLDEN[name]
    assert sorted(got) == sorted(want), 'the set of recorded fields changed'
    if float_probe() == GOLDEN['float_probe']:
        changed = {field: {'golden': want[field]['sample'], 'now': got[field]['sample']}
                   for field in want
                   if (got[field]['sha256'], got[field]['n']) != (want[field]['sha256'],
                                                                  want[field]['n'])}
    else:  # another machine's rounding: the sampled values, to 1e-6 relative
        changed = {field: {'golden': want[field]['sample'], 'now': got[field]['sample']}
                   for field in want if not _samples_close(got[field], want[field])}
    assert not changed, f'{len(changed)} fields differ from the golden run: {changed}'


def _samples_close(got: dict[str, Any], want: dict[str, Any]) -> bool:
    if got['n'] != want['n'] or len(got['sample']) != len(want['sample']):
        return False
    for mine, theirs in zip(got['sample'], want['sample'], strict=True):
        if not isinstance(theirs, list):  # a string field's distinct values
            if mine != theirs:
                return False
            continue
        a, b = float(mine[1]), float(theirs[1])
        if mine[0] != theirs[0] or not (math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)
                                        or (math.isnan(a) and math.isnan(b))):
            return False
    return True

