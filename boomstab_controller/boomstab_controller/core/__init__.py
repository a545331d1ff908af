"""Controller core: the seed's Section 5 fuzzy gain-scheduled PD (numpy only, no ROS).

Modules, one job each: :mod:`.rules` (Tables 3-4 as data), :mod:`.membership` (Figures 8-10),
:mod:`.inference` (rule-base evaluation), :mod:`.pd` (the PD law and valve command),
:mod:`.params` (``ControllerParams``), :mod:`.controller` (``Controller`` with its fallback).
"""

from __future__ import annotations

from .controller import (
    FALLBACK_REASONS,
    Controller,
    ControllerDiagnostics,
    ControllerInput,
    ControllerOutput,
    EstimateLike,
)
from .inference import FuzzyGainScheduler, denormalise_gain, normalised_gains_reference
from .params import (
    CONTROLLER_MODES,
    ControllerParams,
    default_params_path,
    load_controller_params,
)
from .rules import KD_TABLE, KP_TABLE, PAPER_RULE_BASE, RuleBase

__all__ = [
    'CONTROLLER_MODES',
    'FALLBACK_REASONS',
    'KD_TABLE',
    'KP_TABLE',
    'PAPER_RULE_BASE',
    'Controller',
    'ControllerDiagnostics',
    'ControllerInput',
    'ControllerOutput',
    'ControllerParams',
    'EstimateLike',
    'FuzzyGainScheduler',
    'RuleBase',
    'default_params_path',
    'denormalise_gain',
    'load_controller_params',
    'normalised_gains_reference',
]
