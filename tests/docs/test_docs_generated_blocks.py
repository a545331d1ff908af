"""The docs' measured figures: every generated block equals what its source file renders to.

A figure in a generated block (``<!-- BEGIN kind from source -->``) that disagrees with the
result file it comes from fails here; so does a README without the headline blocks.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from boomstab_lab import docblocks

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / 'README.md', *sorted((ROOT / 'docs').glob('*.md'))]


def test_every_generated_block_agrees_with_its_source() -> None:
    mismatches = docblocks.check(DOCS, root=ROOT)
    assert not mismatches, '\n'.join(
        f'{m}\n--- expected\n{m.expected}--- found\n{m.found}' for m in mismatches)


def test_the_readme_carries_the_headline_blocks() -> None:
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    kinds = {m['kind'] for m in docblocks.BLOCK.finditer(text)}
    assert {'table6', 'table5', 'suite'} <= kinds


def test_a_changed_figure_is_found(tmp_path: Path) -> None:
    source = tmp_path / 'docs' / 'results' / 'paper' / 'metrics.json'
    source.parent.mkdir(parents=True)
    shutil.copy(ROOT / 'docs' / 'results' / 'paper' / 'metrics.json', source)
    doc = tmp_path / 'doc.md'
    doc.write_text('intro\n<!-- BEGIN table5 from docs/results/paper/metrics.json -->\n'
                   '<!-- END table5 -->\nafter\n', encoding='utf-8')
    assert docblocks.write(doc, root=tmp_path) == 1
    assert docblocks.check([doc], root=tmp_path) == []
    assert doc.read_text(encoding='utf-8').startswith('intro\n<!-- BEGIN table5')
    data = json.loads(source.read_text(encoding='utf-8'))
    data['poles']['off']['zeta'] += 0.01  # the source moves: the doc is stale
    source.write_text(json.dumps(data), encoding='utf-8')
    (mismatch,) = docblocks.check([doc], root=tmp_path)
    assert mismatch.kind == 'table5'
    assert docblocks.main([str(doc), '--root', str(tmp_path)]) == 1


def test_unknown_kind_or_missing_source_is_an_error(tmp_path: Path) -> None:
    doc = tmp_path / 'doc.md'
    doc.write_text('<!-- BEGIN nope from x.json -->\n<!-- END nope -->\n', encoding='utf-8')
    with pytest.raises(ValueError, match='unknown block kind'):
        docblocks.check([doc], root=tmp_path)
    doc.write_text('<!-- BEGIN table5 from x.json -->\n<!-- END table5 -->\n', encoding='utf-8')
    with pytest.raises(ValueError, match='does not exist'):
        docblocks.check([doc], root=tmp_path)
    assert docblocks.main([str(doc), '--root', str(tmp_path)]) == 2
