"""
Node parameters as data.

One table per node, from which the node declares its parameters (with descriptions, ranges and
read-only flags) and docs/parameters.md is generated, so that the two cannot drift apart.

Every parameter is read once at start-up (no node has a parameter callback), so every
one is declared read-only: ``ros2 param set`` on a running node is refused instead of
being silently ignored. A value outside its range, or of the wrong type, stops the node
at start-up with the parameter named (``ValueError``: exit code 2 from the node runner).
The table is plain data; only :func:`declare_parameters` needs rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class Param:
    name: str
    default: object
    description: str
    minimum: float | None = None  # inclusive; numbers only
    maximum: float | None = None  # inclusive; numbers only
    choices: tuple[str, ...] = ()  # allowed values of a string parameter

    def range_text(self) -> str:
        if self.choices:
            return ', '.join(self.choices)
        if self.minimum is None and self.maximum is None:
            return ''
        low = '-inf' if self.minimum is None else _number(self.minimum)
        high = 'inf' if self.maximum is None else _number(self.maximum)
        return f'[{low}, {high}]'

    def problem(self, value) -> str:
        """Why ``value`` is not allowed ('' if it is)."""
        if self.choices and value not in self.choices:
            return f'{self.name} must be one of {", ".join(self.choices)}, got {value!r}'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value):
                return f'{self.name} must be finite, got {value}'
            if self.minimum is not None and value < self.minimum:
                return f'{self.name} must be >= {_number(self.minimum)}, got {value}'
            if self.maximum is not None and value > self.maximum:
                return f'{self.name} must be <= {_number(self.maximum)}, got {value}'
        return ''


def _number(value) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def descriptor(spec: Param):
    """Return the rcl_interfaces/ParameterDescriptor of ``spec``: description, range, read-only."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    text = spec.description + (f' (one of: {", ".join(spec.choices)})' if spec.choices else '')
    d = ParameterDescriptor(description=text, read_only=True)
    if spec.minimum is not None or spec.maximum is not None:
        if isinstance(spec.default, bool):
            pass
        elif isinstance(spec.default, int):
            d.integer_range = [
                IntegerRange(
                    from_value=int(spec.minimum if spec.minimum is not None else -(2**62)),
                    to_value=int(spec.maximum if spec.maximum is not None else 2**62),
                    step=0,
                )
            ]
        elif isinstance(spec.default, float):
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(spec.minimum if spec.minimum is not None else -math.inf),
                    to_value=float(spec.maximum if spec.maximum is not None else math.inf),
                    step=0.0,
                )
            ]
    return d


def declare_parameters(node, specs: tuple[Param, ...]) -> dict:
    """
    Declare every parameter of ``specs`` on ``node``; their values by name.

    A value out of range, or of another type than the default's, raises ValueError naming it.
    """
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

    values = {}
    for spec in specs:
        try:
            value = node.declare_parameter(spec.name, spec.default, descriptor(spec)).value
        except InvalidParameterValueException as exc:
            raise ValueError(
                f'{spec.name} is outside its range {spec.range_text()}: {exc}'
            ) from None
        except InvalidParameterTypeException as exc:
            raise ValueError(f'parameter {spec.name} has the wrong type: {exc}') from None
        problem = spec.problem(value)
        if problem:
            raise ValueError(problem)
        values[spec.name] = value
    return values
