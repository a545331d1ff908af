"""The compiled kernels of plant, estimator and controller, loaded once before nodes start.

Each core runs its per-sample maths as numba kernels cached on disk beside their source
(``cache=True``). The first process after a change compiles them (tens of seconds on a loaded
2-core machine), which inside a node would come between its start and its first answer. A
bringup calls :func:`warm_kernels` before it starts the node processes, so they load the
kernels from the cache; so does the test session (``tests/conftest.py``).
"""

from __future__ import annotations

import time

from boomstab_controller.core import Controller, load_controller_params
from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.plant import Plant

__all__ = ['warm_kernels']

_CLOSED_CENTRE = 0.0  # valve command of the throwaway plant step (fraction of full scale)
_DT_S = 1e-3  # s, one control period of the shipped nodes


def warm_kernels() -> float:
    """Compile (or load from numba's cache) every kernel in this process; returns seconds taken.

    Throwaway cores of the shipped parameter files: one plant step, the estimator's and the
    controller's own ``warm_up``. Nothing of any running node is touched.
    """
    started = time.monotonic()
    Plant(load_plant_params()).advance(_CLOSED_CENTRE, _DT_S)
    Estimator(load_estimator_params()).warm_up()
    Controller(load_controller_params()).warm_up()
    return time.monotonic() - started
