"""
The leader's waypoint following (LOS guidance style, Section 3.1 and Eq. (6)).

The leader is attracted to its next waypoint w_p. The target advances to the following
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

    def reached_goal(self, x: float, y: float) -> bool:
        """Return True when (x, y) is inside the acceptance radius of the goal."""
        gx, gy = self.points[-1]
        return math.hypot(x - gx, y - gy) <= self.radius
