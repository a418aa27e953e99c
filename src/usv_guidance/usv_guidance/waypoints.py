"""
The leader's waypoint following: switching, and the lookahead LOS point (Section 3, Eq. (6)).

Section 3: the waypoints "are used to generate reference heading for guidance using the
line-of-sight (LOS) method". We use Fossen's lookahead LOS (Handbook of Marine Craft
Hydrodynamics and Motion Control, 2011, Sec. 10.3.2): the LOS point lies the lookahead distance
Delta along the path ahead of the leader's projection on its current segment w_{p-1} w_p
(continuing onto the following segments, and stopping at the goal). Eq. (6) then attracts the
leader to the LOS point instead of to w_p itself, so its direction is the LOS reference heading
chi_p + atan(-e / Delta) and its size eta_2 sqrt(Delta^2 + e^2) depends on the cross-track
error e only, not on how far the next waypoint is.

The target waypoint advances to the following
waypoint when the leader comes inside the acceptance radius of w_p, or when it has passed w_p
along the segment (its projection on the segment w_{p-1} w_p lies beyond w_p), so a leader
pushed wide by an obstacle does not circle back to a waypoint it has already passed. The goal
(the last waypoint) is reached only inside the acceptance radius.
"""

import math
from typing import Tuple

from usv_msgs_py.domain import WaypointPath


class WaypointTracker:
    """Index of the next waypoint of a path, advanced by :meth:`update`."""

    def __init__(self, path: WaypointPath, acceptance_radius_m: float) -> None:
        """Start at the path's second point (the first is the start)."""
        self.points = path.points
        self.radius = float(acceptance_radius_m)
        self.index = 1

    @property
    def target(self) -> Tuple[float, float]:
        """Return the next waypoint w_p (x, y) [m]."""
        return self.points[self.index]

    @property
    def last(self) -> int:
        """Return the index of the goal."""
        return len(self.points) - 1

    def _passed(self, x: float, y: float) -> bool:
        (ax, ay), (bx, by) = self.points[self.index - 1], self.points[self.index]
        sx, sy = bx - ax, by - ay
        length2 = sx * sx + sy * sy
        return length2 > 0.0 and ((x - ax) * sx + (y - ay) * sy) / length2 >= 1.0

    def update(self, x: float, y: float) -> int:
        """Advance past every waypoint reached or passed from position (x, y) [m]."""
        while self.index < self.last:
            tx, ty = self.target
            if math.hypot(x - tx, y - ty) <= self.radius or self._passed(x, y):
                self.index += 1
            else:
                break
        return self.index

    def los_point(self, x: float, y: float, lookahead_m: float) -> Tuple[float, float]:
        """
        Return the LOS point (x, y) [m]: ``lookahead_m`` along the path past the projection.

        Call :meth:`update` first so the current segment is the right one.
        """
        (ax, ay), (bx, by) = self.points[self.index - 1], self.points[self.index]
        sx, sy = bx - ax, by - ay
        length = math.hypot(sx, sy)
        if length == 0.0:
            return (bx, by)
        t = min(max(((x - ax) * sx + (y - ay) * sy) / (length * length), 0.0), 1.0)
        px, py = ax + t * sx, ay + t * sy
        remaining = lookahead_m
        k = self.index
        while True:
            ex, ey = self.points[k]
            left = math.hypot(ex - px, ey - py)
            if remaining <= left or k == self.last:
                if left == 0.0 or remaining >= left:
                    return (ex, ey)
                f = remaining / left
                return (px + f * (ex - px), py + f * (ey - py))
            remaining -= left
            px, py = ex, ey
            k += 1

    def reached_goal(self, x: float, y: float) -> bool:
        """Return True when (x, y) is inside the acceptance radius of the goal."""
        gx, gy = self.points[-1]
        return math.hypot(x - gx, y - gy) <= self.radius
