"""
What the rules ask of one vessel, target by target: give way early and to starboard, or stand on.

The rule layer of the rule-aware mode (issue 25), the leader's (:mod:`usv_guidance.rules.mode`).
Per tracked target, every decision:

1. **Risk of collision** (Rule 7): sailing the planned course (the path's, at cruise speed)
   against the target at its present velocity, the closest approach between the hulls would be
   under ``domain_m`` (plus the team's extent, so the followers clear it too) within
   ``horizon_tr`` t_r.
2. **The encounter type** (:mod:`usv_guidance.rules.encounter`) is judged when the risk
   appears and kept until the encounter is over.
3. **Give-way** (head-on, crossing give-way, overtaking, and a risk in a geometry the rules
   name no role for): alter course at once (Rule 16: early), to starboard (Rules 14, 15), by
   the smallest of ``offsets_deg`` (from 35 degrees: Rule 8(b), readily apparent) that makes
   the closest approach on the altered course ``domain_m`` or more, passing astern of a
   crossing target (Rule 15); an overtaking vessel may pass on either side (Rule 13) and tries
   starboard first. If no alteration of up to 90 degrees is enough it also halves its speed
   (Rule 8(e); not when being overtaken, where it would only let the overtaking vessel close
   the sooner). The alteration is held (not chosen afresh each tick: a readable manoeuvre) and
   only made larger if the held one no longer clears. Once the path's own course, sailed from
   where the vessel now is, clears the target by ``resume_margin`` x ``domain_m``, the
   alteration has done its work: the vessel sails parallel to its path (offset 0, the
   encounter still on) until the target is past and clear; should the parallel course stop
   clearing (by ``domain_m``: the hysteresis keeps it from flapping), the held alteration is
   taken up again.
4. **Stand-on** (crossing stand-on, being overtaken): keep course and speed (Rule 17(a)(i))
   until the target is plainly not acting: the risk remains on the present course and the
   time to the closest approach is under ``act_tr`` t_r; then act as give-way does, to
   starboard (Rule 17(a)(ii), (c): not to port for a vessel on one's own port side); being
   overtaken, away from the side the overtaking vessel is on, the other side only if that
   needs a larger alteration (17(c) forbids a turn to port only in a crossing).
5. **Over**: once the target is past (the range opening) and clear (the range between hulls
   over ``domain_m``, and the course back to the path, when given, clearing it by
   ``domain_m`` too: an overtaking vessel does not cut back across the bow of the one it
   passed, Rule 13(a)), the encounter ends and the vessel returns to its path.

The result: a course offset from the path's course (<= 0, starboard, never beyond 90 degrees
either way), whether an alteration is on (``active``: steer path course + offset, not back to
the path), a speed factor, and per target its type and role.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Optional, Sequence, Tuple

from usv_guidance.rules.encounter import (classify, EncounterTracker, relative_bearings,
                                          STAND_ON)
from usv_guidance.rules.joint import candidates, Check, choose, Order

STARBOARD_ONLY = ('head-on', 'crossing-give-way', 'crossing-stand-on')
"""Encounters in which no turn to port is made, for them or for another target at the time
(Rules 14 and 15: to starboard; 17(c): not to port for a vessel on one's own port side)."""


@dataclass(frozen=True)
class RuleParams:
    """
    Tunables of the rule layer.

    :ivar domain_m: the closest approach between hulls an alteration must achieve [m].
    :ivar horizon_tr: a risk counts when the closest approach is this many t_r away or less.
    :ivar act_tr: a stand-on vessel acts when the closest approach is under this many t_r
        (half the horizon: a give-way vessel that has not acted when half the time from the
        risk's onset to the closest approach is gone is plainly not acting, Rule 17(a)(ii);
        at 5 t_r a vessel overtaken by a faster one that does not keep clear could not get
        out of its way in DNV's set).
    :ivar offsets_deg: the alterations tried, smallest first [deg] (Rule 8(b): 30 and more;
        the first is 35 so that the heading, which the command law brings to the ordered
        course exponentially, is 30 degrees off within seconds and not only in the limit).
    :ivar margin_deg: the classification's hysteresis [deg].
    :ivar slow_factor: the speed factor when no alteration is enough (Rule 8(e)).
    :ivar resume_margin: the path's course is resumed (parallel) once it clears by this many
        times ``domain_m``.
    """

    domain_m: float = 50.0
    horizon_tr: float = 20.0
    act_tr: float = 10.0
    offsets_deg: Tuple[float, ...] = (35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0)
    margin_deg: float = 5.0
    slow_factor: float = 0.5
    resume_margin: float = 1.2

    def __post_init__(self) -> None:
        """Refuse values out of range, naming the field."""
        for name in ('domain_m', 'horizon_tr', 'act_tr', 'margin_deg', 'slow_factor'):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0.0:
                raise ValueError(f'{name} must be a finite number >= 0, got {v!r}')
            object.__setattr__(self, name, float(v))
        offsets = self.offsets_deg
        # A list is taken too (a scenario's YAML, a ROS node's double array), stored a tuple.
        if isinstance(offsets, (str, bytes)) or not hasattr(offsets, '__len__') \
                or not offsets or any(isinstance(o, bool) or not isinstance(o, (int, float))
                                      or not 0.0 < o <= 90.0 for o in offsets) \
                or list(offsets) != sorted(offsets):
            raise ValueError('offsets_deg must be increasing, each in (0, 90], got '
                             f'{offsets!r}')
        object.__setattr__(self, 'offsets_deg', tuple(float(o) for o in offsets))
        if not 0.0 < self.slow_factor <= 1.0:
            raise ValueError(f'slow_factor must be in (0, 1], got {self.slow_factor}')
        r = self.resume_margin
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not r >= 1.0 \
                or not math.isfinite(r):
            raise ValueError(f'resume_margin must be a finite number >= 1, got {r!r}')
        object.__setattr__(self, 'resume_margin', float(r))


@dataclass(frozen=True)
class Target:
    """A tracked target: position [m], velocity [m/s], and the two hull radii summed [m]."""

    target_id: int
    x: float
    y: float
    vx: float
    vy: float
    clearance_m: float = 0.0


@dataclass(frozen=True)
class RuleDecision:
    """
    The rule layer's decision of one tick.

    :ivar offset_rad: the course to steer now, from the path's course (< 0 starboard) [rad].
    :ivar speed_factor: the share of the cruise speed to sail (1: unchanged).
    :ivar active: an alteration is on (give-way or stand-on acting): steer path course +
        ``offset_rad`` (0: parallel to the path), not back to the path.
    :ivar roles: per target: ``none``, ``give-way``, ``stand-on`` or ``stand-on-acting``.
    :ivar types: per target, its encounter type.
    """

    offset_rad: float
    speed_factor: float
    roles: Dict[int, str]
    types: Dict[int, str]
    active: bool = False


def _course_of(tg: 'Target', yaw: float) -> float:
    """Return a target's course [rad] from its velocity (the own ``yaw`` if it lies still)."""
    return math.atan2(tg.vy, tg.vx) if math.hypot(tg.vx, tg.vy) > 1e-6 else yaw


def cpa(px: float, py: float, vx: float, vy: float) -> Tuple[float, float]:
    """Return (distance [m], time [s], >= 0) of the closest approach of relative motion."""
    vv = vx * vx + vy * vy
    t = 0.0 if vv < 1e-12 else max(0.0, -(px * vx + py * vy) / vv)
    return math.hypot(px + vx * t, py + vy * t), t


def combined_offset(steers: Sequence[float]) -> float:
    """
    Return the course offset [rad] to steer for the acting encounters' offsets ``steers``.

    The most starboard (most negative) of the starboard ones; with none to starboard the
    largest to port (overtaking, being overtaken); 0 with none, or with every one 0 (parallel
    to the path).
    """
    starboard = [s for s in steers if s < 0.0]
    if starboard:
        return min(starboard)
    return max(steers, default=0.0)


@dataclass
class _Encounter:
    role: str
    offset_rad: float = 0.0
    speed_factor: float = 1.0
    steer_rad: float = 0.0


@dataclass
class RuleSupervisor:
    """
    The rule layer of one vessel (see the module docstring).

    :ivar params: its tunables. :ivar t_r_s: the vessel's maneuvering response time [s].
    :ivar cruise_mps: the speed it sails its path at [m/s].
    :ivar extent_m: how far the team reaches from this vessel [m] (0 alone).
    """

    params: RuleParams
    t_r_s: float
    cruise_mps: float
    extent_m: float = 0.0
    _tracker: EncounterTracker = field(default=None)  # type: ignore[assignment]
    _active: Dict[int, _Encounter] = field(default_factory=dict)
    _joint: Optional[Order] = None

    def __post_init__(self) -> None:
        """Start with no encounter."""
        if self._tracker is None:
            self._tracker = EncounterTracker(self.params.margin_deg)

    def _risk(self, x: float, y: float, ux: float, uy: float, tg: Target,
              within_s: float) -> bool:
        """
        Return True if sailing (ux, uy) [m/s] the hulls would close under the domain soon.

        Under: the closest approach to ``tg`` less its hulls under ``domain_m`` plus the
        team's extent; soon: ahead (not now or past: a target keeping station or opening is no
        risk) and at most ``within_s`` [s] away (Rule 7).
        """
        d, t = cpa(tg.x - x, tg.y - y, tg.vx - ux, tg.vy - uy)
        return d - tg.clearance_m < self.params.domain_m + self.extent_m and 0.0 < t <= within_s

    def _approach(self, x: float, y: float, course: float, speed: float,
                  tg: Target) -> Tuple[float, float]:
        """Return (closest approach between the hulls [m], its time [s]) sailing ``course``."""
        ux, uy = speed * math.cos(course), speed * math.sin(course)
        d, t = cpa(tg.x - x, tg.y - y, tg.vx - ux, tg.vy - uy)
        return d - tg.clearance_m, t

    def _miss(self, x: float, y: float, course: float, speed: float, tg: Target) -> float:
        """Return the closest approach between the hulls sailing ``course`` at ``speed`` [m]."""
        return self._approach(x, y, course, speed, tg)[0]

    def _clears(self, x: float, y: float, course: float, speed: float, tg: Target,
                astern: bool, margin: float = 1.0) -> bool:
        """Return True if sailing ``course`` at ``speed`` clears ``tg`` (and astern if asked)."""
        miss, t = self._approach(x, y, course, speed, tg)
        if miss < margin * self.params.domain_m + self.extent_m:
            return False
        return not astern or self._abaft(x, y, course, speed, tg, t)

    @staticmethod
    def _abaft(x: float, y: float, course: float, speed: float, tg: Target, t: float) -> bool:
        """
        Return True if, ``t`` [s] on, sailing ``course`` puts the vessel abaft tg's beam.

        ``t`` is the closest approach, where the relative position is square to the relative
        velocity, so the test is the sign of the own velocity along the relative position:
        stopped (``speed`` 0) it is 0, and rounding decided it tick by tick (an order taking
        turns with its neighbour). A vessel stopped does not cross ahead of the target, which
        passes ahead of it: Rule 15 kept, True.
        """
        if speed <= 0.0:
            return True
        ux, uy = speed * math.cos(course), speed * math.sin(course)
        ox, oy = x + ux * t, y + uy * t
        qx, qy = tg.x + tg.vx * t, tg.y + tg.vy * t
        return (ox - qx) * tg.vx + (oy - qy) * tg.vy < 0.0

    def _alteration(self, x: float, y: float, course: float, tg: Target, kind: str,
                    held: float = 0.0, port_ok: bool = True) -> Tuple[float, float]:
        """
        Return (offset [rad], speed factor) of the smallest alteration that clears ``tg``.

        Either side when overtaking (Rule 13: starboard first at equal size) or being
        overtaken (Rule 17(c) forbids a turn to port only in a crossing: away from the side the
        overtaking vessel is on first, seen from the path's course); starboard only otherwise.
        A held alteration ``held`` (signed) is only made larger, and on its own side: a
        readable manoeuvre does not swap sides. ``port_ok`` False (another target met head-on
        or crossing): overtaking or being overtaken, starboard only (the overtaking vessel
        too: a turn to port for it is a turn to port at the time for the other target, which
        STARBOARD_ONLY rules out).

        The speeds tried: cruise, then ``slow_factor`` of it, then all way off (Rule 8(e):
        "slacken her speed or take all way off by stopping"; neither when being overtaken).
        If none of these clears: the largest alteration, on the first side, at the one of
        these speeds with the largest closest approach between the hulls (Rule 17(b): the
        action that best aids to avoid collision; the first of equals). The course stays the
        readable, held one; the speed is not a fixed last resort, since against a target close
        ahead a turn at cruise speed passes farther than one at half speed, and against one
        that turns onto the altered course (the paper's erratic obstacle) stopping may pass
        farthest.
        """
        overtaking = kind in ('overtaking-give-way', 'overtaking-stand-on')
        either = overtaking and port_ok
        if overtaking and not port_ok:
            sides: Tuple[float, ...] = (-1.0,)
        elif held != 0.0 and either:
            sides = (math.copysign(1.0, held),)
        elif kind == 'overtaking-stand-on':
            # Dead astern counts as on the port side: starboard first, as everywhere else.
            on_port = math.cos(course) * (tg.y - y) - math.sin(course) * (tg.x - x) >= 0.0
            sides = (-1.0, 1.0) if on_port else (1.0, -1.0)
        else:
            sides = (-1.0, 1.0) if kind == 'overtaking-give-way' else (-1.0,)
        astern = kind == 'crossing-give-way'
        # Being overtaken, slowing down only lets the overtaking vessel close the sooner.
        factors = (1.0,) if kind == 'overtaking-stand-on' else (
            1.0, self.params.slow_factor, 0.0)
        for off, factor in candidates(self.params.offsets_deg, sides, factors):
            if abs(off) >= abs(held) - 1e-12 and self._clears(
                    x, y, course + off, factor * self.cruise_mps, tg, astern):
                return off, factor
        off = sides[0] * math.radians(self.params.offsets_deg[-1])
        misses = [self._miss(x, y, course + off, f * self.cruise_mps, tg) for f in factors]
        return off, factors[misses.index(max(misses))]

    def decide(self, x: float, y: float, yaw: float, speed: float, path_course: float,
               targets: Sequence[Target],
               return_course: Optional[float] = None) -> RuleDecision:
        """
        Return the decision for this tick.

        :param x: own position [m]. :param y: [m]. :param yaw: own heading (REP 103) [rad].
        :param speed: own speed [m/s]. :param path_course: the path's course here [rad].
        :param targets: the tracked targets (a target not given is lost: its encounter ends).
        :param return_course: the course that would take the vessel back to its path [rad]
            (None: not checked).
        """
        p = self.params
        horizon = p.horizon_tr * self.t_r_s
        seen = {tg.target_id for tg in targets}
        for tid in [k for k in self._active if k not in seen]:
            self._end(tid)
        roles: Dict[int, str] = {}
        types: Dict[int, str] = {}
        # A turn to port, which being overtaken allows, is not made while another target is
        # met head-on or crossing (Rules 14, 15, 17(c)): one in an encounter of such a type
        # (judged this tick once it has been, else held), or
        # one of such a type (judged this tick, else held, else from its bearings now) whose
        # closest approach on the planned course is under the domain within twice the horizon
        # (a risk soon: a turn to port now would have to be undone for it). An overtaking
        # vessel, which chooses its side freely (Rule 13), looks at any time ahead: it does not
        # pass to port of the vessel it overtakes while a ship it will meet head-on or crossing
        # is tracked, which would see that turn as one to port for itself.
        held = {tg.target_id: self._tracker.held(tg.target_id) for tg in targets}
        ux, uy = self.cruise_mps * math.cos(path_course), self.cruise_mps * math.sin(path_course)

        def constrains(tg: Target, within_s: float = 2 * horizon) -> bool:
            if tg.target_id in self._active:
                return (types.get(tg.target_id) or held[tg.target_id]) in STARBOARD_ONLY
            if not self._risk(x, y, ux, uy, tg, within_s):
                return False
            return self._kind(tg, types, held, x, y, yaw) in STARBOARD_ONLY

        for tg in sorted(targets, key=lambda t: t.target_id):
            tid = tg.target_id
            course = _course_of(tg, yaw)
            risk = self._risk(x, y, ux, uy, tg, horizon)
            enc = self._active.get(tid)
            beta, alpha = relative_bearings(x, y, yaw, tg.x, tg.y, course)
            kind = self._tracker.update(tid, beta, alpha, risk or enc is not None)
            types[tid] = kind
            range_m = math.hypot(tg.x - x, tg.y - y) - tg.clearance_m
            vx, vy = speed * math.cos(yaw), speed * math.sin(yaw)
            d_now, t_now = cpa(tg.x - x, tg.y - y, tg.vx - vx, tg.vy - vy)
            if enc is not None and t_now <= 0.0 and range_m > p.domain_m + self.extent_m and (
                    return_course is None or self._clears(x, y, return_course,
                                                          self.cruise_mps, tg, False)):
                self._end(tid)  # past and clear: back to the path
                enc = None
                kind = types[tid] = self._tracker.update(tid, beta, alpha, False)
                risk = False
            if enc is None and risk:
                enc = self._active[tid] = _Encounter(
                    'stand-on' if kind in STAND_ON else 'give-way')
            if enc is None:
                roles[tid] = 'none'
                continue
            if enc.role == 'stand-on':
                plainly_not = (d_now - tg.clearance_m < p.domain_m + self.extent_m
                               and t_now < p.act_tr * self.t_r_s)
                if plainly_not:
                    enc.role = 'stand-on-acting'
            if enc.role in ('give-way', 'stand-on-acting'):
                within = math.inf if kind == 'overtaking-give-way' else 2 * horizon
                port_ok = not any(constrains(o, within) for o in targets if o.target_id != tid)
                # A stand-on vessel acting in a crossing, and a risk in a geometry the rules
                # name no role for, alter as in a head-on encounter: _steer and _alteration
                # treat every type but crossing-give-way and the two overtaking ones so.
                self._steer(enc, x, y, path_course, tg, kind, port_ok)
            roles[tid] = enc.role
        acting = [e for e in self._active.values() if e.role != 'stand-on']
        offset = combined_offset([e.steer_rad for e in acting])
        factor = min((e.speed_factor for e in acting), default=1.0)
        if acting and len(targets) >= 2:
            offset, factor = self._jointly(x, y, path_course, (offset, factor), targets, types,
                                           not any(constrains(o) for o in targets))
        else:
            self._joint = None
        return RuleDecision(offset, factor, roles, types, bool(acting))

    @staticmethod
    def _kind(tg: Target, types: Dict[int, str], held: Dict[int, Optional[str]], x: float,
              y: float, yaw: float) -> str:
        """Return a target's type: judged this tick, else held, else from its bearings now."""
        return (types.get(tg.target_id) or held[tg.target_id]
                or classify(*relative_bearings(x, y, yaw, tg.x, tg.y, _course_of(tg, yaw))))

    def _jointly(self, x: float, y: float, path_course: float, combined: Order,
                 targets: Sequence[Target], types: Dict[int, str], port_ok: bool) -> Order:
        """
        Return the order that clears every target (:mod:`usv_guidance.rules.joint`).

        ``port_ok`` False (a target met head-on or crossing, in an encounter or at risk soon,
        as :meth:`decide` judges it for being overtaken): starboard only. No departure to port
        then, not even when no alteration to starboard clears (Rule 17(c) forbids it outright
        for a vessel crossing from port; for the others the rule layer's choice is kept).
        """
        p = self.params
        horizon = p.horizon_tr * self.t_r_s
        astern = {tid for tid, e in self._active.items()
                  if e.role == 'give-way' and types.get(tid) == 'crossing-give-way'}

        def check(order: Order) -> Tuple[Check, ...]:
            course = path_course + order[0]
            speed = order[1] * self.cruise_mps
            out = []
            for tg in targets:
                miss, t = self._approach(x, y, course, speed, tg)
                if not 0.0 < t <= (math.inf if tg.target_id in self._active else horizon):
                    out.append(Check(math.inf))
                    continue
                out.append(Check(miss, tg.target_id not in astern
                                 or self._abaft(x, y, course, speed, tg, t)))
            return tuple(out)

        sides = (-1.0, 1.0) if port_ok else (-1.0,)
        if self._joint is not None and self._joint[0] > 0.0 and not port_ok:
            self._joint = None  # held to port, and a turn to port is not allowed any more
        factors = (1.0, p.slow_factor, 0.0)
        allowed = candidates(p.offsets_deg, sides, factors, self._joint) + candidates(
            p.offsets_deg, sides, factors)
        order = choose(combined, check, p.domain_m + self.extent_m, allowed, self._joint,
                       p.resume_margin * p.domain_m + self.extent_m)
        self._joint = None if order == combined else order
        return order

    def _steer(self, enc: _Encounter, x: float, y: float, path_course: float, tg: Target,
               kind: str, port_ok: bool) -> None:
        """Hold, grow, pause (parallel to the path) or take up again one alteration."""
        astern = kind == 'crossing-give-way'
        speed = enc.speed_factor * self.cruise_mps
        # Stopped, no pause: at no speed the path's course is not sailed, and the turn held is
        # what shows the other vessel the action (Rule 8(b): readily apparent; a speed change
        # alone is hard to see), kept until the encounter ends or it stops clearing.
        parallel = enc.offset_rad != 0.0 and speed > 0.0 and self._clears(
            x, y, path_course, speed, tg, astern,
            self.params.resume_margin if enc.steer_rad != 0.0 else 1.0)
        if parallel:
            enc.steer_rad = 0.0
            return
        if enc.offset_rad == 0.0 or not self._clears(
                x, y, path_course + enc.offset_rad, speed, tg, astern):
            enc.offset_rad, enc.speed_factor = self._alteration(
                x, y, path_course, tg, kind, enc.offset_rad, port_ok)
        enc.steer_rad = enc.offset_rad

    def _end(self, target_id: int) -> None:
        self._active.pop(target_id, None)
        self._tracker.release(target_id)

    def role(self, target_id: int) -> Optional[str]:
        """Return a target's role in an active encounter, or None."""
        e = self._active.get(target_id)
        return None if e is None else e.role
