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

The cubic extrapolates far past its window (2 s of detections for 15 s of path at 8 m/s), and
during and after a turn its end swings widely. As an option (``model='ctr'``) the same fit
gives, at the newest detection, the speed, course and turn rate of the obstacle, and the
prediction follows the circular arc of constant speed and turn rate (a straight line when the
turn rate is zero): exact on straight runs and on steady turns, and bounded in curvature.
"""

from functools import lru_cache
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np

_SAMPLES = 64
_UNIT = np.linspace(0.0, 1.0, _SAMPLES)
_UNIT_VANDER = np.vander(_UNIT, 4, increasing=True)
_POWERS = np.arange(4)
MAX_TURN_RATE_RADPS = 2.0
"""The ``ctr`` model's turn rate is clipped to this [rad/s] (a fast vessel turns at ~1.4)."""


class Motion(NamedTuple):
    """An obstacle's motion at its newest detection: position [m], velocity [m/s], turn rate."""

    x: float
    y: float
    vx: float
    vy: float
    turn_rate: float


def arc_points(x: float, y: float, course: float, turn_rate: float, speed: float,
               stations: np.ndarray) -> np.ndarray:
    """
    Return the points (N, 2) at arc lengths ``stations`` [m] on a constant-turn-rate path.

    From (x, y) [m] on ``course`` [rad], turning at ``turn_rate`` [rad/s] at ``speed`` [m/s]
    (curvature turn_rate / speed); a straight line when the turn rate is (near) zero.
    """
    kappa = turn_rate / speed if speed > 0.0 else 0.0
    if abs(kappa) < 1e-9:
        return np.stack([x + stations * math.cos(course), y + stations * math.sin(course)], 1)
    th = course + kappa * stations
    return np.stack([x + (np.sin(th) - math.sin(course)) / kappa,
                     y - (np.cos(th) - math.cos(course)) / kappa], axis=1)


@lru_cache(maxsize=256)
def _fit_operator(tau: Tuple[float, ...]) -> np.ndarray:
    """Return the least-squares operator (4, n) of a cubic in tau (normalized times)."""
    return np.linalg.pinv(np.vander(np.asarray(tau), 4, increasing=True))


PREDICTION_MODELS = ('cubic', 'ctr')
"""The prediction models of :meth:`ObstacleTrack.predict`."""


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
        self._fitted: Optional[Tuple[int, np.ndarray, float]] = None
        self._added = 0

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
        self._added += 1
        if self._end - self._start > self._window:
            self._start += 1
        return True

    def _fit(self) -> Tuple[np.ndarray, float]:
        """Return the cubic's coefficients (4, 2) in normalized time and the window span [s]."""
        # One fit per detection: the prediction, the cut of Delta s and the guard share it.
        if self._fitted is not None and self._fitted[0] == self._added:
            return self._fitted[1], self._fitted[2]
        t = self._t[self._start:self._end]
        t_last = t[-1]
        span = t_last - t[0]
        # Lockstep detections are evenly spaced, so the normalized times repeat and the
        # least-squares operator is computed once (rounding keeps the cache key stable).
        tau = tuple(np.round((t - t_last) / span, 12).tolist())
        coef = _fit_operator(tau) @ self._xy[self._start:self._end]
        self._fitted = (self._added, coef, span)
        return coef, span

    def motion(self) -> Optional[Motion]:
        """
        Return the obstacle's motion at its newest detection, or None when the track is empty.

        Four or more detections: position, velocity and turn rate of the cubic fit at the
        newest time. Two or three: the last detection and the velocity between the last two,
        no turn. One: the detection at rest.
        """
        n = len(self)
        if n == 0:
            return None
        x, y = (float(v) for v in self._xy[self._end - 1])
        if n == 1:
            return Motion(x, y, 0.0, 0.0, 0.0)
        if n < 4:
            dt = float(self._t[self._end - 1] - self._t[self._end - 2])
            vx, vy = (self._xy[self._end - 1] - self._xy[self._end - 2]) / dt
            return Motion(x, y, float(vx), float(vy), 0.0)
        coef, span = self._fit()
        vx, vy = (float(v) for v in coef[1] / span)
        ax, ay = (float(v) for v in 2.0 * coef[2] / (span * span))
        speed2 = vx * vx + vy * vy
        w = (vx * ay - vy * ax) / speed2 if speed2 > 1e-4 else 0.0
        w = min(max(w, -MAX_TURN_RATE_RADPS), MAX_TURN_RATE_RADPS)
        return Motion(float(coef[0, 0]), float(coef[0, 1]), vx, vy, w)

    def predict(self, delta_s_m: float, z_points: int,
                model: str = 'cubic') -> Optional[np.ndarray]:
        """
        Return the Z predicted points m_{k,1..Z} (shape (Z, 2)) along the next Delta s metres.

        :param model: ``cubic`` (the paper's extrapolated cubic) or ``ctr`` (constant speed
            and turn rate from the fit at the newest detection).
        :returns: None with fewer than four detections or an obstacle at rest (speed below
            1 cm/s), when no direction of travel can be told.
        """
        if model not in PREDICTION_MODELS:
            raise ValueError(f'prediction model must be one of {PREDICTION_MODELS}, got '
                             f'{model!r}')
        if len(self) < 4:
            return None
        coef, span = self._fit()
        velocity = coef[1] / span
        speed = math.hypot(velocity[0], velocity[1])
        if not math.isfinite(speed) or speed < 1e-2:
            return None
        stations = delta_s_m * np.arange(1, int(z_points) + 1) / int(z_points)
        if model == 'ctr':
            m = self.motion()
            out = arc_points(m.x, m.y, math.atan2(m.vy, m.vx), m.turn_rate, speed, stations)
            return out if np.isfinite(out).all() else None
        # Sample the extrapolated cubic over twice the constant-speed horizon, then take the
        # arc-length stations z * Delta s / Z on it (clamped to the end if it falls short).
        horizon = 2.0 * delta_s_m / speed / span
        curve = _UNIT_VANDER @ (coef * (horizon ** _POWERS)[:, None])
        steps = np.hypot(np.diff(curve[:, 0]), np.diff(curve[:, 1]))
        arc = np.concatenate(([0.0], np.cumsum(steps)))
        out = np.stack([np.interp(stations, arc, curve[:, 0]),
                        np.interp(stations, arc, curve[:, 1])], axis=1)
        return out if np.isfinite(out).all() else None
