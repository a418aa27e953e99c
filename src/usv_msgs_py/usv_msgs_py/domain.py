"""
Plain, frozen dataclasses of the domain: what the cores exchange, free of any ROS type.

Units: metres, seconds, radians; stamps are integer nanoseconds of simulation time, so that they
round-trip through ``builtin_interfaces/Time`` exactly.
"""

from dataclasses import dataclass
import math
from typing import Dict, Sequence, Tuple

Point2 = Tuple[float, float]


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


@dataclass(frozen=True)
class UsvState:
    """
    Kinematic state of one USV, Eq. (1) of the paper.

    :ivar x: east position [m], map frame.
    :ivar y: north position [m], map frame.
    :ivar yaw: heading theta, counter-clockwise from east [rad].
    :ivar speed: surge speed v [m/s] (along the heading).
    :ivar yaw_rate: turn rate omega [rad/s].
    :ivar stamp_ns: simulation time of the state [ns].
    """

    x: float
    y: float
    yaw: float
    speed: float = 0.0
    yaw_rate: float = 0.0
    stamp_ns: int = 0

    @property
    def position(self) -> Point2:
        """Position (x, y) [m]."""
        return (self.x, self.y)

    def is_finite(self) -> bool:
        """Return True when every number of the state is finite."""
        # One sum: NaN and inf propagate; an overflow of finite values reads as not finite,
        # which only errs on the safe side (such a state is dropped).
        return math.isfinite(self.x + self.y + self.yaw + self.speed + self.yaw_rate)


STOP_STAMP_NS = -1_000_000_000
"""
Stamp of a command that answers no tick: a guidance node's own stop (its inputs stopped), -1 s.
Tick stamps are ns since the epoch from the scenario's start_time (never before 1970), so never
negative: lockstep never applies this one as an answer; paced mode applies it as the latest.
"""


@dataclass(frozen=True)
class Command:
    """
    Guidance output for one USV: the commanded surge speed and turn rate.

    :ivar speed: commanded speed [m/s].
    :ivar yaw_rate: commanded turn rate [rad/s].
    :ivar stamp_ns: the simulation time of the tick the command answers [ns].
    """

    speed: float
    yaw_rate: float
    stamp_ns: int = 0

    def is_finite(self) -> bool:
        """Return True when speed and yaw rate are finite."""
        return _finite(self.speed, self.yaw_rate)


@dataclass(frozen=True)
class ObstacleObservation:
    """
    One detection of a moving obstacle M_k inside a USV's field of view.

    :ivar obstacle_id: the obstacle's id k (stable across detections).
    :ivar x: east position [m], map frame.
    :ivar y: north position [m], map frame.
    :ivar stamp_ns: simulation time of the detection [ns].
    """

    obstacle_id: int
    x: float
    y: float
    stamp_ns: int

    def is_finite(self) -> bool:
        """Return True when the position is finite."""
        return _finite(self.x, self.y)


@dataclass(frozen=True)
class WaypointPath:
    """
    Ordered waypoints w_1 .. w_P of layer 1 (Section 3.1), map frame.

    :ivar points: ((x, y), ...) [m]; at least two, all finite.
    :ivar stamp_ns: time the plan was made [ns].
    """

    points: Tuple[Point2, ...]
    stamp_ns: int = 0

    def __post_init__(self) -> None:
        """Refuse a path that is too short or not finite."""
        if len(self.points) < 2:
            raise ValueError(f'a waypoint path needs at least 2 points, got {len(self.points)}')
        for p in self.points:
            if len(p) != 2 or not _finite(float(p[0]), float(p[1])):
                raise ValueError(f'waypoint {p!r} is not a finite (x, y) pair')

    @classmethod
    def from_points(cls, points: Sequence[Sequence[float]], stamp_ns: int = 0) -> 'WaypointPath':
        """Build a path from any sequence of (x, y) pairs."""
        return cls(tuple((float(p[0]), float(p[1])) for p in points), stamp_ns)


@dataclass(frozen=True)
class UsvLimits:
    """
    Maneuvering limits of one USV, set by its maneuvering response time t_r (Section 4.1).

    :ivar t_r_s: maneuvering response time t_r [s], > 0.
    :ivar v_max_mps: top speed [m/s], > 0.
    """

    t_r_s: float
    v_max_mps: float

    def __post_init__(self) -> None:
        """Refuse a non-positive or non-finite t_r or v_max."""
        if not (math.isfinite(self.t_r_s) and self.t_r_s > 0.0):
            raise ValueError(f't_r_s must be > 0, got {self.t_r_s}')
        if not (math.isfinite(self.v_max_mps) and self.v_max_mps > 0.0):
            raise ValueError(f'v_max_mps must be > 0, got {self.v_max_mps}')

    @property
    def a_max(self) -> float:
        """Largest surge acceleration a_max = 20 / t_r [m/s^2] (Section 4.1)."""
        return 20.0 / self.t_r_s

    @property
    def w_max(self) -> float:
        """Largest turn rate omega_max = 10 / t_r [rad/s] (Section 4.1)."""
        return 10.0 / self.t_r_s


def format_clearance(clearance: Dict[int, float]) -> str:
    """
    Return per-obstacle hull clearances [m] as the guidance node's ``clearance_m`` text.

    ``'4:35.2 5:12.0'``: obstacle id, a colon, the sum of the USV's and the obstacle's hull
    radii; ids in order, floats as ``repr`` gives them (they read back bit for bit); ``''``
    for none (every obstacle a point, the paper).
    """
    return ' '.join(f'{int(k)}:{float(v)!r}' for k, v in sorted(clearance.items()))


def parse_clearance(text: str) -> Dict[int, float]:
    """Return {obstacle id: clearance [m]} from :func:`format_clearance`'s text; ValueError."""
    out: Dict[int, float] = {}
    for item in text.split():
        key, sep, value = item.partition(':')
        try:
            k, v = int(key), float(value)
        except ValueError:
            k, v = -1, math.nan
        if not sep or k < 0 or not (math.isfinite(v) and v >= 0.0) or k in out:
            raise ValueError(f"clearances must be 'id:metres' items (ids once, metres >= 0), "
                             f'got {item!r}')
        out[k] = v
    return out
