"""The seed's published results as data (Jose et al., Actuators 2025, 14, 336): one place.

Table 6 is the P1 overshoot (%) and settling time (s) at the four command events of the paper
scenario (Figure 14: +100 % from 2 s to 5 s, -100 % from 10 s to 12 s), without control and
with the proposed fuzzy PD; Table 5 the dominant pole pair (real part 1/s, imaginary part
rad/s) at steady +100 % extension. Everything that prints, targets or fits these numbers
imports them from here.
"""

from __future__ import annotations

from typing import Final

__all__ = [
    'EVENT_NAMES', 'EVENT_TIMES_S', 'EVENT_TITLES', 'PAPER_NO_CONTROL', 'PAPER_PROPOSED',
    'PAPER_TABLE5', 'PAPER_TABLE6',
]

#: The four command events of the paper scenario (Figure 14), in order.
EVENT_NAMES: Final = ('extend_start', 'extend_stop', 'retract_start', 'retract_stop')

#: Table 6's names of the events (at 2, 5, 10 and 12 s in the paper scenario).
EVENT_TITLES: Final = {'extend_start': 'Beginning of extension',
                       'extend_stop': 'Stopping after extension',
                       'retract_start': 'Beginning of retraction',
                       'retract_stop': 'Stopping after retraction'}

#: When the events happen in the paper scenario (Figure 14), s.
EVENT_TIMES_S: Final = {'extend_start': 2.0, 'extend_stop': 5.0, 'retract_start': 10.0,
                        'retract_stop': 12.0}

#: Seed Table 6: {'no_control' | 'proposed': ((event, P1 overshoot %, settling time s), ...)}.
PAPER_TABLE6: Final = {
    'no_control': (('extend_start', 54.5, 0.34), ('extend_stop', 35.8, 0.73),
                   ('retract_start', 72.0, 0.66), ('retract_stop', 34.0, 0.68)),
    'proposed': (('extend_start', 45.0, 0.23), ('extend_stop', 25.0, 0.51),
                 ('retract_start', 59.0, 0.46), ('retract_stop', 18.0, 0.49)),
}
#: Table 6's rows without control and with the proposed controller.
PAPER_NO_CONTROL: Final = PAPER_TABLE6['no_control']
PAPER_PROPOSED: Final = PAPER_TABLE6['proposed']

#: Seed Table 5, dominant pole pair (real 1/s, imaginary rad/s): -5.36 +- 100i (damping
#: 0.0535) without control, -5.51 +- 101i with the proposed controller.
PAPER_TABLE5: Final = {'no_control': (-5.36, 100.0), 'proposed': (-5.51, 101.0)}
