"""Read trafficgen situation files with trafficgen's own models, in a local metric frame."""

from dataclasses import dataclass
import functools
import json
import math
import sys
from typing import List, Optional, Tuple

from usv_guidance.rules.supervisor import cpa as relative_cpa

KNOT_MPS = 1852.0 / 3600.0
DEFAULT_HULL_M = (50.0, 10.0)
"""Length, width [m] of a target ship whose file gives no dimensions (warned): the smallest
target ship of trafficgen's own set (CANOLE, 50 m x 10 m)."""


class EncounterError(ValueError):
    """A situation file that cannot be used; one line naming the file and the field."""


@dataclass(frozen=True)
class Ship:
    """
    A ship of a situation, in SI units.

    Positions are in the local frame ``map`` (x east, y north [m], from the own ship's start).

    :ivar track: (x, y) of its waypoints [m], the first its position at the situation's start.
    :ivar speed_mps: speed over ground on its first leg [m/s].
    :ivar course_deg: course over ground of its first leg in the local frame, clockwise from
        north [deg] (what the simulation sails).
    :ivar length_m: hull length [m]; :ivar width_m: hull width [m].
    """

    ship_id: int
    name: str
    track: Tuple[Tuple[float, float], ...]
    speed_mps: float
    course_deg: float
    length_m: float
    width_m: float

    @property
    def hull_radius_m(self) -> float:
        """Return the radius of the circle around the hull: half its diagonal [m]."""
        return 0.5 * math.hypot(self.length_m, self.width_m)

    def velocity(self) -> Tuple[float, float]:
        """Return the velocity of its first leg (east, north) [m/s]."""
        c = math.radians(self.course_deg)
        return self.speed_mps * math.sin(c), self.speed_mps * math.cos(c)

    def position_at(self, t_s: float) -> Tuple[float, float]:
        """Return its position t_s after the start, along its waypoints at its speed [m]."""
        left = self.speed_mps * max(t_s, 0.0)
        pts = self.track
        for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
            seg = math.hypot(x1 - x0, y1 - y0)
            if left <= seg or (x1, y1) == pts[-1]:
                if seg == 0.0:
                    return x1, y1
                f = left / seg
                return x0 + f * (x1 - x0), y0 + f * (y1 - y0)
            left -= seg
        return pts[-1]

    def route_time_s(self) -> float:
        """Return the time to sail its whole track [s]."""
        length = sum(math.hypot(b[0] - a[0], b[1] - a[1])
                     for a, b in zip(self.track, self.track[1:]))
        return length / self.speed_mps if self.speed_mps > 0 else math.inf


@dataclass(frozen=True)
class Situation:
    """A trafficgen situation: own ship and target ships, and each target's encounter type."""

    source: str
    title: str
    origin: Tuple[float, float]          # (lat, lon) [deg] of the own ship's start
    start_time: Optional[str]
    own: Ship
    targets: Tuple[Ship, ...]
    encounter_types: Tuple[str, ...]     # trafficgen's classification, per target


def projector(lat0: float, lon0: float):
    """Return pyproj transformers (lon, lat) -> (x, y) [m] and back (azimuthal equidistant)."""
    from pyproj import CRS, Transformer

    local = CRS.from_proj4(f'+proj=aeqd +lat_0={lat0!r} +lon_0={lon0!r} +datum=WGS84 +units=m')
    fwd = Transformer.from_crs('EPSG:4326', local, always_xy=True)
    inv = Transformer.from_crs(local, 'EPSG:4326', always_xy=True)
    return fwd, inv


def _fail(path: str, field: str, what: str) -> EncounterError:
    return EncounterError(f"{path}: field '{field}': {what}")


def _classify(own, target, settings) -> str:
    """Return trafficgen's own COLREGs classification of the encounter at the start."""
    from trafficgen.encounter import calculate_relative_bearing, determine_colreg
    from trafficgen.types import GeoPosition

    def rad(p):
        return GeoPosition(lat=math.radians(p.lat), lon=math.radians(p.lon))

    p0 = rad(own.waypoints[0].position)
    beta, alpha = calculate_relative_bearing(
        p0, math.radians(_heading(own)), rad(target.waypoints[0].position),
        math.radians(_heading(target)), p0)
    c = settings.classification
    return determine_colreg(alpha, beta, c.theta13_criteria, c.theta14_criteria,
                            c.theta15_criteria, c.theta15).value


def _heading(ship) -> float:
    """Return the ship's heading as trafficgen wrote it [deg], else its first leg's azimuth."""
    if ship.initial is not None and ship.initial.heading is not None:
        return float(ship.initial.heading)
    return _course(ship)


def _course(ship) -> float:
    """Return the course of the first leg [deg], from the waypoints (geodesic azimuth)."""
    from pyproj import Geod

    a, b = ship.waypoints[0].position, ship.waypoints[1].position
    az, _, _ = Geod(ellps='WGS84').inv(a.lon, a.lat, b.lon, b.lat)
    return az % 360.0


@functools.lru_cache(maxsize=1)
def _settings():
    from importlib import resources
    from pathlib import Path

    from trafficgen.read_files import read_encounter_settings_file

    import logging
    logging.getLogger('trafficgen').setLevel(logging.WARNING)
    return read_encounter_settings_file(
        Path(str(resources.files('trafficgen') / 'settings' / 'encounter_settings.json')))


def load_situation(path: str, warn=None) -> Situation:
    """
    Read one trafficgen situation file (trafficgen 0.9's ``TrafficSituation`` schema).

    :param warn: called with a one-line warning (default: printed on stderr).
    :raises EncounterError: not JSON, not a situation, no target ships, an own ship without
        waypoints, ...: one line naming the file and the field.
    """
    from pydantic import ValidationError
    from trafficgen.types import TrafficSituation

    warn = warn or (lambda m: print(f'usv-encounters: warning: {m}', file=sys.stderr))
    try:
        with open(path, 'r', encoding='utf-8') as f:
            doc = json.load(f)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise EncounterError(f'{path}: not a readable JSON file ({exc.__class__.__name__})') \
            from None
    if not isinstance(doc, dict) or 'ownShip' not in doc:
        raise _fail(path, 'ownShip', 'missing: not a trafficgen situation file')
    try:
        ts = TrafficSituation.model_validate(doc)
    except ValidationError as exc:
        e = exc.errors()[0]
        field = '.'.join(str(p) for p in e['loc']) or '(top)'
        raise _fail(path, field, f"{e['msg']} (not a trafficgen {_schema()} situation)") \
            from None
    own = ts.own_ship
    if not own.waypoints or len(own.waypoints) < 2:
        raise _fail(path, 'ownShip.waypoints', 'the own ship needs at least two waypoints '
                    "(its route is the team's path)")
    if not ts.target_ships:
        raise _fail(path, 'targetShips', 'no target ships: nothing to encounter')
    lat0, lon0 = own.waypoints[0].position.lat, own.waypoints[0].position.lon
    fwd, _ = projector(lat0, lon0)
    settings = _settings()

    def ship(s, field: str) -> Ship:
        if not s.waypoints or len(s.waypoints) < 2:
            raise _fail(path, f'{field}.waypoints', 'needs at least two waypoints')
        leg = s.waypoints[0].leg
        sog = leg.sog if leg is not None and leg.sog is not None else (
            s.initial.sog if s.initial is not None else None)
        if sog is None or not sog > 0:
            raise _fail(path, f'{field}.waypoints[0].leg.sog', f'no positive speed ({sog})')
        # The schema requires ``static``; its Dimensions model itself derives length = a + b
        # and width = c + d when only the distances from the AIS antenna are given.
        dims = s.static.dimensions
        length = dims.length if dims is not None and dims.length else None
        width = dims.width if dims is not None and dims.width else None
        if length is None or width is None:
            length, width = DEFAULT_HULL_M
            warn(f"{path}: field '{field}.static.dimensions': none given; using "
                 f'{length:g} m x {width:g} m')
        xs, ys = fwd.transform([w.position.lon for w in s.waypoints],
                               [w.position.lat for w in s.waypoints])
        name, sid = s.static.name, s.static.id  # (the schema names a ship left unnamed)
        track = tuple(zip(map(float, xs), map(float, ys)))
        (x0, y0), (x1, y1) = track[0], track[1]
        course = math.degrees(math.atan2(x1 - x0, y1 - y0)) % 360.0  # in the local frame
        return Ship(int(sid), str(name), track, float(sog) * KNOT_MPS, course, float(length),
                    float(width))

    targets = tuple(ship(t, f'targetShips[{k}]') for k, t in enumerate(ts.target_ships))
    types = tuple(_classify(own, t, settings) for t in ts.target_ships)
    return Situation(path, ts.title or '', (lat0, lon0),
                     ts.start_time.isoformat() if ts.start_time else None,
                     ship(own, 'ownShip'), targets, types)


def _schema() -> str:
    from trafficgen.types import MARITIME_SCHEMA_VERSION
    return f'maritime-schema {MARITIME_SCHEMA_VERSION}'


def cpa(p_a: Tuple[float, float], v_a: Tuple[float, float], p_b: Tuple[float, float],
        v_b: Tuple[float, float]) -> Tuple[float, float]:
    """Return (CPA distance [m], TCPA [s], >= 0) of two ships at constant velocity."""
    return relative_cpa(p_b[0] - p_a[0], p_b[1] - p_a[1], v_b[0] - v_a[0], v_b[1] - v_a[1])


def situation_files(path: str) -> List[str]:
    """Return the situation files of a file or folder (``*.json`` but routes, sorted)."""
    import os

    if os.path.isdir(path):  # (an imported scenario's route, *.path.json, is no situation)
        return sorted(os.path.join(path, f) for f in os.listdir(path)
                      if f.endswith('.json') and not f.endswith('.path.json'))
    return [path]
