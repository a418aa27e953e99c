"""
The moving obstacle M_k of Section 4.1: a fast vessel at constant speed with a turn-rate limit.

Behaviours:

* ``straight``: heads for its goal G and holds that course (the robustness trials of
  Section 4.3: a start drawn from the region lambda, a straight line to G);
* ``erratic``: heads for G until any USV comes within ``trigger_range_m`` of it (the team's
  detection range), then, once per run, makes a sudden turn of ``turn_rad`` (positive to port,
  i.e. counter-clockwise) across the team's path at its full turn rate, holds the new course for
  ``hold_s`` seconds and turns back to its original heading (the red path of Figure 4);
* ``swerve`` (beyond the paper): the same turn, held ``hold_s``, then the opposite turn held
  ``hold_s`` as long, so it comes back to its original lane, then its original heading: a
  short swerve that returns;
* ``zigzag`` (beyond the paper): once triggered it alternates between base + turn_rad and
  base - turn_rad, holding each ``hold_s`` (the first leg half as long, so the zig-zag stays
  about its lane), until the run ends.

Steering: the turn rate is ``sat(target_error / dt, max_turn_rate)``, so a heading change
happens as fast as the obstacle can turn and settles exactly. Speed is constant (8 m/s in the
paper), the turn-rate limit 1.4 rad/s.
"""

from dataclasses import dataclass
import math
from typing import Iterable, Tuple

from usv_msgs_py.domain import UsvState
from usv_msgs_py.geometry import wrap_to_pi

BEHAVIORS = ('straight', 'erratic', 'swerve', 'zigzag')


@dataclass(frozen=True)
class ObstacleConfig:
    """
    One moving obstacle of a scenario.

    :ivar obstacle_id: k.
    :ivar start: (x, y) [m].
    :ivar goal: (x, y) G [m]; the initial heading points at it.
    :ivar speed_mps: constant speed [m/s] (paper: 8).
    :ivar max_turn_rate_radps: turn-rate limit [rad/s] (paper: 1.4).
    :ivar behavior: one of :data:`BEHAVIORS`.
    :ivar turn_rad: the erratic turn, counter-clockwise positive [rad].
    :ivar hold_s: time the erratic course is held before turning back [s].
    :ivar trigger_range_m: the erratic turn starts when a USV is this close [m].
    """

    obstacle_id: int
    start: Tuple[float, float]
    goal: Tuple[float, float]
    speed_mps: float = 8.0
    max_turn_rate_radps: float = 1.4
    behavior: str = 'erratic'
    turn_rad: float = 0.8
    hold_s: float = 8.0
    trigger_range_m: float = 200.0


class MovingObstacle:
    """State and behaviour of one moving obstacle; :meth:`step` advances it."""

    def __init__(self, config: ObstacleConfig, start_ns: int = 0) -> None:
        """Place the obstacle at its start, heading for its goal."""
        self.config = config
        x, y = config.start
        gx, gy = config.goal
        self.base_heading = math.atan2(gy - y, gx - x)
        self.state = UsvState(x=float(x), y=float(y), yaw=self.base_heading,
                              speed=config.speed_mps, yaw_rate=0.0, stamp_ns=start_ns)
        self.phase = 'cruise'
        self.triggered_at_ns = -1
        self._phase_started_ns = start_ns

    @property
    def obstacle_id(self) -> int:
        """k."""
        return self.config.obstacle_id

    def _target_heading(self) -> float:
        if self.phase in ('turn', 'zig'):
            return self.base_heading + self.config.turn_rad
        if self.phase in ('back', 'zag'):
            return self.base_heading - self.config.turn_rad
        return self.base_heading

    def _advance_phase(self, now: int) -> None:
        """Move to the next phase once the present one has been held long enough."""
        c = self.config
        held = (now - self._phase_started_ns) * 1e-9
        first_leg = self.phase == 'zig' and self._phase_started_ns == self.triggered_at_ns
        hold = 0.5 * c.hold_s if first_leg else c.hold_s
        if held < hold:
            return
        following = {'erratic': {'turn': 'return'}, 'swerve': {'turn': 'back', 'back': 'return'},
                     'zigzag': {'zig': 'zag', 'zag': 'zig'}}[c.behavior]
        if self.phase in following:
            self.phase, self._phase_started_ns = following[self.phase], now

    def step(self, usvs: Iterable[UsvState], dt_s: float, dt_ns: int) -> None:
        """Advance one step: trigger the maneuver on detection, steer, move."""
        c = self.config
        s = self.state
        now = s.stamp_ns
        if c.behavior != 'straight' and self.phase == 'cruise' and self.triggered_at_ns < 0:
            if any(math.hypot(u.x - s.x, u.y - s.y) <= c.trigger_range_m for u in usvs):
                self.phase = 'zig' if c.behavior == 'zigzag' else 'turn'
                self.triggered_at_ns = self._phase_started_ns = now
        if self.triggered_at_ns >= 0:
            self._advance_phase(now)
        error = wrap_to_pi(self._target_heading() - s.yaw)
        w = min(max(error / dt_s, -c.max_turn_rate_radps), c.max_turn_rate_radps)
        if self.phase == 'return' and abs(error) < 1e-9:
            self.phase = 'done'
        th1 = s.yaw + w * dt_s
        v = c.speed_mps
        if abs(w * dt_s) < 1e-6:
            mid = s.yaw + 0.5 * w * dt_s
            dx, dy = v * dt_s * math.cos(mid), v * dt_s * math.sin(mid)
        else:
            dx = v * (math.sin(th1) - math.sin(s.yaw)) / w
            dy = -v * (math.cos(th1) - math.cos(s.yaw)) / w
        self.state = UsvState(x=s.x + dx, y=s.y + dy, yaw=wrap_to_pi(th1), speed=v,
                              yaw_rate=w, stamp_ns=now + dt_ns)
