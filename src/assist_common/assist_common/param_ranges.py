"""Node-level ROS parameters declared once, with their range, refused cleanly.

``declare(node, name, default, lo, hi, description)`` declares a typed, read-only
parameter with its range in the descriptor (``ros2 param describe`` shows it) and returns
its value. A value of the wrong type, non-finite or out of range raises
:class:`ParameterRefused`, whose text is one line naming the node, the key and the allowed
range; :func:`assist_common.node_main.spin_node` turns it into exit code 2.
"""
from __future__ import annotations

import math
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


class ParameterRefused(SystemExit):
    """A parameter out of its type or range (exit code 2, the text names the key)."""

    def __init__(self, text: str):
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return self.text


def descriptor(default: Any, lo=None, hi=None, description: str = '', read_only: bool = True
               ) -> ParameterDescriptor:
    d = ParameterDescriptor(description=description, read_only=read_only)
    if isinstance(default, float) and (lo is not None or hi is not None):
        d.floating_point_range = [FloatingPointRange(
            from_value=float(-1e300 if lo is None else lo), to_value=float(1e300 if hi is None else hi), step=0.0)]
    elif isinstance(default, int) and not isinstance(default, bool) and (lo is not None or hi is not None):
        d.integer_range = [IntegerRange(from_value=int(-2**62 if lo is None else lo),
                                        to_value=int(2**62 if hi is None else hi), step=0)]
    return d


def _range_text(lo, hi) -> str:
    return f'[{"-inf" if lo is None else lo}, {"inf" if hi is None else hi}]'


def declare(node, name: str, default: Any, lo=None, hi=None, description: str = '',
            read_only: bool = True) -> Any:
    """Declare ``name`` (type of ``default``, range [lo, hi]) and return its value."""
    from rclpy.exceptions import ParameterException
    overrides = getattr(node, '_parameter_overrides', {})
    override = overrides.get(name)
    given = override.value if override is not None else default
    if isinstance(default, float) and isinstance(given, int) and not isinstance(given, bool):
        from rclpy.parameter import Parameter   # `rate_hz:=100` means 100.0, as YAML users expect
        overrides[name] = Parameter(name, value=float(given))
    expected = type(default).__name__
    try:
        value = node.declare_parameter(name, default, descriptor(default, lo, hi, description, read_only)).value
    except (ParameterException, TypeError, ValueError) as exc:
        kind = 'type' if 'type' in type(exc).__name__.lower() else 'range'
        raise ParameterRefused(
            f'[{node.get_name()}] parameter {name}: {given!r} refused ({kind}); expected {expected} in '
            f'{_range_text(lo, hi)}') from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ParameterRefused(f'[{node.get_name()}] parameter {name}: {value!r} is not finite; '
                               f'expected {expected} in {_range_text(lo, hi)}')
    return value
