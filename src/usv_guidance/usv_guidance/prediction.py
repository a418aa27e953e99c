"""
Moving-obstacle tracking and path prediction (Section 3.2.2 of the paper).

A track keeps the latest detections of one obstacle (by id). Detections start the track when
the obstacle enters the FOV (d_m <= d); those taken while it is between d_repel and d are the
initial training data, and every later detection refreshes the fit, so the prediction is
updated at every step as the paper asks.

Prediction: a least-squares cubic (third-order polynomial, the paper's choice; higher orders
overfit) of x(t) and y(t) over the last ``window`` detections, extrapolated forward until the
curve has covered the path distance Delta s, and Z points equidistant in arc length taken on it
(Z equidistant points under the paper's constant-speed assumption). Fewer than four detections
give no prediction (``None``), never an exception.
"""

from functools import lru_cache
import math
from typing import Optional, Tuple

import numpy as np

_SAMPLES = 64
_UNIT = np.linspace(0.0, 1.0, _SAMPLES)
_UNIT_VANDER = np.vander(_UNIT, 4, increasing=True)
_POWERS = np.arange(4)


@lru_cache(maxsize=256)
def _fit_operator(tau: Tuple[float, ...]) -> np.ndarray:
    """Return the least-squares operator (4, n) of a cubic in tau (normalized times)."""
    return np.linalg.pinv(np.vander(np.asarray(tau), 4, increasing=True))


class ObstacleTrack:
    """Detections of one moving obstacle, oldest first; out-of-order ones are refused."""

    def __init__(self, obstacle_id: int, window: int = 20) -> None:
        """Keep at most ``window`` detections (>= 4 for a cubic)."""
        if window < 4:
            raise ValueError(f'a cubic fit needs a window of >= 4 detections, got {window}')
        self.obstacle_id = int(obstacle_id)
        self._window = int(window)
        self._t = np.zeros(2 * self._window)
        self._xy = np.zeros((2 * self._window, 2))
        self._start = 0
        self._end = 0

    def __len__(self) -> int:
        """Return the number of detections held."""
        return self._end - self._start

    @property
    def last_time_s(self) -> float:
        """Return the time of the newest detection [s] (-inf when empty)."""
        return float(self._t[self._end - 1]) if self._end > self._start else -math.inf

    def add(self, t_s: float, x: float, y: float) -> bool:
        """
        Append a detection at time ``t_s`` [s] and position (x, y) [m].

        :returns: False (and nothing stored) for a non-finite value or a time not after the
            newest detection.
        """
        if not (math.isfinite(t_s) and math.isfinite(x) and math.isfinite(y)):
            return False
        if self._end > self._start and t_s <= self._t[self._end - 1]:
            return False
        if self._end == len(self._t):
            # Slide the window back to the front of the buffer (every `window` additions).
            keep = self._window - 1
            self._t[:keep] = self._t[self._end - keep:self._end]
            self._xy[:keep] = self._xy[self._end - keep:self._end]
            self._start, self._end = 0, keep
        self._t[self._end] = t_s
        self._xy[self._end] = (x, y)
        self._end += 1
        if self._end - self._start > self._window:
            self._start += 1
        return True

    def predict(self, delta_s_m: float, z_points: int) -> Optional[np.ndarray]:
        """
        Return the Z predicted points m_{k,1..Z} (shape (Z, 2)) along the next Delta s metres.

        :returns: None with fewer than four detections or an obstacle at rest (speed below
            1 cm/s), when no direction of travel can be told.
        """
        if len(self) < 4:
            return None
        t = self._t[self._start:self._end]
        t_last = t[-1]
        span = t_last - t[0]
        # Lockstep detections are evenly spaced, so the normalized times repeat and the
        # least-squares operator is computed once (rounding keeps the cache key stable).
        tau = tuple(np.round((t - t_last) / span, 12).tolist())
        coef = _fit_operator(tau) @ self._xy[self._start:self._end]
        velocity = coef[1] / span
        speed = math.hypot(velocity[0], velocity[1])
        if not math.isfinite(speed) or speed < 1e-2:
            return None
        # Sample the extrapolated cubic over twice the constant-speed horizon, then take the
        # arc-length stations z * Delta s / Z on it (clamped to the end if it falls short).
        horizon = 2.0 * delta_s_m / speed / span
        curve = _UNIT_VANDER @ (coef * (horizon ** _POWERS)[:, None])
        steps = np.hypot(np.diff(curve[:, 0]), np.diff(curve[:, 1]))
        arc = np.concatenate(([0.0], np.cumsum(steps)))
        stations = delta_s_m * np.arange(1, int(z_points) + 1) / int(z_points)
        out = np.stack([np.interp(stations, arc, curve[:, 0]),
                        np.interp(stations, arc, curve[:, 1])], axis=1)
        return out if np.isfinite(out).all() else None
