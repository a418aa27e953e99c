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

from collections import deque
import math
from typing import Deque, Optional, Tuple

import numpy as np

_SAMPLES = 96


class ObstacleTrack:
    """Detections of one moving obstacle, oldest first; out-of-order ones are refused."""

    def __init__(self, obstacle_id: int, window: int = 20) -> None:
        """Keep at most ``window`` detections (>= 4 for a cubic)."""
        if window < 4:
            raise ValueError(f'a cubic fit needs a window of >= 4 detections, got {window}')
        self.obstacle_id = int(obstacle_id)
        self._points: Deque[Tuple[float, float, float]] = deque(maxlen=int(window))

    def __len__(self) -> int:
        """Return the number of detections held."""
        return len(self._points)

    @property
    def last_time_s(self) -> float:
        """Time of the newest detection [s] (-inf when empty)."""
        return self._points[-1][0] if self._points else -math.inf

    def add(self, t_s: float, x: float, y: float) -> bool:
        """
        Append a detection at time ``t_s`` [s] and position (x, y) [m].

        :returns: False (and nothing stored) for a non-finite value or a time not after the
            newest detection.
        """
        if not (math.isfinite(t_s) and math.isfinite(x) and math.isfinite(y)):
            return False
        if self._points and t_s <= self._points[-1][0]:
            return False
        self._points.append((float(t_s), float(x), float(y)))
        return True

    def predict(self, delta_s_m: float, z_points: int) -> Optional[np.ndarray]:
        """
        Return the Z predicted points m_{k,1..Z} (shape (Z, 2)) along the next Delta s metres.

        :returns: None with fewer than four detections or an obstacle at rest (speed below
            1 cm/s), when no direction of travel can be told.
        """
        if len(self._points) < 4:
            return None
        data = np.asarray(self._points)
        t_last = data[-1, 0]
        span = t_last - data[0, 0]
        tau = (data[:, 0] - t_last) / span
        vander = np.vander(tau, 4, increasing=True)
        coef, *_ = np.linalg.lstsq(vander, data[:, 1:], rcond=None)
        velocity = coef[1] / span
        speed = math.hypot(velocity[0], velocity[1])
        if not math.isfinite(speed) or speed < 1e-2:
            return None
        # Sample the extrapolated cubic over twice the constant-speed horizon, then take the
        # arc-length stations z * Delta s / Z on it (clamped to the end if it falls short).
        horizon = 2.0 * delta_s_m / speed / span
        s = np.linspace(0.0, horizon, _SAMPLES)
        curve = np.vander(s, 4, increasing=True) @ coef
        steps = np.hypot(np.diff(curve[:, 0]), np.diff(curve[:, 1]))
        arc = np.concatenate(([0.0], np.cumsum(steps)))
        stations = delta_s_m * np.arange(1, int(z_points) + 1) / int(z_points)
        x = np.interp(stations, arc, curve[:, 0])
        y = np.interp(stations, arc, curve[:, 1])
        out = np.stack([x, y], axis=1)
        return out if np.isfinite(out).all() else None
