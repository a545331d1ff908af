"""The controller's command headroom on a valve sized up to match (one rule for every runner).

With ``command_headroom`` h < 1 the operator's 100 % is h of the valve's opening, and the valve
is sized up by 1/h so that the uncontrolled flow is the calibrated machine's (docs/tuning.md):
the plant's valve flow becomes ``Q / h`` and the estimator is told the same valve and that one
operator fraction is h of the valve (so ``x_ideal``, seed Eq. 35, still asks for the unchanged
flow). ``boomstab sim`` and ``boomstab bringup`` apply it from the shipped controller file, so
their ``off`` run is the calibrated conventional machine, as in ``boomstab compare``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from boomstab_estimator.core import EstimatorParams
from boomstab_sim.core.params import PlantParams

__all__ = ['estimator_for_shipped_headroom', 'sized_for_headroom']


def sized_for_headroom(
    headroom: float, *, plant: PlantParams, estimator: EstimatorParams,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Plant and estimator parameter changes for ``headroom`` (empty at 1.0).

    Args:
        headroom: The controller's ``command_headroom``, in (0, 1].
        plant: The plant parameters the run would use on the unsized valve.
        estimator: The estimator parameters for the unsized valve (``operator_to_valve_gain``
            1.0).

    Raises:
        ValueError: ``headroom`` outside (0, 1], or an estimator already set up for a headroom.
    """
    if not 0.0 < headroom <= 1.0:
        raise ValueError(f'command_headroom: must be in (0, 1], got {headroom}')
    if headroom == 1.0:
        return {}, {}
    if estimator.operator_to_valve_gain != 1.0:
        raise ValueError('operator_to_valve_gain: the estimator file is already set up for a '
                         f'headroom ({estimator.operator_to_valve_gain}); give the unsized one')
    plant_changes = {'valve_max_flow_m3s': plant.valve_max_flow_m3s / headroom}
    estimator_changes = {'valve_max_flow_m3s': estimator.valve_max_flow_m3s / headroom,
                         'operator_to_valve_gain': headroom}
    return plant_changes, estimator_changes


def estimator_for_shipped_headroom(estimator: EstimatorParams) -> EstimatorParams:
    """``estimator`` told the shipped controller's headroom and valve, as the bringup runs it.

    An estimator file that already sets ``operator_to_valve_gain`` is taken as it is.
    """
    if estimator.operator_to_valve_gain != 1.0:
        return estimator
    from boomstab_controller.core import load_controller_params  # noqa: PLC0415
    from boomstab_sim.core.params import load_plant_params  # noqa: PLC0415

    _, changes = sized_for_headroom(load_controller_params().command_headroom,
                                    plant=load_plant_params(), estimator=estimator)
    return dataclasses.replace(estimator, **changes)
