"""Declared node parameters for the DDS backend, with rclpy's typing rules.

As in rclpy (static typing, the default): a parameter's type is the type of its default; an
override of another type is an error (an integer ``1`` for a double parameter too: write
``1.0``); overrides for parameters the node never declares are ignored; reading an
undeclared parameter is an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from boomstab_middleware.args import ParameterOverride

__all__ = ['Parameter', 'ParameterError', 'ParameterStore', 'parameter_type_name']


class ParameterError(ValueError):
    """A parameter declared twice, read undeclared, or given a value of the wrong type."""


@dataclass(frozen=True)
class Parameter:
    """A parameter value as ``get_parameter`` returns it (``.value`` like rclpy's)."""

    name: str
    value: Any
    description: str = ''


def parameter_type_name(value: Any) -> str:
    """ROS parameter type name of a Python value.

    Raises:
        ParameterError: Not a type a ROS parameter can hold.
    """
    scalar = {bool: 'bool', int: 'integer', float: 'double', str: 'string', bytes: 'byte_array'}
    if type(value) in scalar:
        return scalar[type(value)]
    if isinstance(value, (list, tuple)):
        kinds = {type(item) for item in value}
        if len(kinds) == 1 and next(iter(kinds)) in (bool, int, float, str):
            return scalar[next(iter(kinds))] + '_array'
        if not value:
            raise ParameterError('an empty list has no parameter type; give a typed default')
        raise ParameterError(f'list {value!r} mixes types or holds unsupported ones')
    raise ParameterError(f'value {value!r} of type {type(value).__name__} is not a parameter type')


class ParameterStore:
    """The parameters of one node.

    Args:
        node_name: For error messages.
        overrides: Values from parameter files and ``-p`` (see ``RosArgs.parameters_for``).
    """

    def __init__(self, node_name: str, overrides: dict[str, ParameterOverride]) -> None:
        self._node_name = node_name
        self._overrides = dict(overrides)
        self._parameters: dict[str, Parameter] = {}

    def declare(self, name: str, default: Any, description: str = '') -> Parameter:
        """Declare a parameter; an override (file or ``-p``) replaces the default.

        Raises:
            ParameterError: Already declared, unsupported default, or override of another type.
        """
        if name in self._parameters:
            raise ParameterError(f"{self._node_name}: parameter '{name}' is already declared")
        try:
            expected = parameter_type_name(default)
        except ParameterError as exc:
            raise ParameterError(f"{self._node_name}: parameter '{name}': {exc}") from exc
        value = default
        override = self._overrides.get(name)
        if override is not None:
            try:
                given = parameter_type_name(override.value)
            except ParameterError as exc:
                raise ParameterError(
                    f"{self._node_name}: parameter '{name}' from {override.source}: {exc}"
                ) from exc
            if given != expected:
                hint = " (write it with a decimal point, e.g. 1.0)" if (
                    expected.startswith('double') and given.startswith('integer')) else ''
                raise ParameterError(
                    f"{self._node_name}: parameter '{name}' from {override.source}: expected "
                    f'{expected}, got {given} {override.value!r}{hint}')
            value = list(override.value) if isinstance(override.value, tuple) else override.value
        parameter = Parameter(name, value, description)
        self._parameters[name] = parameter
        return parameter

    def get(self, name: str) -> Parameter:
        """Return a declared parameter.

        Raises:
            ParameterError: Not declared.
        """
        try:
            return self._parameters[name]
        except KeyError:
            raise ParameterError(
                f"{self._node_name}: parameter '{name}' is not declared") from None

    def has(self, name: str) -> bool:
        """Whether ``name`` is declared."""
        return name in self._parameters

    def names(self) -> list[str]:
        """Declared parameter names, sorted."""
        return sorted(self._parameters)
