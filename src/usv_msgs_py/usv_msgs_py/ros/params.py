"""
Node parameters from typed dataclasses: declared with descriptors and ranges, read once.

Each field of a frozen dataclass becomes a parameter ``<prefix><field>`` with a
``ParameterDescriptor`` (description, numeric range). :func:`read_dataclass` builds the
dataclass and turns a bad value into :class:`ParameterError` naming the parameter; a node
refuses to start on it. :func:`validating_callback` keeps a running node's values valid: a
set-parameter that the dataclass refuses is rejected, and the old value kept.
"""

from dataclasses import fields, replace
from typing import Any, Callable, Dict, Optional, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter


class ParameterError(ValueError):
    """A node parameter with a value the node cannot run with; names the parameter."""


STARTUP_ERRORS = (ParameterError, ParameterException)
"""What a node's constructor raises for a bad parameter: our checks, and rclpy's own (a value
outside its descriptor's range, or of the wrong type); both name the parameter."""


def _descriptor(description: str, value: Any, lo: Optional[float],
                hi: Optional[float]) -> ParameterDescriptor:
    d = ParameterDescriptor(description=description)
    if lo is None or isinstance(value, bool):
        return d
    if isinstance(value, int):
        d.integer_range = [IntegerRange(from_value=int(lo),
                                        to_value=int(hi) if hi is not None else 2 ** 31 - 1,
                                        step=1)]
    elif isinstance(value, float):
        d.floating_point_range = [FloatingPointRange(
            from_value=float(lo), to_value=float(hi) if hi is not None else 1e12, step=0.0)]
    return d


def declare(node: Node, name: str, default: Any, description: str,
            lo: Optional[float] = None, hi: Optional[float] = None) -> Any:
    """
    Declare one parameter with a descriptor (description and range) and return its value.

    rclpy itself refuses an override outside the range, at start-up and at run time; the
    dataclass validation behind :func:`read_dataclass` catches what a closed range cannot say
    (strict bounds, relations between parameters).
    """
    return node.declare_parameter(name, default, _descriptor(description, default, lo,
                                                             hi)).value


def declare_dataclass(node: Node, instance: Any, prefix: str,
                      docs: Dict[str, str], ranges: Dict[str, Sequence[float]]) -> None:
    """Declare a parameter per field of ``instance`` (a dataclass), defaults from it."""
    for f in fields(instance):
        lo, hi = (ranges.get(f.name) or (None, None))
        declare(node, prefix + f.name, getattr(instance, f.name),
                docs.get(f.name, f.name), lo, hi)


def read_dataclass(node: Node, cls: type, prefix: str, **extra: Any) -> Any:
    """
    Build ``cls`` from the node's parameters ``<prefix><field>``.

    :raises ParameterError: the dataclass refused a value; the message names the parameter.
    """
    values = {}
    for f in fields(cls):
        if node.has_parameter(prefix + f.name):
            values[f.name] = node.get_parameter(prefix + f.name).value
    values.update(extra)
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        field = str(exc).split(' ', 1)[0]
        raise ParameterError(f'parameter {prefix + field!r}: {exc}') from None


def validating_callback(get: Callable[[], Any], prefix: str,
                        apply: Callable[[Any], None]) -> Callable[[Sequence[Parameter]],
                                                                  SetParametersResult]:
    """
    Return an on-set-parameters callback that validates through the dataclass.

    :param get: returns the dataclass instance in force.
    :param apply: receives the new instance once the change is accepted.
    """
    def callback(params: Sequence[Parameter]) -> SetParametersResult:
        current = get()
        names = {f.name for f in fields(current)}
        changes = {}
        for p in params:
            if p.name.startswith(prefix) and p.name[len(prefix):] in names:
                changes[p.name[len(prefix):]] = p.value
        if not changes:
            return SetParametersResult(successful=True)
        try:
            new = replace(current, **changes)
        except (TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=f'rejected: {exc}')
        apply(new)
        return SetParametersResult(successful=True)

    return callback


def ivar_docs(cls: type) -> Dict[str, str]:
    """
    Return {field: text} from the ``:ivar field: text`` lines of a class's docstrings.

    The class's and its bases' (a field a subclass inherits is documented by its base).
    """
    out: Dict[str, str] = {}
    for base in reversed(cls.__mro__):
        out.update(_ivar_docs(base.__doc__ or ''))
    return out


def _ivar_docs(doc: str) -> Dict[str, str]:
    """Return {field: text} from the ``:ivar field: text`` lines of one docstring."""
    out: Dict[str, str] = {}
    current = None
    for line in doc.splitlines():
        stripped = line.strip()
        if stripped.startswith(':ivar '):
            name, _, text = stripped[len(':ivar '):].partition(':')
            current = name.strip()
            out[current] = text.strip()
        elif current and stripped and not stripped.startswith(':'):
            out[current] += ' ' + stripped
        else:
            current = None
    return out
