"""A situation as a scenario: the team from the own ship, obstacles from the target ships."""

from dataclasses import dataclass
import datetime
import json
import math
import os
from typing import Any, Dict, List, Tuple

from usv_guidance.params import GuidanceParams
from usv_sim.lab.encounters.importer import cpa, Situation
from usv_sim.lab.encounters.scaling import encounter_guidance
from usv_sim.sim.scenario import DEFAULT_START_TIME, format_start_time, parse_start_time
import yaml


@dataclass(frozen=True)
class TeamOptions:
    """
    How a situation becomes a scenario.

    :ivar n: USVs in the team (the leader sails the own ship's route, followers in a wedge).
    :ivar t_r_s: their maneuvering response time [s] (the paper's S1: 6 s).
    :ivar usv_length_m: hull length, :ivar usv_width_m: hull width of each USV [m].
    :ivar lead_s: the run starts this long before the earliest planned CPA [s].
    :ivar tail_s: and the route ends this long after the latest [s].
    :ivar dt_s: the time step [s].
    :ivar behavior: the target ships' behaviour: ``straight`` (trafficgen's meaning) or one
        of the erratic family of :mod:`usv_sim.sim.obstacle` (``erratic``, ``swerve``,
        ``zigzag``), triggered when a USV comes within the field of view d, with the
        obstacle defaults' turn and hold and a ship's turn-rate limit, ``SHIP_TURN_RATE``.
    :ivar ais_range_m: the team's AIS receivers report every target within this range [m]
        (``sensing.ais_range_m``; 3 nautical miles, a ship's AIS at sea; 0: only the radar-
        like detection within d, as in the harbor scenarios).
    """

    n: int = 3
    t_r_s: float = 6.0
    usv_length_m: float = 5.0
    usv_width_m: float = 2.0
    lead_s: float = 180.0
    tail_s: float = 180.0
    dt_s: float = 0.1
    behavior: str = 'straight'
    ais_range_m: float = 5556.0


SHIP_TURN_RATE = 0.1
"""The turn-rate limit of an erratic target ship [rad/s] (about 6 deg/s: a nimble ship; the
harbor vessel's 1.4 rad/s is a speedboat's)."""


def window(s: Situation, opts: TeamOptions) -> Tuple[float, float, List[Tuple[float, float]]]:
    """
    Return (t_start, t_end, planned (CPA, TCPA) per target) of a situation [s, m].

    trafficgen places the targets 10-30 minutes before their CPA with the own ship, on
    straight tracks; nothing happens before the targets come within the team's sensing range
    (a few hundred metres). The run therefore starts ``lead_s`` before the earliest CPA of the
    planned (straight, constant-speed) tracks, every ship advanced along its track to that
    time, and the team's route ends ``tail_s`` after the latest CPA (or at the route's end).
    """
    cpas = [cpa(s.own.track[0], s.own.velocity(), t.track[0], t.velocity()) for t in s.targets]
    t0 = max(0.0, min(t for _, t in cpas) - opts.lead_s)
    t1 = min(s.own.route_time_s(), max(t for _, t in cpas) + opts.tail_s)
    return t0, max(t1, t0 + opts.lead_s), cpas


def scenario_doc(s: Situation, name: str, opts: TeamOptions) -> Tuple[Dict[str, Any], dict]:
    """Return the scenario YAML document and the path file's document of a situation."""
    t0, t1, cpas = window(s, opts)
    base = GuidanceParams()
    v_usv = s.own.speed_mps / base.leader_speed_ratio  # the leader cruises at the own ship's
    r_usv = 0.5 * math.hypot(opts.usv_length_m, opts.usv_width_m)
    guidance = encounter_guidance(base, v_usv, max(t.speed_mps for t in s.targets),
                                  r_usv + max(t.hull_radius_m for t in s.targets))
    start = s.own.position_at(t0)
    # The own ship's waypoints sailed between t0 and t1, by distance along its track.
    pts, sailed, inner = s.own.track, 0.0, []
    for a, b in zip(pts[:-2], pts[1:-1]):
        sailed += math.hypot(b[0] - a[0], b[1] - a[1])
        if s.own.speed_mps * t0 < sailed < s.own.speed_mps * t1:
            inner.append(b)
    route = [start] + inner + [s.own.position_at(t1)]
    obstacles = []
    for k, t in enumerate(s.targets, start=1):
        o = {'id': k, 'name': t.name, 'start': _r(t.position_at(t0)), 'goal': _r(t.track[-1]),
             'speed_mps': round(t.speed_mps, 6), 'behavior': opts.behavior,
             'hull_radius_m': round(t.hull_radius_m, 3)}
        if opts.behavior != 'straight':
            o.update({'trigger_range_m': guidance['fov_radius_m'],
                      'max_turn_rate_radps': SHIP_TURN_RATE})
        obstacles.append(o)
    start_ns = parse_start_time(s.start_time or DEFAULT_START_TIME) + int(round(t0 * 1e9))
    doc = {
        'name': name,
        'description': (f'{s.title}: trafficgen situation {os.path.basename(s.source)}, from '
                        f'{t0:.0f} s after its start (own ship at {s.own.speed_mps:.2f} m/s, '
                        f'{len(s.targets)} target ship(s))'),
        'map': None, 'start': _r(start), 'goal': _r(route[-1]), 'path_file': f'{name}.path.json',
        'method': 'eaw', 'dt_s': opts.dt_s,
        'duration_s': round(1.5 * (t1 - t0) + 120.0, 1), 'seed': 0,
        'start_time': format_start_time(start_ns),
        'team': {'n': opts.n, 't_r_s': opts.t_r_s, 'v_max_mps': round(v_usv, 6),
                 'formation': 'wedge', 'hull_radius_m': round(r_usv, 3)},
        'obstacles': obstacles,
        'guidance': guidance,
        **({'sensing': {'ais_range_m': opts.ais_range_m}} if opts.ais_range_m > 0.0 else {}),
        'encounter': {
            'source': os.path.basename(s.source), 'title': s.title,
            'origin_lat_lon': list(s.origin), 'window_s': [round(t0, 3), round(t1, 3)],
            'types': list(s.encounter_types),
            'planned_cpa_m': [round(d, 3) for d, _ in cpas],
            'planned_tcpa_s': [round(t - t0, 3) for _, t in cpas],
            'target_length_m': [t.length_m for t in s.targets],
            'target_width_m': [t.width_m for t in s.targets]},
    }
    return doc, {'waypoints': [_r(p) for p in route]}


def _r(p: Tuple[float, float]) -> List[float]:
    return [round(float(p[0]), 4), round(float(p[1]), 4)]


def write_scenario(s: Situation, out_dir: str, opts: TeamOptions) -> str:
    """Write ``<name>.yaml`` and ``<name>.path.json`` into ``out_dir``; return the YAML path."""
    name = os.path.splitext(os.path.basename(s.source))[0]
    doc, path_doc = scenario_doc(s, name, opts)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, f'{name}.path.json'), 'w', encoding='utf-8') as f:
        json.dump(path_doc, f, indent=1)
    target = os.path.join(out_dir, f'{name}.yaml')
    with open(target, 'w', encoding='utf-8') as f:
        f.write(f'# Imported by usv-encounters from {os.path.basename(s.source)} '
                f'({datetime.date.today().isoformat()}).\n')
        yaml.safe_dump(doc, f, sort_keys=False)
    return target
