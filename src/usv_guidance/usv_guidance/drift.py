"""
The own drift from the navigation track: velocity over ground less velocity through the water.

Beyond the paper, whose unicycle sails still water. A vessel in a current (or leeway in wind,
or a hull crabbing in a turn) moves over ground at its velocity through the water, heading
times log speed, plus a drift. What the guidance reports of itself (``UsvState``: position,
heading, speed through the water) holds both: the position moves over ground, heading and
speed are through the water. A prediction along heading at the log's speed then misses the
drift times the prediction's time (0.5 m/s over a 60 s encounter is 30 m, the guard's radius),
against obstacles that the radar tracks over ground.

The estimate, over a window of W seconds of the own track (samples t_k, p_k, psi_k, u_k):

    d = ((p_n - p_0) - sum_k u_k' (cos psi_k', sin psi_k') (t_{k+1} - t_k)) / (t_n - t_0),

with u_k' and psi_k' the mean speed and the mean heading (by the shorter way round) of a
step's two ends: the displacement over ground less the one through the water, over the
window. It is exact for a constant drift whatever the vessel does, but for the chord of a
step's arc (a relative error of (omega dt)^2 / 24 of the step's displacement). Until the
track spans W the estimate is (0, 0), the paper's assumption.

The window is a trade-off we choose per use (``GuidanceParams.drift_window_s``): the error
of a position fix enters divided by W. Under a GNSS-like Gauss-Markov error of sigma per
axis and correlation time tau, the estimate's error is sigma sqrt(2 (1 - exp(-W / tau))) / W
per axis: 0.035 m/s for sigma = 1.5 m, tau = 20 s and W = 60 s; and a drift that changes is
followed about W / 2 late.
"""

from collections import deque
import math
from typing import Deque, Tuple

from usv_msgs_py.geometry import wrap_to_pi

Vector = Tuple[float, float]


class DriftEstimator:
    """The own drift over a sliding window of the navigation track; see the module docstring."""

    def __init__(self, window_s: float) -> None:
        """
        Set up an empty track.

        :param window_s: W, the window [s] (> 0).
        :raises ValueError: ``window_s`` not a finite number > 0.
        """
        if not (isinstance(window_s, (int, float)) and math.isfinite(window_s)
                and window_s > 0.0):
            raise ValueError(f'window_s must be a finite number > 0, got {window_s!r}')
        self.window_s = float(window_s)
        # Per sample: time [s], position [m], heading [rad], log speed [m/s], and the
        # through-water displacement from the previous sample [m] (0 for the first).
        self._track: Deque[Tuple[float, float, float, float, float, float, float]] = deque()
        self._water = [0.0, 0.0]  # the through-water displacement over the track [m]
        self.drift: Vector = (0.0, 0.0)

    def update(self, t_s: float, x: float, y: float, yaw: float, speed: float) -> Vector:
        """
        Add a navigation sample and return the drift estimate (east, north) [m/s].

        A sample that is not finite, or not later than the newest, is skipped (the estimate
        stays as it was).
        """
        if not all(math.isfinite(v) for v in (t_s, x, y, yaw, speed)):
            return self.drift
        if not self._track:
            self._track.append((t_s, x, y, yaw, speed, 0.0, 0.0))
            return self.drift
        t_prev, _, _, yaw0, speed0 = self._track[-1][:5]
        if t_s <= t_prev:
            return self.drift
        dt = t_s - t_prev
        mean_yaw = yaw0 + 0.5 * wrap_to_pi(yaw - yaw0)
        mean_speed = 0.5 * (speed0 + speed)
        wx, wy = mean_speed * math.cos(mean_yaw) * dt, mean_speed * math.sin(mean_yaw) * dt
        self._track.append((t_s, x, y, yaw, speed, wx, wy))
        self._water[0] += wx
        self._water[1] += wy
        # The window starts at the newest sample at least W old (the newest sample itself
        # never is: W > 0, so the track keeps two).
        while self._track[1][0] <= t_s - self.window_s:
            self._track.popleft()
            self._water[0] -= self._track[0][5]
            self._water[1] -= self._track[0][6]
        t0, x0, y0 = self._track[0][:3]
        span = t_s - t0
        if span < self.window_s:
            return self.drift
        self.drift = ((x - x0 - self._water[0]) / span, (y - y0 - self._water[1]) / span)
        return self.drift
