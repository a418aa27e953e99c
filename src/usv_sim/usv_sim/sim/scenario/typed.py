"""A scenario's mapping read into a frozen dataclass by its fields' types (guidance, methods)."""

from dataclasses import fields
from typing import Any, Dict, Optional

from usv_sim.sim.scenario.schema import ScenarioError

GUIDANCE_ALIASES = {'tracker': 'prediction_model'}
"""Other names of guidance keys: ``tracker: cubic | kf | imm`` is ``prediction_model``."""


def read_params(path: str, reader: Any, key: str, cls: type,
                aliases: Optional[Dict[str, str]] = None) -> Any:
    """Read the mapping ``key`` into the frozen dataclass ``cls`` (its fields, typed)."""
    aliases = aliases or {}
    g = reader.sub(key, [f.name for f in fields(cls)] + list(aliases))
    values: Dict[str, Any] = {}
    used: Dict[str, str] = {}
    for alias, name in aliases.items():
        if g.has(alias):
            used[name] = alias
            if g.has(name) and g.raw(name) != g.raw(alias):
                raise g.error(alias, f'{alias} is another name of {name}, which says '
                              f'{g.raw(name)!r}: give one of them')
            values[name] = g.string(alias)
    for f in fields(cls):
        if g.has(f.name):
            if f.type in ('int', int):
                values[f.name] = g.integer(f.name)
            elif f.type in ('str', str):
                values[f.name] = g.string(f.name)
            elif isinstance(f.default, tuple):
                values[f.name] = g.raw(f.name)
                if not isinstance(values[f.name], list) or not all(
                        isinstance(v, (int, float)) and not isinstance(v, bool)
                        for v in values[f.name]):
                    raise g.error(f.name, f'expected a list of numbers, got '
                                  f'{values[f.name]!r}')
            elif f.type in ('bool', bool):
                values[f.name] = g.raw(f.name)
                if not isinstance(values[f.name], bool):
                    raise g.error(f.name, f'expected true or false, got {values[f.name]!r}')
            else:
                values[f.name] = g.number(f.name)
    try:
        return cls(**values)
    except ValueError as exc:
        field = str(exc).split(' ', 1)[0]
        field = used.get(field, field)
        raise ScenarioError(f"{path}: key '{key}.{field}': {exc}") from None
