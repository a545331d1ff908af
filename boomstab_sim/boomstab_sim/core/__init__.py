"""Plant core: parameters, right-hand side, integrator, plant, sensors, scenarios, metrics.

The names of docs/interfaces.md are re-exported here; each lives in its own module.
"""

from __future__ import annotations

from boomstab_sim.core.metrics import CommandEvent, EventMetric, command_events, event_metrics
from boomstab_sim.core.model import plant_rhs
from boomstab_sim.core.params import (
    NoiseParams,
    PlantParams,
    load_plant_params,
    pack_params,
)
from boomstab_sim.core.plant import Plant, PlantSample, initial_state
from boomstab_sim.core.scenario import CommandStep, Scenario, load_scenario, paper_scenario_path

__all__ = [
    'CommandEvent',
    'CommandStep',
    'EventMetric',
    'NoiseParams',
    'Plant',
    'PlantParams',
    'PlantSample',
    'Scenario',
    'command_events',
    'event_metrics',
    'initial_state',
    'load_plant_params',
    'load_scenario',
    'pack_params',
    'paper_scenario_path',
    'plant_rhs',
]
