"""The standard methods' tunables checked: finite numbers, their ranges, tuples of numbers."""

from dataclasses import fields
import math
from typing import Any, Iterable, Tuple


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ValueError(f'{name} must be a finite number, got {value!r}')
    return float(value)


def check(params: Any, positive: Iterable[str] = (),
          shares: Iterable[str] = (), angles_deg: Iterable[str] = ()) -> None:
    """
    Check a frozen dataclass of tunables in place; raise ValueError naming the field.

    Every field is a finite number >= 0, stored as a float, or a non-empty sequence of finite
    numbers, stored as a tuple of floats (a ROS node hands a double array over as a list or
    an array). Fields in ``positive`` must be > 0; the numbers of a tuple in ``shares`` lie
    in [0, 1]; those of a tuple in ``angles_deg`` in [-180, 180].
    """
    positive, shares, angles_deg = set(positive), set(shares), set(angles_deg)
    for f in fields(params):
        value = getattr(params, f.name)
        if isinstance(f.default, tuple):
            if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') \
                    or len(value) == 0:
                raise ValueError(f'{f.name} must be a non-empty list of numbers, got '
                                 f'{value!r}')
            items: Tuple[float, ...] = tuple(_number(f.name, v) for v in value)
            lo, hi = (0.0, 1.0) if f.name in shares else (
                (-180.0, 180.0) if f.name in angles_deg else (0.0, math.inf))
            if any(not lo <= v <= hi for v in items):
                raise ValueError(f'{f.name} must hold numbers in [{lo:g}, {hi:g}], got '
                                 f'{list(items)}')
            object.__setattr__(params, f.name, items)
            continue
        number = _number(f.name, value)
        if number < 0.0 or (f.name in positive and number == 0.0):
            raise ValueError(f"{f.name} must be {'> 0' if f.name in positive else '>= 0'}, "
                             f'got {value!r}')
        object.__setattr__(params, f.name, number)
