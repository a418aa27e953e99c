"""
Scenario-based MPC (Johansen, Perez and Cristofaro, IEEE TCST 24(6), 2016): pick a behaviour.

A finite set of control behaviours, each a course offset chi and a speed factor P applied on
top of the path-following command, is simulated over a horizon against every tracked
target's predicted track (constant velocity); the behaviour of least cost is applied until
the next decision, ``period_s`` later (or sooner, when a new target appears). The cost of
behaviour k (the paper's hazard and control costs, in its notation):

    H(k) = max_i max_t [ C_i(t) R_i(t) + kappa mu_i ] + f(P, chi) + dP(P) + dchi(chi)

- R_i(t) = (d_safe / d_i(t))^q / (t - t0)^p where the hulls are within d_safe (between
  the hull circles), 0 beyond; C_i(t) = K_coll |v_own(t) - v_i|^2;
- mu_i = 1 when the behaviour breaks Rules 14-15 against target i: a course offset to port
  while i is within d_close and met head-on or crossing from starboard (our reading of the
  paper's mu, which it defines from the same situations; time-independent here);
- f(P, chi) = K_P (1 - P) + K_chi chi^2; dP = K_dP |P - P_last|;
  dchi = K_dchi (chi - chi_last)^2, K_dchi to port larger than to starboard;
- land (not in the paper, which plans at sea): a behaviour whose predicted track comes
  within d_land of land costs K_land (d_land / d)^2 at its closest, so that the harbor's
  banks count.

Parameters: the paper's values as NTNU's colav-simulator carries them (p = 1, q = 4,
kappa = 3, K_coll = 0.5, K_P = 2.5, K_chi = 1.3, K_dP = 2, K_dchi 0.9 to starboard and 1.2
to port, offsets -90..90 deg by 15, speed factors 0, 0.5, 1); distances and the horizon are
harbor-scale choices of ours (d_safe 40 m, d_close 200 m, 60 s ahead in steps of 1 s,
re-decided every 5 s), the paper's 150 s horizon being for ships at sea. Angles here are REP
103 (counter-clockwise, so a positive offset is to port); the paper's NED offsets are the
opposite sign.
"""

from dataclasses import dataclass
import math
from typing import Callable, Optional, Sequence, Tuple

from usv_guidance.methods.tunables import check
from usv_guidance.rules.encounter import classify, relative_bearings
from usv_guidance.rules.supervisor import Target
from usv_msgs_py.geometry import wrap_to_pi


@dataclass(frozen=True)
class SbmpcParams:
    """
    The tunables of :class:`Sbmpc` (see the module docstring for their sources).

    :ivar course_offsets_deg: the behaviours' course offsets chi [deg, + to port].
    :ivar speed_factors: the behaviours' speed factors P, shares of the nominal speed.
    :ivar horizon_s: how far ahead each behaviour is simulated [s].
    :ivar step_s: the time step of that simulation [s] (at most the horizon).
    :ivar period_s: a behaviour is re-decided this often [s] (sooner for a new target).
    :ivar d_safe_m: hazard distance between the hull circles, R_i's d_safe [m].
    :ivar d_close_m: a target within this distance counts for the COLREGs penalty mu [m].
    :ivar d_land_m: a predicted track this close to land costs K_land (beyond the paper) [m].
    :ivar p: the exponent of time in the risk R_i.
    :ivar q: the exponent of distance in the risk R_i.
    :ivar kappa: the weight of the COLREGs penalty mu.
    :ivar k_coll: K_coll, the collision cost per squared relative speed [s^2/m^2].
    :ivar k_p: K_P, the cost of slowing down (1 - P).
    :ivar k_chi: K_chi, the cost of a course offset chi^2 [1/rad^2].
    :ivar k_dp: K_dP, the cost of changing the speed factor from the last choice.
    :ivar k_dchi_starboard: K_dchi of a change of offset to starboard [1/rad^2].
    :ivar k_dchi_port: K_dchi of a change of offset to port [1/rad^2].
    :ivar k_land: K_land, the weight of the land cost.
    """

    course_offsets_deg: Tuple[float, ...] = (-90.0, -75.0, -60.0, -45.0, -30.0, -15.0, 0.0,
                                             15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
    speed_factors: Tuple[float, ...] = (0.0, 0.5, 1.0)
    horizon_s: float = 60.0
    step_s: float = 1.0
    period_s: float = 5.0
    d_safe_m: float = 40.0
    d_close_m: float = 200.0
    d_land_m: float = 20.0
    p: float = 1.0
    q: float = 4.0
    kappa: float = 3.0
    k_coll: float = 0.5
    k_p: float = 2.5
    k_chi: float = 1.3
    k_dp: float = 2.0
    k_dchi_starboard: float = 0.9
    k_dchi_port: float = 1.2
    k_land: float = 10.0

    def __post_init__(self) -> None:
        """Refuse values out of range, naming the field (:func:`tunables.check`)."""
        check(self, positive=('horizon_s', 'step_s', 'period_s', 'd_safe_m'),
              shares=('speed_factors',), angles_deg=('course_offsets_deg',))
        if self.step_s > self.horizon_s:
            raise ValueError(f'step_s must be at most horizon_s ({self.horizon_s}), got '
                             f'{self.step_s}')


@dataclass(frozen=True)
class Behaviour:
    """A chosen behaviour: course offset [rad, + to port], speed factor, its cost."""

    chi_rad: float
    speed_factor: float
    cost: float


def rules_broken(x: float, y: float, yaw: float, chi: float, targets: Sequence[Target],
                 d_close_m: float) -> bool:
    """Return True when offset ``chi`` turns to port from a head-on or starboard crossing."""
    if chi <= 0.0:
        return False
    for t in targets:
        if math.hypot(t.x - x, t.y - y) - t.clearance_m > d_close_m:
            continue
        if math.hypot(t.vx, t.vy) < 0.1:
            continue
        beta, alpha = relative_bearings(x, y, yaw, t.x, t.y, math.atan2(t.vy, t.vx))
        if classify(beta, alpha) in ('head-on', 'crossing-give-way'):
            return True
    return False


class Sbmpc:
    """One USV's SB-MPC: the last behaviour and when it was chosen; see the module docstring."""

    def __init__(self, params: SbmpcParams = SbmpcParams()) -> None:
        """Start with the nominal behaviour (no offset, full speed), never decided."""
        self.params = params
        self.last = Behaviour(0.0, 1.0, 0.0)
        self._decided_s: Optional[float] = None
        self._seen: frozenset = frozenset()

    def behaviour(self, now_s: float, x: float, y: float, yaw: float, speed: float,
                  course_d: float, speed_d: float, w_max: float, a_max: float,
                  targets: Sequence[Target],
                  land_distance: Optional[Callable[[float, float], float]] = None
                  ) -> Behaviour:
        """
        Return the behaviour to apply now.

        (The last one until ``period_s`` has passed, or a target not seen at the last
        decision appears.)

        :param course_d: the path-following course [rad]; :param speed_d: its speed [m/s].
        :param w_max: the turn-rate limit [rad/s]; :param a_max: the acceleration limit.
        """
        p = self.params
        ids = frozenset(t.target_id for t in targets)
        due = (self._decided_s is None or now_s - self._decided_s >= p.period_s - 1e-9
               or not ids <= self._seen)
        if not due:
            return self.last
        self._seen = ids
        best = None
        for chi_deg in p.course_offsets_deg:
            chi = math.radians(chi_deg)
            broken = rules_broken(x, y, yaw, chi, targets, p.d_close_m)
            for factor in p.speed_factors:
                cost = self.cost(x, y, yaw, speed, course_d + chi, factor * speed_d, w_max,
                                 a_max, targets, broken, land_distance)
                cost += p.k_p * (1.0 - factor) + p.k_chi * chi * chi
                cost += p.k_dp * abs(factor - self.last.speed_factor)
                dchi = chi - self.last.chi_rad
                cost += (p.k_dchi_port if dchi > 0.0 else p.k_dchi_starboard) * dchi * dchi
                if best is None or cost < best.cost - 1e-12:
                    best = Behaviour(chi, factor, cost)
        self.last, self._decided_s = best, now_s
        return best

    def cost(self, x: float, y: float, yaw: float, speed: float, course: float, speed_c: float,
             w_max: float, a_max: float, targets: Sequence[Target], broken: bool,
             land_distance: Optional[Callable[[float, float], float]] = None) -> float:
        """
        Return max_i max_t of the hazard of one behaviour, and its land cost.

        The own track is the unicycle turning at ``w_max`` to ``course`` and changing speed
        at ``a_max`` to ``speed_c``, in steps of ``step_s``; each target keeps its velocity.
        """
        p = self.params
        h, n = p.step_s, int(round(p.horizon_s / p.step_s))
        hazard = p.kappa if broken else 0.0
        worst_land = 0.0
        for k in range(1, n + 1):
            err = wrap_to_pi(course - yaw)
            yaw += max(-w_max * h, min(w_max * h, err))
            speed += max(-a_max * h, min(a_max * h, speed_c - speed))
            x += speed * math.cos(yaw) * h
            y += speed * math.sin(yaw) * h
            t = k * h
            vx, vy = speed * math.cos(yaw), speed * math.sin(yaw)
            for tg in targets:
                d = math.hypot(tg.x + tg.vx * t - x, tg.y + tg.vy * t - y) - tg.clearance_m
                if d > p.d_safe_m:
                    continue
                r = (p.d_safe_m / max(d, 1e-3)) ** p.q / t ** p.p
                c = p.k_coll * ((vx - tg.vx) ** 2 + (vy - tg.vy) ** 2)
                hazard = max(hazard, c * r + (p.kappa if broken else 0.0))
            if land_distance is not None and k % 5 == 0:
                d_land = land_distance(x, y)
                if d_land < p.d_land_m:
                    worst_land = max(worst_land, (p.d_land_m / max(d_land, 1.0)) ** 2)
        return hazard + p.k_land * worst_land
