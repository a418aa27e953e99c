"""
Velocity obstacles with COLREGs constraints: the admissible velocity closest to the desired.

After Kuwata, Wolf, Zarzhitsky and Huntsberger, IEEE J. Oceanic Eng. 39(1), 2014.

Per tick, candidate velocities (headings every ``heading_step_deg`` within what the turn-rate
limit reaches in ``reach_s``, speeds as shares of v_max within what the acceleration limit
reaches) are tested against every tracked target:

- **the velocity obstacle** (the paper's VO, truncated at ``horizon_s``): a candidate whose
  velocity relative to the target's brings the two hull circles, inflated by ``margin_m``,
  together within the horizon (the closest point of approach under ``clearance + margin``
  at a time in [0, horizon]);
- **the COLREGs constraint** (the paper's V3 half-plane): against a target met head-on or
  crossing from starboard (:func:`usv_guidance.rules.encounter.classify`) and at risk
  (within ``d_close_m``, or in conflict on the desired velocity), a relative velocity that
  would pass it on the wrong side (keeping it to starboard: crossing ahead of it, or a
  starboard-to-starboard pass) is not admissible. Against
  an overtaking or stand-on situation only the VO applies (the paper's choice).

Of the admissible candidates the one closest to the desired velocity (the path-following
command's) is chosen; with none admissible, the one whose first conflict comes latest (ties:
closest to the desired). Parameters: ``horizon_s`` 60 s and ``margin_m`` 40 m at harbor scale
(the paper's own are for a 12 m USV at sea: 30 s look-ahead), the reach of one second of the
vessel's limits, 10 degree headings and five speeds; our choices, documented here.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

from usv_guidance.methods.tunables import check
from usv_guidance.rules.encounter import classify, relative_bearings
from usv_guidance.rules.supervisor import Target


@dataclass(frozen=True)
class VoParams:
    """
    The tunables of :func:`choose` (see the module docstring).

    :ivar horizon_s: the velocity obstacle's truncation: conflicts within this time count [s].
    :ivar margin_m: the hull circles are inflated by this margin [m].
    :ivar d_close_m: the COLREGs constraint applies to a target within this distance [m].
    :ivar reach_s: candidates are what the turn-rate and acceleration limits reach in this
        time [s].
    :ivar heading_step_deg: the candidates' heading spacing [deg].
    :ivar speed_shares: the candidates' speeds, as shares of v_max.
    """

    horizon_s: float = 60.0
    margin_m: float = 40.0
    d_close_m: float = 200.0
    reach_s: float = 1.0
    heading_step_deg: float = 10.0
    speed_shares: Tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 1.0)

    def __post_init__(self) -> None:
        """Refuse values out of range, naming the field (:func:`tunables.check`)."""
        check(self, positive=('horizon_s', 'reach_s', 'heading_step_deg'),
              shares=('speed_shares',))


def conflict_time(x: float, y: float, vx: float, vy: float, t: Target, margin_m: float,
                  horizon_s: float) -> Optional[float]:
    """Return when the inflated hull circles first meet within the horizon [s], or None."""
    px, py = t.x - x, t.y - y
    rvx, rvy = vx - t.vx, vy - t.vy
    r = t.clearance_m + margin_m
    # |p - rv s| = r: (rv.rv) s^2 - 2 (p.rv) s + (p.p - r^2) = 0.
    a = rvx * rvx + rvy * rvy
    b = px * rvx + py * rvy
    c = px * px + py * py - r * r
    if c <= 0.0:
        return 0.0  # already inside
    if a < 1e-12 or b <= 0.0:
        return None  # not closing
    disc = b * b - a * c
    if disc < 0.0:
        return None  # passes clear
    s = (b - math.sqrt(disc)) / a
    return s if s <= horizon_s else None


def give_way_to(x: float, y: float, yaw: float, t: Target) -> bool:
    """Return True when ``t`` is met head-on or crossing from starboard (Rules 14, 15)."""
    if math.hypot(t.vx, t.vy) < 0.1:
        return False
    beta, alpha = relative_bearings(x, y, yaw, t.x, t.y, math.atan2(t.vy, t.vx))
    return classify(beta, alpha) in ('head-on', 'crossing-give-way')


def wrong_side(x: float, y: float, vx: float, vy: float, t: Target) -> bool:
    """Return True when a velocity would pass target ``t`` keeping it to starboard."""
    px, py = t.x - x, t.y - y
    rvx, rvy = vx - t.vx, vy - t.vy
    # The relative velocity turned counter-clockwise from the line of sight: the target
    # passes on our starboard side (we cross ahead of it, or pass it starboard to starboard).
    return px * rvy - py * rvx > 0.0


def candidates(yaw: float, speed: float, v_max: float, w_max: float, a_max: float,
               p: VoParams) -> list:
    """Return the candidate (heading, speed) pairs the limits reach in ``reach_s``."""
    reach = min(math.pi, w_max * p.reach_s)
    step = math.radians(p.heading_step_deg)
    n = int(reach / step)
    headings = [yaw + k * step for k in range(-n, n + 1)] + [yaw - reach, yaw + reach]
    hi = min(v_max, max(speed, 0.0) + a_max * p.reach_s)
    lo = min(max(0.0, speed - a_max * p.reach_s), hi)
    speeds = sorted({min(max(s * v_max, lo), hi) for s in p.speed_shares} | {lo, hi})
    return [(h, s) for h in headings for s in speeds]


def choose(x: float, y: float, yaw: float, speed: float, course_d: float, speed_d: float,
           v_max: float, w_max: float, a_max: float, targets: Sequence[Target],
           p: VoParams = VoParams()) -> Tuple[float, float, bool]:
    """
    Return (heading [rad], speed [m/s], admissible) of the velocity to sail now.

    :param course_d: the desired (path-following) course; :param speed_d: its speed.
    """
    dvx, dvy = speed_d * math.cos(course_d), speed_d * math.sin(course_d)
    cands = candidates(yaw, speed, v_max, w_max, a_max, p)
    # The COLREGs constraint binds against a give-way target at risk: within d_close, or in
    # conflict on the desired velocity (the paper's "risk of collision").
    bound = [t for t in targets if give_way_to(x, y, yaw, t) and (
        math.hypot(t.x - x, t.y - y) - t.clearance_m <= p.d_close_m
        or conflict_time(x, y, dvx, dvy, t, p.margin_m, p.horizon_s) is not None)]
    # The desired velocity is a candidate too, reachable or not: when it is admissible the
    # command law turns to it at the limits, as it does without the method.
    best, fallback = None, None
    for h, s in cands + [(course_d, min(max(speed_d, 0.0), v_max))]:
        vx, vy = s * math.cos(h), s * math.sin(h)
        miss = (vx - dvx) ** 2 + (vy - dvy) ** 2
        first = math.inf
        ok = True
        for t in targets:
            tc = conflict_time(x, y, vx, vy, t, p.margin_m, p.horizon_s)
            if tc is not None:
                ok, first = False, min(first, tc)
            elif any(b is t for b in bound) and wrong_side(x, y, vx, vy, t):
                ok = False
        if ok:
            if best is None or miss < best[0] - 1e-12:
                best = (miss, h, s)
        else:
            key = (-first, miss)
            if fallback is None or key < fallback[0]:
                fallback = (key, h, s)
    if best is not None:
        return best[1], best[2], True
    return fallback[1], fallback[2], False
