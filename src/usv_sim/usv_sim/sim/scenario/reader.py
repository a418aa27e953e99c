"""A scenario file read and validated: shipped-name lookup, the YAML reader, path files."""

from dataclasses import replace
import json
import math
import os
from typing import Any, List, Optional, Sequence, Tuple

from usv_guidance.params import GuidanceParams, METHODS
from usv_msgs_py.domain import UsvLimits
from usv_sim.sim.obstacle import BEHAVIORS, ObstacleConfig
from usv_sim.sim.scenario.params_file import apply_params, GROUPS, load_params_file
from usv_sim.sim.scenario.schema import (CurrentVariation, DEFAULT_START_TIME, Family,
                                         FORMATIONS, ObstacleSpec, read_yaml, Region,
                                         Scenario, ScenarioError, TURN_DIRECTIONS, UsvSpec)
from usv_sim.sim.scenario.start_time import parse_start_time
from usv_sim.sim.scenario.typed import GUIDANCE_ALIASES, read_params as _params
from usv_sim.sim.sensing import NavigationConfig, SensingConfig
from usv_sim.sim.vessels.catalog import CATALOG
from usv_sim.sim.vessels.maneuvers import measured_t_r
from usv_sim.sim.vessels.vessel import UNICYCLE
import yaml

SCENARIO_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), 'scenarios')
"""The shipped scenarios (``usv_sim/scenarios/*.yaml``)."""


class _Reader:
    """Typed access to one mapping of the YAML document, with errors that name the key."""

    def __init__(self, path: str, doc: Any, prefix: str, allowed: Sequence[str]) -> None:
        self.path, self.prefix = path, prefix
        if not isinstance(doc, dict):
            raise self.error('', f'expected a mapping, got {type(doc).__name__}')
        unknown = sorted(set(map(str, doc)) - set(allowed))
        if unknown:
            raise self.error(unknown[0], f'unknown key (allowed: {", ".join(allowed)})')
        self.doc = doc

    def key(self, name: str) -> str:
        return f'{self.prefix}.{name}' if self.prefix and name else (self.prefix or name)

    def error(self, name: str, what: str) -> ScenarioError:
        return ScenarioError(f'{self.path}: key {self.key(name)!r}: {what}')

    def has(self, name: str) -> bool:
        return name in self.doc

    def raw(self, name: str, default: Any = None, required: bool = False) -> Any:
        if name not in self.doc:
            if required:
                raise self.error(name, 'missing')
            return default
        return self.doc[name]

    def number(self, name: str, default: Optional[float] = None, lo: float = -math.inf,
               hi: float = math.inf, lo_open: bool = False, required: bool = False) -> float:
        value = self.raw(name, default, required or default is None)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, f'expected a number, got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(name, f'must be finite, got {value}')
        if value < lo or value > hi or (lo_open and value == lo):
            op = '>' if lo_open else '>='
            upper = f' and <= {hi}' if hi < math.inf else ''
            raise self.error(name, f'must be {op} {lo}{upper}, got {value}')
        return value

    def integer(self, name: str, default: Optional[int] = None, lo: int = -2 ** 31,
                required: bool = False) -> int:
        value = self.raw(name, default, required or default is None)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f'expected an integer, got {value!r}')
        if value < lo:
            raise self.error(name, f'must be >= {lo}, got {value}')
        return int(value)

    def string(self, name: str, default: Optional[str] = None,
               choices: Optional[Sequence[str]] = None, required: bool = False) -> str:
        value = self.raw(name, default, required or default is None)
        if not isinstance(value, str):
            raise self.error(name, f'expected a string, got {value!r}')
        if choices is not None and value not in choices:
            raise self.error(name, f'expected one of {", ".join(choices)}, got {value!r}')
        return value

    def point(self, name: str, default: Any = None,
              required: bool = False) -> Tuple[float, float]:
        value = self.raw(name, default, required or default is None)
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float))
                       or not math.isfinite(float(v)) for v in value)):
            raise self.error(name, f'expected [x, y] of two finite numbers, got {value!r}')
        return (float(value[0]), float(value[1]))

    def sub(self, name: str, allowed: Sequence[str]) -> '_Reader':
        return _Reader(self.path, self.raw(name, {}), self.key(name), allowed)


def _t_r(reader: '_Reader', vessel: str) -> float:
    """Read a required ``t_r_s``: a number > 0, or ``measured`` (the vessel's maneuvers)."""
    if reader.raw('t_r_s', required=True) == 'measured':
        if vessel == UNICYCLE:
            raise reader.error('t_r_s', "'measured' needs a vessel model (vessel: otter, ...): "
                               'the unicycle has no maneuvers of its own')
        return measured_t_r(vessel)
    return reader.number('t_r_s', lo=0.0, lo_open=True)


VESSELS = (UNICYCLE,) + tuple(sorted(CATALOG))
_TOP = ('name', 'description', 'map', 'start', 'goal', 'path_file', 'planner', 'method',
        'dt_s', 'duration_s', 'seed', 'team', 'obstacles', 'guidance', 'sensing', 'guard',
        'guard_params', 'start_time', 'params', 'encounter', 'environment', 'navigation',
        'sbmpc_params', 'vo_params', 'colregs_params')
_TEAM = ('n', 'leader', 't_r_s', 'v_max_mps', 'd_ij_m', 'formation', 'usvs', 'hull_radius_m',
         'vessel')
_USV = ('id', 't_r_s', 'v_max_mps', 'offset_m', 'hull_radius_m', 'vessel')
_OBSTACLE = ('id', 'start', 'goal', 'speed_mps', 'max_turn_rate_radps', 'behavior',
             'turn_rad', 'hold_s', 'trigger_range_m', 'region', 'family', 'hull_radius_m',
             'name')
_REGION = ('center', 'semi_axes_m', 'angle_rad')
_FAMILY = ('behaviors', 'trigger_range_m', 'turn_rad', 'turn_direction', 'hold_s',
           'lane_offset_m')


def resolve_scenario(name_or_path: str) -> str:
    """Return the file of a shipped scenario name (``s1_n3``) or of a path as given."""
    if os.path.isfile(name_or_path):
        return name_or_path
    shipped = os.path.join(SCENARIO_DIR, f'{name_or_path}.yaml')
    if os.path.isfile(shipped):
        return shipped
    names = ', '.join(shipped_scenarios())
    raise ScenarioError(f'{name_or_path}: no such scenario file or shipped scenario '
                        f'(shipped: {names})')


def shipped_scenarios() -> List[str]:
    """Return the names of the shipped scenarios."""
    return sorted(f[:-5] for f in os.listdir(SCENARIO_DIR) if f.endswith('.yaml'))


def _resolve_map(path: str, value: str) -> str:
    from usv_planner.maps import MAP_DIR

    here = os.path.join(os.path.dirname(os.path.abspath(path)), value)
    for candidate in (value if os.path.isabs(value) else here, os.path.join(MAP_DIR, value)):
        if os.path.isfile(candidate):
            return candidate
    raise ScenarioError(f"{path}: key 'map': no such map file {value!r} (looked beside the "
                        f'scenario and in {MAP_DIR})')


def _formation(kind: str, n_followers: int, spacing: float) -> List[Tuple[float, float]]:
    """Return (along, across) offsets of the followers from the leader [m]."""
    out = []
    for k in range(1, n_followers + 1):
        if kind == 'column':
            out.append((-spacing * k, 0.0))
        elif kind == 'line':
            rank, side = (k + 1) // 2, 1.0 if k % 2 else -1.0
            out.append((0.0, side * spacing * rank))
        elif k == n_followers and k % 2:
            # An odd last follower closes the wedge on its axis, one rank further astern.
            out.append((-spacing * ((k + 1) // 2) * math.cos(math.radians(30.0)), 0.0))
        else:
            rank, side = (k + 1) // 2, 1.0 if k % 2 else -1.0
            # Equilateral wedge: rank k sits k d_ij astern at +-30 degrees off the axis.
            out.append((-spacing * rank * math.cos(math.radians(30.0)),
                        side * spacing * rank * 0.5))
    return out


def _range(reader: _Reader, name: str, default: Any = None, lo: float = -math.inf,
           required: bool = False) -> Tuple[float, float]:
    """Read ``[lo, hi]`` (lo <= hi, both >= ``lo``)."""
    value = reader.point(name, default, required)
    if value[0] > value[1] or value[0] < lo:
        raise reader.error(name, f'expected [lo, hi] with {lo} <= lo <= hi, got {list(value)}')
    return value


def _family(path: str, reader: _Reader) -> Family:
    f = reader.sub('family', _FAMILY)
    behaviors = f.raw('behaviors', ['erratic'])
    allowed = [b for b in BEHAVIORS if b != 'straight']
    if (not isinstance(behaviors, list) or not behaviors
            or any(b not in allowed for b in behaviors)):
        raise f.error('behaviors', f'expected a non-empty list of {", ".join(allowed)}, '
                      f'got {behaviors!r}')
    return Family(
        behaviors=tuple(behaviors),
        trigger_range_m=_range(f, 'trigger_range_m', required=True, lo=0.0),
        turn_rad=_range(f, 'turn_rad', required=True, lo=0.0),
        turn_direction=f.string('turn_direction', 'either', TURN_DIRECTIONS),
        hold_s=_range(f, 'hold_s', required=True, lo=0.0),
        lane_offset_m=_range(f, 'lane_offset_m', [0.0, 0.0]))


def load_scenario(name_or_path: str) -> Scenario:
    """
    Load and validate a scenario by shipped name or file path.

    :raises ScenarioError: the file is missing or unreadable, or a key is unknown, missing,
        of the wrong type or out of range.
    """
    path = resolve_scenario(name_or_path)
    doc = read_yaml(path)
    top = _Reader(path, doc, '', _TOP)
    guidance = _params(path, top, 'guidance', GuidanceParams, GUIDANCE_ALIASES)
    groups = {attr: _params(path, top, attr, cls) for attr, cls in GROUPS.values()}
    guard = top.raw('guard', False)
    if not isinstance(guard, bool):
        raise top.error('guard', f'expected true or false, got {guard!r}')
    planner = top.sub('planner', ('safety_distance_m', 'max_spacing_m'))
    team = top.sub('team', _TEAM)
    n = team.integer('n', required=True, lo=1)
    leader = team.integer('leader', 1)
    vessel = team.string('vessel', UNICYCLE, VESSELS)
    t_r = _t_r(team, vessel)
    v_max = team.number('v_max_mps', required=True, lo=0.0, lo_open=True)
    d_ij = team.number('d_ij_m', guidance.d_ij_m, lo=0.0, lo_open=True)
    guidance = replace(guidance, d_ij_m=d_ij)
    formation = team.string('formation', 'wedge', FORMATIONS)
    ids = list(range(1, n + 1))
    if leader not in ids:
        raise team.error('leader', f'{leader} is not a team id (ids are 1..{n})')
    followers = [i for i in ids if i != leader]
    offsets = dict(zip(followers, _formation(formation, len(followers), d_ij)))
    offsets[leader] = (0.0, 0.0)
    limits = {i: (t_r, v_max) for i in ids}
    vessels = {i: vessel for i in ids}
    hull = team.number('hull_radius_m', 0.0, lo=0.0)
    hulls = {i: hull for i in ids}
    overrides = team.raw('usvs', [])
    if not isinstance(overrides, list):
        raise team.error('usvs', f'expected a list, got {type(overrides).__name__}')
    for j, item in enumerate(overrides):
        u = _Reader(path, item, f'team.usvs[{j}]', _USV)
        uid = u.integer('id', required=True)
        if uid not in ids:
            raise u.error('id', f'{uid} is not a team id (ids are 1..{n})')
        vessels[uid] = u.string('vessel', vessels[uid], VESSELS)
        if u.has('t_r_s'):
            t_r_uid = _t_r(u, vessels[uid])
        elif team.raw('t_r_s') == 'measured':
            t_r_uid = _t_r(team, vessels[uid])
        else:
            t_r_uid = limits[uid][0]
        limits[uid] = (t_r_uid, u.number('v_max_mps', limits[uid][1], lo=0.0, lo_open=True))
        if u.has('offset_m'):
            offsets[uid] = u.point('offset_m')
        hulls[uid] = u.number('hull_radius_m', hulls[uid], lo=0.0)
    usvs = tuple(UsvSpec(i, UsvLimits(*limits[i]), offsets[i], hulls[i], vessels[i])
                 for i in ids)
    environment = top.sub('environment', ('current', 'wind'))
    current = environment.sub(
        'current', ('speed_mps', 'direction_deg', 'swing_mps', 'veer_deg', 'period_s'))
    c_speed = current.number('speed_mps', 0.0, lo=0.0, hi=20.0)
    c_dir = math.radians(current.number('direction_deg', 0.0, lo=-360.0, hi=360.0))
    variation = CurrentVariation(
        current.number('swing_mps', 0.0, lo=0.0, hi=20.0),
        math.radians(current.number('veer_deg', 0.0, lo=0.0, hi=180.0)),
        current.number('period_s', 600.0, lo=0.0, lo_open=True, hi=1e6), c_dir)
    wind = environment.sub('wind', ('speed_mps', 'direction_deg'))
    w_speed = wind.number('speed_mps', 0.0, lo=0.0, hi=60.0)
    w_from = math.radians(wind.number('direction_deg', 0.0, lo=-360.0, hi=360.0))
    nav = top.sub('navigation', ('position_noise_std_m', 'heading_noise_std_rad',
                                 'correlation_time_s'))

    obstacles = []
    items = top.raw('obstacles', [])
    if not isinstance(items, list):
        raise top.error('obstacles', f'expected a list, got {type(items).__name__}')
    for j, item in enumerate(items):
        o = _Reader(path, item, f'obstacles[{j}]', _OBSTACLE)
        region = None
        if o.has('region'):
            r = o.sub('region', _REGION)
            axes = r.point('semi_axes_m', required=True)
            if min(axes) < 0.0:
                raise r.error('semi_axes_m', f'must be >= 0, got {list(axes)}')
            region = Region(r.point('center', required=True), axes, r.number('angle_rad', 0.0))
        config = ObstacleConfig(
            obstacle_id=o.integer('id', j + 1, lo=0), start=o.point('start', required=True),
            goal=o.point('goal', required=True),
            speed_mps=o.number('speed_mps', 8.0, lo=0.0, lo_open=True),
            max_turn_rate_radps=o.number('max_turn_rate_radps', 1.4, lo=0.0, lo_open=True),
            behavior=o.string('behavior', 'erratic', BEHAVIORS),
            turn_rad=o.number('turn_rad', 0.8, lo=-math.pi, hi=math.pi),
            hold_s=o.number('hold_s', 8.0, lo=0.0),
            trigger_range_m=o.number('trigger_range_m', guidance.fov_radius_m, lo=0.0))
        family = _family(path, o) if o.has('family') else None
        if family is not None and max(family.turn_rad) > math.pi:
            raise ScenarioError(f"{path}: key 'obstacles[{j}].family.turn_rad': must be "
                                f'<= pi, got {list(family.turn_rad)}')
        o.string('name', '')
        obstacles.append(ObstacleSpec(config, region, family,
                                      o.number('hull_radius_m', 0.0, lo=0.0)))
    oids = [o.config.obstacle_id for o in obstacles]
    if len(set(oids)) != len(oids):
        raise top.error('obstacles', f'obstacle ids must be unique, got {oids}')
    sensing = top.sub('sensing', ('noise_std_m', 'drop_probability', 'ais_range_m',
                                  'ais_noise_std_m', 'ais_drop_probability', 'ais_latency_s',
                                  'latency_s', 'radar_range_m'))
    path_file = top.raw('path_file')
    if path_file is not None:
        path_file = top.string('path_file')
        if not os.path.isabs(path_file):
            path_file = os.path.join(os.path.dirname(os.path.abspath(path)), path_file)
        if not os.path.isfile(path_file):
            raise top.error('path_file', f'no such file {path_file}')
    if top.has('map') and top.raw('map') is None and path_file is None:
        raise top.error('path_file', 'open water (map: null) has nothing to plan on: give the '
                        'path as a path_file')
    scenario = Scenario(
        name=top.string('name', os.path.splitext(os.path.basename(path))[0]),
        description=top.string('description', ''),
        map_yaml=_resolve_map(path, top.string('map', required=True))
        if top.raw('map', '') is not None else None,
        start=top.point('start', required=True), goal=top.point('goal', required=True),
        path_file=path_file,
        safety_distance_m=planner.number('safety_distance_m', 72.0, lo=0.0),
        max_spacing_m=planner.number('max_spacing_m', 100.0, lo=0.0),
        method=top.string('method', 'eaw', METHODS),
        dt_s=top.number('dt_s', 0.1, lo=0.0, hi=10.0, lo_open=True),
        duration_s=top.number('duration_s', 600.0, lo=0.0, lo_open=True),
        seed=top.integer('seed', 0, lo=0), leader_id=leader, usvs=usvs,
        start_ns=parse_start_time(top.raw('start_time', DEFAULT_START_TIME),
                                  lambda what: top.error('start_time', what)),
        obstacles=tuple(obstacles), guidance=guidance,
        sensing=SensingConfig(
            noise_std_m=sensing.number('noise_std_m', 0.0, lo=0.0),
            drop_probability=sensing.number('drop_probability', 0.0, lo=0.0, hi=0.999),
            ais_range_m=sensing.number('ais_range_m', 0.0, lo=0.0),
            ais_noise_std_m=sensing.number('ais_noise_std_m', 0.0, lo=0.0),
            ais_drop_probability=sensing.number('ais_drop_probability', 0.0, lo=0.0,
                                                hi=0.999),
            ais_latency_s=sensing.number('ais_latency_s', 0.0, lo=0.0, hi=60.0),
            latency_s=sensing.number('latency_s', 0.0, lo=0.0, hi=60.0),
            radar_range_m=sensing.number('radar_range_m', 0.0, lo=0.0)),
        navigation=NavigationConfig(
            position_noise_std_m=nav.number('position_noise_std_m', 0.0, lo=0.0, hi=1000.0),
            heading_noise_std_rad=nav.number('heading_noise_std_rad', 0.0, lo=0.0, hi=math.pi),
            correlation_time_s=nav.number('correlation_time_s', 0.0, lo=0.0)),
        source=os.path.abspath(path), guard=guard, **groups,
        current_mps=(c_speed * math.sin(c_dir), c_speed * math.cos(c_dir)),
        current_variation=variation if variation.swing_mps or variation.veer_rad else None,
        # The wind blows from w_from (clockwise from north): the air moves the other way.
        wind_mps=(-w_speed * math.sin(w_from), -w_speed * math.cos(w_from)))
    params_file = top.raw('params')
    if params_file is not None:
        params_file = top.string('params')
        if not os.path.isabs(params_file):
            params_file = os.path.join(os.path.dirname(os.path.abspath(path)), params_file)
        scenario = apply_params(scenario, load_params_file(params_file))
    return scenario


def load_path_file(path: str) -> List[Tuple[float, float]]:
    """
    Read waypoints from a JSON or YAML file holding ``waypoints: [[x, y], ...]``.

    :raises ScenarioError: unreadable file or a malformed waypoint list.
    """
    try:
        with open(path, 'r', encoding='utf-8') as f:
            text = f.read()
        doc = json.loads(text) if path.endswith('.json') else yaml.safe_load(text)
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise ScenarioError(f'{path}: not a readable path file ({exc.__class__.__name__})') \
            from None
    pts = doc.get('waypoints') if isinstance(doc, dict) else None
    if not isinstance(pts, list) or len(pts) < 2:
        raise ScenarioError(f"{path}: key 'waypoints': expected a list of >= 2 [x, y]")
    r = _Reader(path, {'waypoints': pts}, '', ('waypoints',))
    out = []
    for i, p in enumerate(pts):
        r.doc = {f'waypoints[{i}]': p}
        out.append(r.point(f'waypoints[{i}]', required=True))
    return out
