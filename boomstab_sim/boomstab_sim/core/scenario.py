"""Scenario files: one experiment (the operator's command profile, load, noise, overrides).

A scenario YAML file is a plain mapping::

    name: paper
    duration_s: 15.0
    command: [{t: 0.0, u: 0.0}, {t: 2.0, u: 1.0}, ...]   # u in [-1, 1], held until the next t
    mass_scale: 1.0            # optional, multiplies the equivalent inertia and gravity load
    noise: {pressure_std_pa: 0.0, filter_time_constant_s: 0.0}   # optional
    seed: 0                    # optional, seeds the sensor noise
    plant_overrides: {}        # optional, PlantParams fields replacing the parameter file's
    faults: []                 # optional, injected faults (boomstab_sim.core.faults)
    plant_scales: {}           # optional, PlantParams fields multiplied by a factor (a spread)
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boomstab_middleware.paramfile import ConfigError, dataclass_from_parameters, read_yaml
from boomstab_sim.core.faults import Fault, parse_faults
from boomstab_sim.core.params import NoiseParams, PlantParams, config_path

__all__ = [
    'CommandStep',
    'Scenario',
    'control_times',
    'load_scenario',
    'paper_scenario_path',
    'resolve_scenario_path',
    'scenario_dir',
]

_KEYS = frozenset({'name', 'duration_s', 'command', 'mass_scale', 'noise', 'seed',
                   'plant_overrides', 'faults', 'plant_scales'})


@dataclass(frozen=True, kw_only=True)
class CommandStep:
    """From time ``t`` (s) on, the operator command is ``u`` (fraction of full scale)."""

    t: float
    u: float

    def __post_init__(self) -> None:
        if not math.isfinite(self.t) or self.t < 0:
            raise ValueError('t: must be finite and >= 0')
        if not math.isfinite(self.u) or not -1.0 <= self.u <= 1.0:
            raise ValueError(f'u: must lie in [-1, 1], got {self.u!r}')


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One experiment."""

    name: str
    duration_s: float
    command: tuple[CommandStep, ...]
    mass_scale: float = 1.0
    noise: NoiseParams | None = None
    seed: int = 0
    plant_overrides: dict[str, Any] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()
    source: str | None = None  # file it was loaded from, for error messages
    plant_scales: dict[str, float] = field(default_factory=dict)  # field -> factor (a spread)

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError('name: must not be empty')
        if not math.isfinite(self.duration_s) or self.duration_s <= 0:
            raise ValueError('duration_s: must be finite and > 0')
        if not self.command:
            raise ValueError('command: needs at least one step')
        times = [step.t for step in self.command]
        if any(b <= a for a, b in itertools.pairwise(times)):
            raise ValueError('command: step times must be strictly increasing')
        if not math.isfinite(self.mass_scale) or not 0.1 <= self.mass_scale <= 10.0:
            raise ValueError('mass_scale: must lie in [0.1, 10]')
        if self.seed < 0:
            raise ValueError('seed: must be >= 0')

    def operator_command(self, t: float) -> float:
        """The operator's command at time t (0 before the first step)."""
        value = 0.0
        for step in self.command:
            if step.t <= t + 1e-12:
                value = step.u
            else:
                break
        return value

    def plant_params(self, base: PlantParams) -> PlantParams:
        """``base`` with this scenario's plant scales, then its plant overrides, applied.

        Raises:
            ConfigError: An override or scale names an unknown field or gives a bad value.
        """
        params = _scaled(base, self.plant_scales, source=self.source)
        if not self.plant_overrides:
            return params
        return dataclass_from_parameters(
            PlantParams, self.plant_overrides, path=self.source, base=params)


def _scaled(base: PlantParams, scales: dict[str, float], *, source: str | None) -> PlantParams:
    """``base`` with each named numeric field multiplied by its factor (a plant spread)."""
    if not scales:
        return base
    values: dict[str, Any] = {}
    for name, factor in scales.items():
        value = getattr(base, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(source, f'plant_scales.{name}', 'only numbers can be scaled')
        values[name] = value * factor
    return dataclass_from_parameters(PlantParams, values, path=source, base=base)


def _plant_scales(path: Path, raw: Any) -> dict[str, float]:
    """The ``plant_scales`` mapping: numeric PlantParams fields -> finite factors > 0."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError(path, 'plant_scales', 'expected a mapping of field: factor')
    known = {f.name: f for f in dataclasses.fields(PlantParams)}
    scales: dict[str, float] = {}
    for name, factor in raw.items():
        key = f'plant_scales.{name}'
        if name not in known:
            raise ConfigError(path, key, 'unknown plant parameter')
        value = _number(path, key, factor)
        if value <= 0.0:
            raise ConfigError(path, key, f'must be > 0, got {value!r}')
        scales[str(name)] = value
    return scales


def control_times(duration_s: float, dt: float) -> npt.NDArray[np.float64]:
    """The control instants t_k (s) of a run: ``k * dt`` on a whole-nanosecond grid.

    A ROS stamp carries whole nanoseconds, so the lockstep nodes see t_k = k dt_ns / 1e9;
    the in-process runs use the same instants (``k * dt`` differs by one ulp at some k).
    """
    dt_ns = round(dt * 1e9)
    n_steps = round(duration_s / dt)
    return np.arange(n_steps + 1, dtype=np.int64) * dt_ns / 1e9


def scenario_dir() -> Path:
    """Folder of the shipped scenarios (source tree or install share)."""
    return config_path('scenarios')


def paper_scenario_path() -> Path:
    """The seed's Figure 14 profile, ``config/scenarios/paper.yaml``."""
    return scenario_dir() / 'paper.yaml'


def _number(path: Path, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(path, key, f'expected a number, got {value!r}')
    if not math.isfinite(float(value)):
        raise ConfigError(path, key, f'expected a finite number, got {value!r}')
    return float(value)


def resolve_scenario_path(path: str | Path) -> Path:
    """The file a scenario argument names: as given, or a shipped scenario by its bare name.

    A name without a folder that is not a file here (``paper.yaml``, ``paper``) is looked up
    in :func:`scenario_dir`, with ``.yaml`` added when it has no suffix, so the README's
    ``-p scenario_file:=paper.yaml`` works from any working directory. Anything else is
    returned as given (a missing file is then reported by the reader, with its path).
    """
    given = Path(path)
    if given.exists() or given.parent != Path('.') or not given.name:
        return given
    shipped = scenario_dir() / (given.name if given.suffix else f'{given.name}.yaml')
    return shipped if shipped.is_file() else given


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (a path, or a shipped scenario's bare name).

    Raises:
        ConfigError: Unreadable or malformed file, unknown key, wrong type, value out of range
            (including a command outside [-1, 1]) or a bad plant override.
    """
    path = resolve_scenario_path(path)
    document = read_yaml(path)
    if not isinstance(document, dict):
        raise ConfigError(path, None, 'a scenario must be a mapping')
    for key in document:
        if key not in _KEYS:
            raise ConfigError(path, str(key), f'unknown key (known: {", ".join(sorted(_KEYS))})')
    for key in ('name', 'duration_s', 'command'):
        if key not in document:
            raise ConfigError(path, key, 'missing')
    name = document['name']
    if not isinstance(name, str):
        raise ConfigError(path, 'name', f'expected a string, got {name!r}')
    duration = _number(path, 'duration_s', document['duration_s'])
    raw_command = document['command']
    if not isinstance(raw_command, list):
        raise ConfigError(path, 'command', 'expected a list of {t, u} mappings')
    steps = []
    for index, item in enumerate(raw_command):
        key = f'command[{index}]'
        if not isinstance(item, dict) or set(item) != {'t', 'u'}:
            raise ConfigError(path, key, f'expected a mapping with exactly t and u, got {item!r}')
        try:
            steps.append(CommandStep(t=_number(path, f'{key}.t', item['t']),
                                     u=_number(path, f'{key}.u', item['u'])))
        except ValueError as exc:
            if isinstance(exc, ConfigError):
                raise
            field_name, _, message = str(exc).partition(':')
            raise ConfigError(path, f'{key}.{field_name}', message.strip()) from exc
    mass_scale = _number(path, 'mass_scale', document.get('mass_scale', 1.0))
    seed = document.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(path, 'seed', f'expected an integer, got {seed!r}')
    noise: NoiseParams | None = None
    raw_noise = document.get('noise')
    if raw_noise is not None:
        if not isinstance(raw_noise, dict):
            raise ConfigError(path, 'noise', 'expected a mapping')
        try:
            noise = dataclass_from_parameters(NoiseParams, raw_noise, path=path)
        except ConfigError as exc:
            raise ConfigError(path, f'noise.{exc.key}' if exc.key else 'noise',
                              exc.message) from exc
    overrides = document.get('plant_overrides') or {}
    if not isinstance(overrides, dict):
        raise ConfigError(path, 'plant_overrides', 'expected a mapping')
    try:
        dataclass_from_parameters(PlantParams, overrides, path=path)
    except ConfigError as exc:
        raise ConfigError(path, f'plant_overrides.{exc.key}' if exc.key else 'plant_overrides',
                          exc.message) from exc
    scales = _plant_scales(path, document.get('plant_scales'))
    try:
        faults = parse_faults(document.get('faults'))
    except ValueError as exc:
        key, _, message = str(exc).partition(': ')
        raise ConfigError(path, key, message) from exc
    try:
        return Scenario(name=name, duration_s=duration, command=tuple(steps),
                        mass_scale=mass_scale, noise=noise, seed=seed,
                        plant_overrides=dict(overrides), faults=faults, source=str(path),
                        plant_scales=scales)
    except ValueError as exc:
        field_name, _, message = str(exc).partition(':')
        raise ConfigError(path, field_name.strip(), message.strip()) from exc
