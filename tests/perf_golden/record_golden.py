"""Write golden.json from this tree (run once, on main before a speed change).

Usage: python tests/perf_golden/record_golden.py
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from golden_cases import GOLDEN_PATH, cases, digest, float_probe


def main() -> None:
    golden: dict[str, object] = {'float_probe': float_probe()}
    with tempfile.TemporaryDirectory() as directory:
        for name, run in cases(Path(directory)):
            golden[name] = digest(run())
            print(f'{name}: {len(golden[name])} fields', flush=True)
    GOLDEN_PATH.write_text(json.dumps(golden, indent=1, sort_keys=True) + '\n', encoding='utf-8')
    print(f'wrote {GOLDEN_PATH}')


if __name__ == '__main__':
    main()
