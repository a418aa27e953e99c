"""
The rule-aware mode of one USV's guidance: what the rules change in the field (issue 25).

Off by default (``GuidanceParams.colregs``); on, for any method, the guidance of
:class:`usv_guidance.guidance.UsvGuidance` changes in four places, and nowhere else:

1. **The leader's reference.** Each tick :class:`usv_guidance.rules.supervisor.RuleSupervisor`
   decides from the tracked targets (their motion from the same tracks EAW predicts with).
   While it holds an alteration (give-way, or stand-on acting) Eq. (6) attracts the leader to
   the point ``los_lookahead_m`` ahead on the altered course, path course + offset, instead of
   the LOS point: a held, readable course, not one the cross-track error bends back (offset 0
   once the alteration has done its work: parallel to the path). With no alteration the LOS
   point is the reference again, which brings the leader back to its path, at no more than
   45 degrees to it (:data:`RETURN_RAD`).
   A speed factor under 1 lowers the leader's speed cap by that share.
2. **Moving obstacles repel at close quarters only**, and then as the paper has them (Eq. (7)
   from d_repel): a target is at close quarters while it is within ``close_quarters_m``
   between the hulls, or while, at the present velocities, the hulls would close under
   ``close_quarters_m`` within ``close_quarters_tr`` t_r (:meth:`RuleMode.at_close_quarters`:
   a hull closing fast, or a target that turns onto the vessel, the paper's erratic one, is
   met by the field in time, not only once it is 30 m off). Only those terms weigh the
   cooperative ones by (1 - w_s). Beyond that the rules steer; the field, as the paper has
   it, would turn the team round every target that passes within d_repel, risk or not
   (issue 25 measured U-turns in most runs). The safety guard, if on, still checks every
   command.
3. **No swing past 90 degrees** off the path's course: the heading the command law turns to is
   held within +-90 degrees of it, unless land is within d_io or a moving obstacle is within
   ``close_quarters_m`` (then the field may need any direction: those ticks are counted); a
   target at close quarters by time alone is repelled but does not free the heading.
4. **Followers** have no supervisor: they keep their place in the formation by the inter-USV
   terms, and so turn as the leader turns; the leader clears each target by the domain plus
   the team's extent (the farthest team mate), so the followers clear it too. Their swing is
   held as the leader's is.

Choices the issue leaves open, made here: the path's course is the direction of the current
segment of the USV's own waypoint tracker (the leader's, or a follower's advanced by the
follower's own position).
"""

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Sequence, Tuple

from usv_guidance.rules.supervisor import (cpa, RuleDecision, RuleParams, RuleSupervisor,
                                           Target)
from usv_msgs_py.geometry import wrap_to_pi

MAX_SWING_RAD = math.pi / 2.0
"""The largest heading off the path's course the mode turns to by itself (issue 25) [rad]."""
RETURN_RAD = math.pi / 4.0
"""The largest angle to the path's course at which the leader returns to its path [rad]."""


@dataclass(frozen=True)
class ModeParams(RuleParams):
    """
    Tunables of the rule-aware mode: the rule layer's (:class:`RuleParams`) and its own.

    One flat set, so that scenarios (``colregs_params``), parameter files and node parameters
    (``colregs.<field>``) name every one alike; the rule layer takes it as its RuleParams.

    :ivar close_quarters_m: the field's moving-obstacle repulsion acts within this distance
        between the hulls [m] (the paper's d_repel otherwise).
    :ivar close_quarters_tr: a target is at close quarters too while the closest approach
        between the hulls, at the present velocities, is under ``close_quarters_m`` and this
        many t_r away or less: a hull that closes fast is met by the field from the paper's
        d_repel, not only once it is within ``close_quarters_m`` (0: by distance alone).
    """

    close_quarters_m: float = 30.0
    close_quarters_tr: float = 1.0

    def __post_init__(self) -> None:
        """Refuse the rule layer's values out of range, and a close quarters not > 0."""
        super().__post_init__()
        v = self.close_quarters_m
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v <= 0.0:
            raise ValueError(f'close_quarters_m must be a finite number > 0, got {v!r}')
        v = self.close_quarters_tr
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v < 0.0:
            raise ValueError(f'close_quarters_tr must be a finite number >= 0, got {v!r}')


class RuleMode:
    """
    The mode's state for one USV (see the module docstring).

    :ivar decision: the leader's latest decision (None: a follower, or before the first step).
    :ivar swings_allowed: ticks on which land or a target at close quarters let the heading
        go past :data:`MAX_SWING_RAD` off the path's course.
    """

    def __init__(self, params: ModeParams, t_r_s: float, cruise_mps: float,
                 is_leader: bool) -> None:
        """Set up the mode; the leader gets a rule supervisor."""
        self.params = params
        self.t_r_s = float(t_r_s)
        self.supervisor: Optional[RuleSupervisor] = (
            RuleSupervisor(params, t_r_s, cruise_mps) if is_leader else None)
        self.decision: Optional[RuleDecision] = None
        self.swings_allowed = 0

    def decide(self, x: float, y: float, yaw: float, speed: float, path_course: float,
               targets: Sequence[Target], extent_m: float,
               return_course: Optional[float] = None) -> Optional[RuleDecision]:
        """Run the leader's rule layer for this tick (followers: None)."""
        if self.supervisor is None:
            return None
        self.supervisor.extent_m = float(extent_m)
        self.decision = self.supervisor.decide(x, y, yaw, speed, path_course, targets,
                                               return_course)
        return self.decision

    def at_close_quarters(self, x: float, y: float, vx: float, vy: float,
                          distance_m: float, target: Optional[Target]) -> bool:
        """
        Return True if a target is at close quarters: the field's repulsion acts on it.

        By distance: ``distance_m`` (between the hulls) under ``close_quarters_m``. By time:
        sailing on at the own velocity (vx, vy) [m/s] against the target's tracked motion
        (None: no motion yet), the closest approach between the hulls is under
        ``close_quarters_m`` within ``close_quarters_tr`` t_r. What the rules do about a target
        (Rules 8, 16, 17) takes time the vessel has no more when the hulls meet within one
        maneuvering response time: the field, the last line of defence, acts from the paper's
        d_repel then (a turning target: the nominal erratic obstacle, the family).
        """
        p = self.params
        if distance_m < p.close_quarters_m:
            return True
        if target is None or p.close_quarters_tr <= 0.0:
            return False
        d, t = cpa(target.x - x, target.y - y, target.vx - vx, target.vy - vy)
        return 0.0 < t <= p.close_quarters_tr * self.t_r_s and \
            d - target.clearance_m < p.close_quarters_m

    def reference(self, x: float, y: float, path_course: float, los: Tuple[float, float],
                  lookahead_m: float) -> Tuple[float, float]:
        """
        Return the point the leader steers to: on the altered course, or the LOS point.

        While an alteration is on, the point ``lookahead_m`` ahead on path course + offset
        (offset 0: parallel to the path). Otherwise the LOS point ``los``, but never at more
        than :data:`RETURN_RAD` off the path's course: back to the path at a readable angle,
        not at the up to 90 degrees a lookahead LOS turns to far off its line.
        """
        if self.decision is not None and self.decision.active:
            course = path_course + self.decision.offset_rad
        else:
            off = wrap_to_pi(math.atan2(los[1] - y, los[0] - x) - path_course)
            if abs(off) <= RETURN_RAD:
                return los
            course = path_course + math.copysign(RETURN_RAD, off)
        return (x + lookahead_m * math.cos(course), y + lookahead_m * math.sin(course))

    @property
    def speed_factor(self) -> float:
        """Return the share of the speed cap the leader sails at (1: unchanged)."""
        return 1.0 if self.decision is None else self.decision.speed_factor

    def limit_heading(self, heading: float, path_course: float, free: bool) -> float:
        """
        Return ``heading`` [rad] held within +-90 degrees of ``path_course``.

        :param free: land or a target at close quarters: the heading is not held (counted).
        """
        off = wrap_to_pi(heading - path_course)
        if abs(off) <= MAX_SWING_RAD:
            return heading
        if free:
            self.swings_allowed += 1
            return heading
        return path_course + math.copysign(MAX_SWING_RAD, off)


def targets_of(motions: Mapping[int, object], clearance: Dict[int, float]) -> Tuple[Target, ...]:
    """Return the rule layer's targets from the tracks' motions (x, y, vx, vy) by id."""
    return tuple(Target(k, m.x, m.y, m.vx, m.vy, clearance.get(k, 0.0))
                 for k, m in sorted(motions.items()) if m is not None)
