"""
Parameter files: a ROS 2 parameter file (node key ``/**``) of guidance and method overrides.

The format and what it changes are described in :mod:`usv_sim.sim.scenario.schema`.
"""

from dataclasses import fields, replace
import os
from typing import Any, Dict

from usv_guidance.guard import GuardParams
from usv_guidance.methods.sbmpc import SbmpcParams
from usv_guidance.methods.vo import VoParams
from usv_guidance.params import GuidanceParams
from usv_guidance.rules.mode import ModeParams
from usv_sim.sim.scenario.schema import read_yaml, Scenario, ScenarioError
import yaml


PARAMS_NODE_KEY = '/**'
"""A parameter file's node key: every node reads it (rcl's wildcard)."""
GROUPS = {'guard': ('guard_params', GuardParams), 'sbmpc': ('sbmpc_params', SbmpcParams),
          'vo': ('vo_params', VoParams), 'colregs': ('colregs_params', ModeParams)}
"""The tunables set as ``<group>.<field>`` (parameter files, node parameters): the group's
scenario key and attribute, and its dataclass."""


def _split(overrides: Dict[str, Any]) -> Dict[str, Dict[str, Any]]:
    """Return ``overrides`` by group ('' for GuidanceParams), prefixes dropped."""
    out: Dict[str, Dict[str, Any]] = {'': {}, **{g: {} for g in GROUPS}}
    for key, value in overrides.items():
        group, _, name = key.partition('.')
        if name and group in GROUPS:
            out[group][name] = value
        else:
            out[''][key] = value
    return out


def params_fields() -> Dict[str, type]:
    """Return every key a parameter file may set and its type (``<group>.<field>``: GROUPS)."""
    def typed(f: Any) -> type:
        if isinstance(f.default, tuple):
            return tuple
        return {'int': int, 'str': str, 'float': float, 'bool': bool}.get(f.type, f.type)

    out = {f.name: typed(f) for f in fields(GuidanceParams)}
    for group, (_, cls) in GROUPS.items():
        out.update({f'{group}.{f.name}': typed(f) for f in fields(cls)})
    return out


def check_params(overrides: Dict[str, Any], where: str) -> Dict[str, Any]:
    """
    Return ``overrides`` typed (ints as int, numbers as float), or raise naming the key.

    :param where: the file (or option) the values come from, for the message.
    :raises ScenarioError: an unknown key, a value of the wrong type or out of range.
    """
    known = params_fields()
    out: Dict[str, Any] = {}
    for key, value in overrides.items():
        if key not in known:
            raise ScenarioError(f"{where}: key '{key}': not a guidance parameter (any field "
                                'of GuidanceParams, guard.<field of GuardParams>, '
                                'sbmpc.<field of SbmpcParams>, vo.<field of VoParams> or '
                                'colregs.<field of ModeParams>)')
        kind = known[key]
        if kind in (str, bool):
            ok = isinstance(value, kind)
        elif kind is tuple:
            ok = isinstance(value, (list, tuple)) and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        elif kind is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not ok:
            raise ScenarioError(f"{where}: key '{key}': expected {kind.__name__}, got "
                                f'{value!r}')
        out[key] = float(value) if kind is float else (
            [float(v) for v in value] if kind is tuple else value)
    for group, values in _split(out).items():
        try:
            (GROUPS[group][1] if group else GuidanceParams)(**values)
        except ValueError as exc:
            name = str(exc).split(' ', 1)[0]
            raise ScenarioError(f"{where}: key '{group + '.' if group else ''}{name}': "
                                f'{exc}') from None
    return out


def load_params_file(path: str) -> Dict[str, Any]:
    """
    Read a parameter file (ROS 2 format, node key ``/**``): {key: value}, checked.

    :raises ScenarioError: naming the file and the key.
    """
    doc = read_yaml(path)
    if not isinstance(doc, dict) or set(doc) != {PARAMS_NODE_KEY} \
            or not isinstance(doc[PARAMS_NODE_KEY], dict) \
            or set(doc[PARAMS_NODE_KEY]) != {'ros__parameters'} \
            or not isinstance(doc[PARAMS_NODE_KEY]['ros__parameters'], dict):
        raise ScenarioError(f"{path}: key '{PARAMS_NODE_KEY}': expected a ROS 2 parameter "
                            f"file with the one mapping '{PARAMS_NODE_KEY}: ros__parameters: "
                            "{...}'")
    return check_params(doc[PARAMS_NODE_KEY]['ros__parameters'], path)


def write_params_file(path: str, overrides: Dict[str, Any], comment: str = '') -> None:
    """Write ``overrides`` as a parameter file (``comment`` lines first, as YAML comments)."""
    body = yaml.safe_dump({PARAMS_NODE_KEY: {'ros__parameters': dict(overrides)}},
                          sort_keys=False)
    head = ''.join(f'# {line}\n' if line else '#\n' for line in comment.splitlines())
    tmp = path + '.part'
    with open(tmp, 'w', encoding='utf-8') as f:
        f.write(head + body)
    os.replace(tmp, path)


def apply_params(scenario: Scenario, overrides: Dict[str, Any]) -> Scenario:
    """Return ``scenario`` with checked parameter overrides applied to guidance and groups."""
    by = _split(overrides)
    try:
        return replace(scenario, guidance=replace(scenario.guidance, **by['']), **{
            attr: replace(getattr(scenario, attr), **by[group])
            for group, (attr, _) in GROUPS.items()})
    except ValueError as exc:
        raise ScenarioError(f'{scenario.source}: with the parameter file: {exc}') from None
