"""The fuzzy rule tables of the seed's Section 5 (Jose et al. 2025, Tables 3 and 4) as data.

Read each table like the paper prints it: one row per fuzzy set of the normalised error
``x̄_error`` (NB at the top, PB at the bottom), one column per fuzzy set of its normalised
derivative ``Δx̄_error`` (NB on the left, PB on the right); each entry is the output set of the
normalised gain, ``S`` (small) or ``B`` (big). The rule in row ``i`` and column ``j`` reads

    IF x̄_error is A_i AND Δx̄_error is B_j THEN K'_p is KP_TABLE[i][j] (and K'_d is KD_TABLE[i][j]).

The two tables are the K'_p and K'_d tables of Zhao, Tomizuka and Isaka, "Fuzzy gain scheduling
of PID controllers", IEEE Trans. SMC 23(5), 1993, Tables I-II, which the seed reproduces.
(The seed's text copy prints each table as run-together letters; the row and column order
above is the one the printed tables use, rows x̄_error NB..PB, columns Δx̄_error NB..PB.)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Final

import numpy as np
import numpy.typing as npt

__all__ = [
    'INPUT_SET_NAMES',
    'KD_TABLE',
    'KP_TABLE',
    'OUTPUT_SET_NAMES',
    'PAPER_RULE_BASE',
    'Rule',
    'RuleBase',
    'RuleTable',
]

#: The seven linguistic values of both inputs, in the order of the rows and columns below.
INPUT_SET_NAMES: Final = ('NB', 'NM', 'NS', 'ZO', 'PS', 'PM', 'PB')

#: The two output sets of K'_p and K'_d (seed Figure 10): small and big.
OUTPUT_SET_NAMES: Final = ('S', 'B')

RuleTable = tuple[tuple[str, ...], ...]

# Seed Table 3: fuzzy rules for K'_p.
KP_TABLE: Final[RuleTable] = (
    # Δx̄_error:  NB   NM   NS   ZO   PS   PM   PB       x̄_error
    ('B', 'B', 'B', 'B', 'B', 'B', 'B'),  # NB
    ('S', 'B', 'B', 'B', 'B', 'B', 'S'),  # NM
    ('S', 'S', 'B', 'B', 'B', 'S', 'S'),  # NS
    ('S', 'S', 'S', 'B', 'S', 'S', 'S'),  # ZO
    ('S', 'S', 'B', 'B', 'B', 'S', 'S'),  # PS
    ('S', 'B', 'B', 'B', 'B', 'B', 'S'),  # PM
    ('B', 'B', 'B', 'B', 'B', 'B', 'B'),  # PB
)

# Seed Table 4: fuzzy rules for K'_d.
KD_TABLE: Final[RuleTable] = (
    # Δx̄_error:  NB   NM   NS   ZO   PS   PM   PB       x̄_error
    ('S', 'S', 'S', 'S', 'S', 'S', 'S'),  # NB
    ('B', 'B', 'S', 'S', 'S', 'B', 'B'),  # NM
    ('B', 'B', 'B', 'S', 'B', 'B', 'B'),  # NS
    ('B', 'B', 'B', 'B', 'B', 'B', 'B'),  # ZO
    ('B', 'B', 'B', 'S', 'B', 'B', 'B'),  # PS
    ('B', 'B', 'S', 'S', 'S', 'B', 'B'),  # PM
    ('S', 'S', 'S', 'S', 'S', 'S', 'S'),  # PB
)


def _check_table(name: str, table: RuleTable) -> None:
    size = len(INPUT_SET_NAMES)
    if len(table) != size or any(len(row) != size for row in table):
        raise ValueError(f'{name}: must be {size} rows of {size} entries')
    for row_index, row in enumerate(table):
        for column_index, entry in enumerate(row):
            if entry not in OUTPUT_SET_NAMES:
                raise ValueError(
                    f'{name}: entry ({INPUT_SET_NAMES[row_index]}, '
                    f'{INPUT_SET_NAMES[column_index]}) is {entry!r}, expected S or B')


@dataclass(frozen=True)
class Rule:
    """One rule of the base: IF x̄ is ``x_set`` AND Δx̄ is ``dx_set`` THEN K'_p is ..., K'_d is ...

    Attributes:
        row: Index of ``x_set`` in :data:`INPUT_SET_NAMES`.
        column: Index of ``dx_set`` in :data:`INPUT_SET_NAMES`.
        x_set: Linguistic value of the normalised error.
        dx_set: Linguistic value of the normalised error derivative.
        kp_set: Output set of K'_p, ``'S'`` or ``'B'``.
        kd_set: Output set of K'_d, ``'S'`` or ``'B'``.
    """

    row: int
    column: int
    x_set: str
    dx_set: str
    kp_set: str
    kd_set: str


@dataclass(frozen=True, kw_only=True)
class RuleBase:
    """The pair of rule tables that schedules K'_p and K'_d.

    Attributes:
        kp_table: Output set per (x̄ row, Δx̄ column) for K'_p; default seed Table 3.
        kd_table: Output set per (x̄ row, Δx̄ column) for K'_d; default seed Table 4.
    """

    kp_table: RuleTable = KP_TABLE
    kd_table: RuleTable = KD_TABLE

    def __post_init__(self) -> None:
        _check_table('kp_table', self.kp_table)
        _check_table('kd_table', self.kd_table)

    def kp_big(self) -> npt.NDArray[np.bool_]:
        """(7, 7) mask, True where the K'_p rule's output set is B."""
        return np.array([[entry == 'B' for entry in row] for row in self.kp_table])

    def kd_big(self) -> npt.NDArray[np.bool_]:
        """(7, 7) mask, True where the K'_d rule's output set is B."""
        return np.array([[entry == 'B' for entry in row] for row in self.kd_table])

    @cached_property
    def rules(self) -> tuple[Rule, ...]:
        """All 49 rules, row by row, as a reader would list them from the tables."""
        return tuple(
            Rule(row=i, column=j, x_set=INPUT_SET_NAMES[i], dx_set=INPUT_SET_NAMES[j],
                 kp_set=self.kp_table[i][j], kd_set=self.kd_table[i][j])
            for i in range(len(INPUT_SET_NAMES)) for j in range(len(INPUT_SET_NAMES)))


#: The seed's rule base (Tables 3 and 4).
PAPER_RULE_BASE: Final = RuleBase()
