"""
Target trackers beside the paper's cubic fit: a constant-velocity Kalman filter and an IMM.

Both keep the track interface of :class:`usv_guidance.prediction.ObstacleTrack` (``add``,
``motion``, ``predict``, ``last_time_s``, ``len``), so EAW's prediction, the guard and the
rule layer read them alike (guidance parameter ``prediction_model``: ``kf`` or ``imm``).

- ``kf``: the state (x, y, vx, vy) [m, m/s] with the white-noise acceleration model
  (Bar-Shalom, Li and Kirubarajan, *Estimation with Applications to Tracking and
  Navigation*, Wiley 2001, Section 6.3.2: discretized continuous white noise acceleration of
  spectral density q = ``accel_std``^2 [m^2/s^3]) and position measurements of standard
  deviation ``meas_std_m``. Its prediction is the straight line along the estimated velocity.
- ``imm``: the interacting multiple model estimator (same book, Section 11.6) of two models on
  the state (x, y, vx, vy, omega): constant velocity (omega held at 0 and not used) and the
  coordinated turn of unknown turn rate (an extended Kalman filter, Section 11.7.2: the
  turn-rate process noise ``turn_std`` [rad/s^1.5]), with the Markov switching probability
  ``switch_prob`` per second. Its prediction is the arc of the mixed speed, course and turn
  rate (:func:`usv_guidance.prediction.arc_points`).

A track is started by its first detection (at rest, with a position variance of
``meas_std_m``^2 and a velocity variance of ``(init_speed_std)^2``); detections out of order
or not finite are refused, as the cubic track does. The first ``MIN_UPDATES`` - 1 updates give
no prediction (the velocity is not known yet), as the cubic gives none before four points.
"""

import math
from typing import List, Optional

import numpy as np
from usv_guidance.prediction import arc_points, MAX_TURN_RATE_RADPS, Motion

MIN_UPDATES = 4
"""Detections a tracker needs before it predicts (as the cubic fit)."""
TRACKERS = ('kf', 'imm')
"""The trackers of :func:`make_track`."""


def _cv(dt: float) -> np.ndarray:
    f = np.eye(5)
    f[0, 2] = f[1, 3] = dt
    f[4, 4] = 0.0  # the CV model knows no turn
    return f


def _q_cv(dt: float, q: float) -> np.ndarray:
    """Return the white-noise-acceleration process noise of (x, y, vx, vy, omega)."""
    out = np.zeros((5, 5))
    a, b, c = dt ** 3 / 3.0, dt ** 2 / 2.0, dt
    for i, j in ((0, 2), (1, 3)):
        out[i, i], out[i, j], out[j, i], out[j, j] = q * a, q * b, q * b, q * c
    return out


def _ct(x: np.ndarray, dt: float):
    """Return the coordinated turn's next state and its Jacobian at x (x, y, vx, vy, w)."""
    px, py, vx, vy, w = x
    wt = w * dt
    if abs(w) < 1e-6:
        s_w, c_w = dt, 0.5 * w * dt * dt  # sin(wt)/w, (1 - cos(wt))/w to first order
        ds, dc = -w * dt ** 3 / 3.0, 0.5 * dt * dt  # their derivatives in w at w = 0
    else:
        s, c = math.sin(wt), math.cos(wt)
        s_w, c_w = s / w, (1.0 - c) / w
        ds = (dt * c - s_w) / w
        dc = (dt * s - c_w) / w
    s, c = math.sin(wt), math.cos(wt)
    nxt = np.array([px + s_w * vx - c_w * vy, py + c_w * vx + s_w * vy,
                    c * vx - s * vy, s * vx + c * vy, w])
    jac = np.eye(5)
    jac[0, 2], jac[0, 3], jac[1, 2], jac[1, 3] = s_w, -c_w, c_w, s_w
    jac[2, 2], jac[2, 3], jac[3, 2], jac[3, 3] = c, -s, s, c
    jac[0, 4] = ds * vx - dc * vy
    jac[1, 4] = dc * vx + ds * vy
    jac[2, 4] = -dt * (s * vx + c * vy)
    jac[3, 4] = dt * (c * vx - s * vy)
    return nxt, jac


_H = np.zeros((2, 5))
_H[0, 0] = _H[1, 1] = 1.0


class KalmanTrack:
    """One obstacle's track by a CV Kalman filter (``kf``) or the CV/CT IMM (``imm``)."""

    def __init__(self, obstacle_id: int, model: str = 'imm', meas_std_m: float = 1.0,
                 accel_std: float = 0.5, turn_std: float = 0.02, switch_prob: float = 0.05,
                 init_speed_std: float = 10.0) -> None:
        """Start empty; every parameter as the module docstring says."""
        if model not in TRACKERS:
            raise ValueError(f'tracker must be one of {TRACKERS}, got {model!r}')
        for name, v in (('meas_std_m', meas_std_m), ('accel_std', accel_std),
                        ('turn_std', turn_std), ('init_speed_std', init_speed_std)):
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f'{name} must be a finite number > 0, got {v!r}')
        if not 0.0 <= switch_prob < 1.0:
            raise ValueError(f'switch_prob must be in [0, 1), got {switch_prob!r}')
        self.obstacle_id = int(obstacle_id)
        self.model = model
        self.r = np.eye(2) * meas_std_m ** 2
        self.q = accel_std ** 2
        self.q_w = turn_std ** 2
        self.switch = switch_prob
        self.init_speed_var = init_speed_std ** 2
        self._t = -math.inf
        self._n = 0
        self.x: List[np.ndarray] = []
        self.p: List[np.ndarray] = []
        self.mu = np.array([1.0]) if model == 'kf' else np.array([0.5, 0.5])
        self.last_nis = math.nan

    def __len__(self) -> int:
        """Return the number of detections taken."""
        return self._n

    @property
    def last_time_s(self) -> float:
        """Return the time of the newest detection [s] (-inf when empty)."""
        return self._t

    def _predict_one(self, k: int, x: np.ndarray, p: np.ndarray, dt: float):
        q = _q_cv(dt, self.q)
        if self.model == 'kf' or k == 0:
            f = _cv(dt)
            if self.model == 'kf':
                f[4, 4] = 1.0
            return f @ x, f @ p @ f.T + q
        nxt, jac = _ct(x, dt)
        q[4, 4] = self.q_w * dt
        return nxt, jac @ p @ jac.T + q

    def add(self, t_s: float, x: float, y: float) -> bool:
        """Take a detection at time ``t_s`` [s] of position (x, y) [m]; False if refused."""
        if not (math.isfinite(t_s) and math.isfinite(x) and math.isfinite(y)):
            return False
        if t_s <= self._t:
            return False
        z = np.array([x, y])
        if self._n == 0:
            x0 = np.array([x, y, 0.0, 0.0, 0.0])
            p0 = np.diag([self.r[0, 0], self.r[1, 1], self.init_speed_var,
                          self.init_speed_var, 0.0 if self.model == 'kf' else 0.1])
            self.x = [x0.copy() for _ in self.mu]
            self.p = [p0.copy() for _ in self.mu]
        else:
            self._update(t_s - self._t, z)
        self._t = t_s
        self._n += 1
        return True

    def _update(self, dt: float, z: np.ndarray) -> None:
        m = len(self.mu)
        if m > 1:  # IMM mixing (Bar-Shalom et al. 2001, Eq. 11.6.6-7)
            stay = (1.0 - self.switch) ** dt
            pi = np.array([[stay, 1.0 - stay], [1.0 - stay, stay]])
            c = pi.T @ self.mu
            w = (pi * self.mu[:, None]) / np.maximum(c[None, :], 1e-300)
            xs, ps = [], []
            for j in range(m):
                x0 = sum(w[i, j] * self.x[i] for i in range(m))
                p0 = sum(w[i, j] * (self.p[i] + np.outer(self.x[i] - x0, self.x[i] - x0))
                         for i in range(m))
                xs.append(x0)
                ps.append(p0)
        else:
            c, xs, ps = np.ones(1), self.x, self.p
        likes = np.zeros(m)
        nis = []
        for j in range(m):
            xp, pp = self._predict_one(j, xs[j], ps[j], dt)
            nu = z - _H @ xp
            s = _H @ pp @ _H.T + self.r
            s_inv = np.linalg.inv(s)
            k = pp @ _H.T @ s_inv
            self.x[j] = xp + k @ nu
            i_kh = np.eye(5) - k @ _H
            self.p[j] = i_kh @ pp @ i_kh.T + k @ self.r @ k.T  # Joseph form
            d2 = float(nu @ s_inv @ nu)
            nis.append(d2)
            likes[j] = math.exp(-0.5 * d2) / (2.0 * math.pi * math.sqrt(np.linalg.det(s)))
        mu = likes * c
        total = mu.sum()
        self.mu = mu / total if total > 0.0 and math.isfinite(total) else c / c.sum()
        self.last_nis = float(np.dot(self.mu, nis))

    def estimate(self):
        """Return the combined state (5,) and covariance (5, 5) (None when empty)."""
        if self._n == 0:
            return None
        x = sum(mu * x for mu, x in zip(self.mu, self.x))
        p = sum(mu * (p + np.outer(xi - x, xi - x)) for mu, xi, p in zip(self.mu, self.x, self.p))
        return x, p

    def motion(self) -> Optional[Motion]:
        """Return the estimated motion at the newest detection, or None when empty."""
        est = self.estimate()
        if est is None:
            return None
        x = est[0]
        w = 0.0 if self.model == 'kf' else float(self.mu[1] * self.x[1][4])
        w = min(max(w, -MAX_TURN_RATE_RADPS), MAX_TURN_RATE_RADPS)
        return Motion(float(x[0]), float(x[1]), float(x[2]), float(x[3]), w)

    def predict(self, delta_s_m: float, z_points: int,
                model: Optional[str] = None) -> Optional[np.ndarray]:
        """
        Return Z points (Z, 2) along the next Delta s metres of the estimated motion.

        None before MIN_UPDATES detections or for an obstacle at rest (under 1 cm/s).
        """
        if self._n < MIN_UPDATES:
            return None
        m = self.motion()
        speed = math.hypot(m.vx, m.vy)
        if not math.isfinite(speed) or speed < 1e-2:
            return None
        stations = delta_s_m * np.arange(1, int(z_points) + 1) / int(z_points)
        out = arc_points(m.x, m.y, math.atan2(m.vy, m.vx), m.turn_rate, speed, stations)
        return out if np.isfinite(out).all() else None
