"""Generated blocks of the docs: measured figures rendered from the result files they come from.

A block in a Markdown file is::

    <!-- BEGIN <kind> from <source> -->
    ...rendered text...
    <!-- END <kind> -->

``<source>`` is a file relative to the repository root: a result (``docs/results/...``,
written by ``boomstab compare``) or a node's shipped parameter file; ``<kind>`` names the
renderer in :data:`RENDERERS`. ``check`` reports
every block whose text is not what its source renders to (``tests/docs`` runs it over the
README and docs/), and ``python -m boomstab_lab.docblocks --write FILE...`` rewrites the blocks
from their sources. ``make results`` re-measures the sources and then rewrites the blocks.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Final

import yaml

from boomstab_lab.compare import CONTROLLED, LABELS
from boomstab_sim.core.paper import (
    EVENT_NAMES,
    EVENT_TIMES_S,
    EVENT_TITLES,
    PAPER_TABLE5,
    PAPER_TABLE6,
)

__all__ = ['BLOCK', 'RENDERERS', 'Mismatch', 'check', 'main', 'render', 'write']

#: One generated block: its kind, its source and its text.
BLOCK: Final = re.compile(
    r'<!-- BEGIN (?P<kind>[a-z0-9_-]+) from (?P<source>\S+) -->\n(?P<body>.*?)'
    r'<!-- END (?P=kind) -->', re.S)


def _load(path: Path) -> Any:
    return json.loads(path.read_text(encoding='utf-8'))


def _mark(ok: bool) -> str:
    return 'met' if ok else '**MISSED**'


def _table6(source: Path) -> str:
    """Table 6 of the paper scenario: no control and the fuzzy PD beside the paper's rows."""
    doc = _load(source)
    runs = {mode: {e['name']: e for e in run['events'] if abs(e['t_s'] - EVENT_TIMES_S.get(
        e['name'], math.nan)) < 1e-9} for mode, run in doc['runs'].items()}
    paper = {key: {name: (os_, ts) for name, os_, ts in rows}
             for key, rows in PAPER_TABLE6.items()}
    targets = doc['targets']['fuzzy_pd']['events']
    lines = ['| event | no control: overshoot % / settling s (paper) | fuzzy PD (paper) | '
             'reduction of overshoot / settling, fuzzy PD (paper target) |',
             '|---|---|---|---|']
    for name in EVENT_NAMES:
        off, on = runs['off'][name], runs['fuzzy_pd'][name]
        p_off, p_on = paper['no_control'][name], paper['proposed'][name]
        t = targets[name]
        lines.append(
            f'| {EVENT_TITLES[name]} ({EVENT_TIMES_S[name]:g} s) '
            f'| {off["overshoot_pct"]:.1f} / {off["settling_time_s"]:.3f} '
            f'({p_off[0]:.1f} / {p_off[1]:.2f}) '
            f'| {on["overshoot_pct"]:.1f} / {on["settling_time_s"]:.3f} '
            f'({p_on[0]:.1f} / {p_on[1]:.2f}) '
            f'| {t["overshoot_reduction_pct"]:.1f} % {_mark(t["overshoot_met"])} / '
            f'{t["settling_reduction_pct"]:.1f} % {_mark(t["settling_met"])} '
            f'({t["overshoot_target_pct"]:.1f} / {t["settling_target_pct"]:.1f} %) |')
    met = sum(t[key] for t in targets.values() for key in ('overshoot_met', 'settling_met'))
    lines += ['', f'Paper reductions met by the fuzzy PD: {met} of {2 * len(targets)}.']
    return '\n'.join(lines) + '\n'


def _table5(source: Path) -> str:
    """Table 5: the dominant pole pair without control and with the fuzzy PD."""
    poles = _load(source)['poles']
    lines = ['| | dominant pole (1/s) | wn (rad/s) | damping |', '|---|---|---|---|']
    for key, label in (('no_control', 'paper, without control'),
                       ('proposed', 'paper, with control')):
        real, imag = PAPER_TABLE5[key]
        wn = math.hypot(real, imag)
        lines.append(f'| {label} | {real:.2f} +- {imag:.2f}i | {wn:.1f} | {-real / wn:.4f} |')
    for mode in ('off', *CONTROLLED):
        if mode in poles:
            pole = poles[mode]
            lines.append(f'| model, {LABELS[mode]} | {pole["real"]:.2f} +- {pole["imag"]:.2f}i '
                         f'| {pole["wn_rad_s"]:.1f} | {pole["zeta"]:.4f} |')
    return '\n'.join(lines) + '\n'


def _suite(source: Path) -> str:
    """The evaluation suite in one table: mean and worst per-case reduction per controller."""
    doc = _load(source)
    rows = doc['cases']
    modes = [m for m in CONTROLLED if m in rows[0]['modes']]
    lines = [f'| controller ({len(rows)} cases of the {doc["suite"]} suite) | mean of the '
             'per-case mean reductions (%) | worst case (%) | cases worse than no control |',
             '|---|---|---|---|']
    for mode in modes:
        means = [row['modes'][mode]['mean_reduction_pct'] for row in rows]
        worse = sum(bool(row['modes'][mode]['never_worse_violations']) for row in rows)
        lines.append(f'| {LABELS[mode]} | {sum(means) / len(means):.1f} | {min(means):.1f} '
                     f'| {worse} of {len(rows)} |')
    return '\n'.join(lines) + '\n'


_PARAMETER_LINE: Final = re.compile(r'^\s+(?P<name>\w+): (?P<value>\S+) +# (?P<comment>.*)$')
_ROS_TYPES: Final = ((bool, 'bool'), (int, 'integer'), (float, 'double'), (str, 'string'))


def _parameters(source: Path) -> str:
    """A node's parameter table: every key of its shipped file with that line's comment."""
    lines = ['| parameter | type | unit, source (the shipped file\'s comment) |', '|---|---|---|']
    for line in source.read_text(encoding='utf-8').splitlines():
        match = _PARAMETER_LINE.match(line)
        if match is None:
            continue
        value = yaml.safe_load(match['value'])
        if isinstance(value, str):  # 150e5: a double to ROS 2 (rcl), a string to YAML 1.1
            with contextlib.suppress(ValueError):
                value = float(value)
        kind = next(name for cls, name in _ROS_TYPES if isinstance(value, cls))
        comment = match['comment'].replace('|', '\\|')
        lines.append(f'| `{match["name"]}` | {kind} | {comment} |')
    return '\n'.join(lines) + '\n'


#: The kinds of block and what renders each from its source file.
RENDERERS: Final[Mapping[str, Callable[[Path], str]]] = {
    'table6': _table6, 'table5': _table5, 'suite': _suite, 'params': _parameters,
}


def render(kind: str, source: Path) -> str:
    """The text of a block of ``kind`` from ``source``.

    Raises:
        ValueError: An unknown kind, or a source that is missing.
    """
    if kind not in RENDERERS:
        raise ValueError(f'unknown block kind {kind!r} (known: {", ".join(RENDERERS)})')
    if not source.is_file():
        raise ValueError(f'{source}: the source of a {kind} block does not exist')
    return RENDERERS[kind](source)


class Mismatch:
    """A block whose text is not what its source renders to."""

    def __init__(self, doc: Path, kind: str, source: str, expected: str, found: str) -> None:
        self.doc, self.kind, self.source = doc, kind, source
        self.expected, self.found = expected, found

    def __str__(self) -> str:
        return f'{self.doc}: block {self.kind} from {self.source} disagrees with its source'


def _blocks(doc: Path, root: Path) -> list[tuple[re.Match[str], str]]:
    text = doc.read_text(encoding='utf-8')
    return [(m, render(m['kind'], root / m['source'])) for m in BLOCK.finditer(text)]


def check(docs: Sequence[Path], *, root: Path) -> list[Mismatch]:
    """Every block of ``docs`` that disagrees with its source (empty: all agree)."""
    return [Mismatch(doc, m['kind'], m['source'], expected, m['body'])
            for doc in docs for m, expected in _blocks(doc, root) if m['body'] != expected]


def write(doc: Path, *, root: Path) -> int:
    """Rewrite the blocks of ``doc`` from their sources; returns how many changed."""
    text = doc.read_text(encoding='utf-8')
    changed = 0

    def replace(m: re.Match[str]) -> str:
        nonlocal changed
        body = render(m['kind'], root / m['source'])
        changed += body != m['body']
        return f'<!-- BEGIN {m["kind"]} from {m["source"]} -->\n{body}<!-- END {m["kind"]} -->'

    doc.write_text(BLOCK.sub(replace, text), encoding='utf-8')
    return changed


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m boomstab_lab.docblocks [--write] FILE...``: check (or rewrite) the blocks."""
    parser = argparse.ArgumentParser(prog='python -m boomstab_lab.docblocks',
                                     description=__doc__.split('\n')[0] if __doc__ else None)
    parser.add_argument('files', nargs='+', type=Path, help='Markdown files')
    parser.add_argument('--write', action='store_true', help='rewrite the blocks')
    parser.add_argument('--root', type=Path, default=Path('.'),
                        help='the folder the sources are relative to (default: here)')
    args = parser.parse_args(argv)
    try:
        if args.write:
            for doc in args.files:
                print(f'{doc}: {write(doc, root=args.root)} block(s) changed')
            return 0
        mismatches = check(args.files, root=args.root)
    except ValueError as exc:
        print(f'docblocks: error: {exc}', file=sys.stderr)
        return 2
    for mismatch in mismatches:
        print(mismatch, file=sys.stderr)
    return 1 if mismatches else 0


if __name__ == '__main__':
    sys.exit(main())
