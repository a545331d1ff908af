"""The ranges of a sweep's plant variations, and sample i's variant of a scenario.

A ranges file (``boomstab_lab/config/sweep_ranges.yaml``) is a plain mapping with up to
three sections, each entry ``{min, max, distribution}`` (``uniform`` by default, or
``log_uniform``)::

    mass_scale: {min: 0.5, max: 1.5}                # factor on the scenario's mass_scale
    plant_scales:                                   # factors on PlantParams fields
      friction: {fields: [coulomb_friction_n, static_friction_n], min: 0.5, max: 2.0}
    noise:                                          # NoiseParams fields, absolute (SI)
      pressure_std_pa: {min: 0.0, max: 62500.0}

A variant is built through the scenario's own keys (``mass_scale``, ``plant_scales``,
``noise``, ``seed``), so it is one machine that :class:`~boomstab_sim.core.scenario.Scenario`,
:class:`~boomstab_sim.core.params.PlantParams` and ``NoiseParams`` validate: a value out of
a parameter's range is a :class:`~boomstab_middleware.paramfile.ConfigError` (a
``ValueError``), never clipped. Sample i's values depend on ``(seed, i)`` alone:
``numpy.random.SeedSequence(seed).spawn()[i]`` feeds one generator that draws the entries in
the sorted order of their names, then the transducer-noise seed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from boomstab_middleware.paramfile import ConfigError, read_yaml, shipped_config_path
from boomstab_sim.core.params import NoiseParams, PlantParams
from boomstab_sim.core.scenario import Scenario

__all__ = [
    'DISTRIBUTIONS',
    'ParameterRange',
    'SweepRanges',
    'default_ranges_path',
    'load_sweep_ranges',
    'sample_values',
    'sampler',
    'variant_scenario',
]

DISTRIBUTIONS: Final = ('uniform', 'log_uniform')
_SECTIONS: Final = frozenset({'mass_scale', 'plant_scales', 'noise'})
_ENTRY_KEYS: Final = frozenset({'min', 'max', 'distribution'})
_NOISE_FIELDS: Final = tuple(f.name for f in dataclasses.fields(NoiseParams))
_PLANT_FIELDS: Final = {f.name for f in dataclasses.fields(PlantParams)}
#: Noise seeds are drawn in [0, 2**31): any Plant seed is a non-negative int.
_NOISE_SEED_LIMIT: Final = 2 ** 31


@dataclass(frozen=True, kw_only=True)
class ParameterRange:
    """One sampled value: its name, its range and how it is drawn.

    Attributes:
        name: ``mass_scale``, ``plant_scales.<group>`` or ``noise.<field>``.
        low: Smallest value (inclusive).
        high: Largest value (inclusive), ``>= low``.
        distribution: ``uniform`` or ``log_uniform`` (then ``low > 0``).
        fields: The PlantParams fields a ``plant_scales`` group multiplies (else empty).
    """

    name: str
    low: float
    high: float
    distribution: str = 'uniform'
    fields: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for label, value in (('min', self.low), ('max', self.high)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f'{self.name}.{label}: must be a finite number, got {value!r}')
        if self.high < self.low:
            raise ValueError(f'{self.name}: max {self.high!r} is below min {self.low!r}')
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(f'{self.name}.distribution: must be one of '
                             f'{", ".join(DISTRIBUTIONS)}, got {self.distribution!r}')
        if self.distribution == 'log_uniform' and self.low <= 0.0:
            raise ValueError(f'{self.name}: log_uniform needs min > 0, got {self.low!r}')

    def draw(self, rng: np.random.Generator) -> float:
        """One value from ``rng`` (consumes exactly one uniform draw)."""
        unit = float(rng.random())
        if self.distribution == 'log_uniform':
            lo, hi = math.log(self.low), math.log(self.high)
            return min(max(math.exp(lo + unit * (hi - lo)), self.low), self.high)
        return self.low + unit * (self.high - self.low)


@dataclass(frozen=True, kw_only=True)
class SweepRanges:
    """Every range of a sweep, sorted by name (the order sample values are drawn in)."""

    ranges: tuple[ParameterRange, ...]
    source: str | None = None

    def __post_init__(self) -> None:
        names = [r.name for r in self.ranges]
        if names != sorted(names) or len(set(names)) != len(names):
            raise ValueError('ranges: names must be unique and sorted')

    @property
    def names(self) -> tuple[str, ...]:
        """The names of the sampled values, in draw order."""
        return tuple(r.name for r in self.ranges)


def default_ranges_path() -> Path:
    """The shipped ``boomstab_lab/config/sweep_ranges.yaml``."""
    return shipped_config_path('boomstab_lab', 'sweep_ranges.yaml',
                               source_package_dir=Path(__file__).resolve().parents[1])


def _entry(path: Path, name: str, raw: Any, *, extra: frozenset[str] = frozenset()
           ) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise ConfigError(path, name, 'expected a mapping with min and max')
    for key in raw:
        if key not in _ENTRY_KEYS | extra:
            raise ConfigError(path, f'{name}.{key}', 'unknown key (known: '
                              f'{", ".join(sorted(_ENTRY_KEYS | extra))})')
    for key in ('min', 'max'):
        if key not in raw:
            raise ConfigError(path, f'{name}.{key}', 'missing')
    return raw


def _range(path: Path, name: str, raw: Mapping[str, Any], fields: tuple[str, ...] = ()
           ) -> ParameterRange:
    try:
        return ParameterRange(name=name, low=raw['min'], high=raw['max'],
                              distribution=raw.get('distribution', 'uniform'), fields=fields)
    except ValueError as exc:
        key, _, message = str(exc).partition(': ')
        raise ConfigError(path, key, message) from exc


def _plant_group(path: Path, group: str, raw: Any) -> ParameterRange:
    name = f'plant_scales.{group}'
    entry = _entry(path, name, raw, extra=frozenset({'fields'}))
    fields = entry.get('fields')
    if not isinstance(fields, list) or not fields or not all(isinstance(f, str) for f in fields):
        raise ConfigError(path, f'{name}.fields', 'expected a non-empty list of PlantParams '
                          'field names')
    for item in fields:
        if item not in _PLANT_FIELDS:
            raise ConfigError(path, f'{name}.fields', f'unknown plant parameter {item!r}')
    if len(set(fields)) != len(fields):
        raise ConfigError(path, f'{name}.fields', 'a field is listed twice')
    scale = _range(path, name, entry, tuple(fields))
    if scale.low <= 0.0:
        raise ConfigError(path, f'{name}.min', f'a scale factor must be > 0, got {scale.low!r}')
    return scale


def _parse(path: Path, document: Any) -> SweepRanges:
    if not isinstance(document, dict):
        raise ConfigError(path, None, 'a ranges file must be a mapping')
    for key in document:
        if key not in _SECTIONS:
            raise ConfigError(path, str(key), 'unknown key (known: '
                              f'{", ".join(sorted(_SECTIONS))})')
    found: list[ParameterRange] = []
    if document.get('mass_scale') is not None:
        found.append(_range(path, 'mass_scale', _entry(path, 'mass_scale',
                                                       document['mass_scale'])))
    groups = document.get('plant_scales') or {}
    if not isinstance(groups, dict):
        raise ConfigError(path, 'plant_scales', 'expected a mapping of group: {fields, min, '
                          'max}')
    seen: dict[str, str] = {}
    for group, raw in groups.items():
        scale = _plant_group(path, str(group), raw)
        for item in scale.fields:
            if item in seen:
                raise ConfigError(path, f'{scale.name}.fields', f'{item!r} is already '
                                  f'scaled by {seen[item]}')
            seen[item] = scale.name
        found.append(scale)
    noise = document.get('noise') or {}
    if not isinstance(noise, dict):
        raise ConfigError(path, 'noise', 'expected a mapping of NoiseParams field: {min, max}')
    for item, raw in noise.items():
        if item not in _NOISE_FIELDS:
            raise ConfigError(path, f'noise.{item}', 'unknown noise parameter (known: '
                              f'{", ".join(_NOISE_FIELDS)})')
        found.append(_range(path, f'noise.{item}', _entry(path, f'noise.{item}', raw)))
    if not found:
        raise ConfigError(path, None, 'no ranges: give mass_scale, plant_scales or noise')
    return SweepRanges(ranges=tuple(sorted(found, key=lambda r: r.name)), source=str(path))


def load_sweep_ranges(path: str | Path | None = None, *,
                      scenario: Scenario | None = None,
                      plant_params: PlantParams | None = None) -> SweepRanges:
    """Read and validate a ranges file (the shipped one when None).

    With ``scenario`` and ``plant_params`` every range's two ends are also tried on that
    machine (each alone, the others nominal), so an end outside a parameter's valid range is
    reported here, naming the file and the entry.

    Raises:
        ConfigError: Unreadable or malformed file, unknown key, bad range, or an end that
            makes an invalid machine.
    """
    file_path = Path(path) if path is not None else default_ranges_path()
    ranges = _parse(file_path, read_yaml(file_path))
    if scenario is not None and plant_params is not None:
        for item in ranges.ranges:
            for label, value in (('min', item.low), ('max', item.high)):
                values = {r.name: _nominal(r) for r in ranges.ranges}
                values[item.name] = value
                try:
                    variant_scenario(scenario, ranges, values, noise_seed=0).plant_params(
                        plant_params)
                except ValueError as exc:
                    raise ConfigError(file_path, f'{item.name}.{label}',
                                      f'{value!r} makes an invalid machine: {exc}') from exc
    return ranges


def _nominal(item: ParameterRange) -> float:
    """The value that leaves the scenario as it is (1 for a factor; the lower end for noise)."""
    if item.name.startswith('noise.'):
        return item.low
    return 1.0


def sampler(seed: int, index: int) -> np.random.Generator:
    """Sample ``index``'s generator: ``SeedSequence(seed).spawn()[index]``, made directly.

    Raises:
        ValueError: Negative seed or index.
    """
    if seed < 0 or index < 0:
        raise ValueError(f'seed and sample index must be >= 0, got {seed}, {index}')
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def sample_values(ranges: SweepRanges, seed: int, index: int) -> tuple[dict[str, float], int]:
    """Sample ``index``'s values (by range name) and its transducer-noise seed."""
    rng = sampler(seed, index)
    values = {item.name: item.draw(rng) for item in ranges.ranges}
    noise_seed = int(rng.integers(0, _NOISE_SEED_LIMIT))
    return values, noise_seed


def variant_scenario(base: Scenario, ranges: SweepRanges, values: Mapping[str, float], *,
                     noise_seed: int, index: int | None = None) -> Scenario:
    """``base`` with the sampled values applied through its own keys.

    ``mass_scale`` multiplies the scenario's, each ``plant_scales`` group multiplies its fields'
    scenario factors (1 when absent), ``noise.*`` replace the scenario's transducer values, and
    the noise seed replaces its seed. The name gains ``#index``.

    Raises:
        ValueError: A value makes an invalid scenario, or a scaled field is also one of the
            scenario's ``plant_overrides`` (the override would silently undo the scale).
    """
    mass_scale = base.mass_scale
    scales = dict(base.plant_scales)
    noise = dataclasses.asdict(base.noise) if base.noise is not None else None
    for item in ranges.ranges:
        value = values[item.name]
        if item.name == 'mass_scale':
            mass_scale = base.mass_scale * value
        elif item.fields:
            for name in item.fields:
                if name in base.plant_overrides:
                    raise ValueError(f'{item.name}: {name} is set by the scenario\'s '
                                     'plant_overrides, so a scale would have no effect')
                scales[name] = scales.get(name, 1.0) * value
        else:
            if noise is None:
                noise = dataclasses.asdict(NoiseParams())
            noise[item.name.removeprefix('noise.')] = value
    name = base.name if index is None else f'{base.name}#{index}'
    return dataclasses.replace(
        base, name=name, mass_scale=mass_scale, plant_scales=scales, seed=noise_seed,
        noise=NoiseParams(**noise) if noise is not None else None)
