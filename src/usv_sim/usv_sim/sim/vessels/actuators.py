"""What a vessel's thrusters can give: saturation, rate (first-order lag) and allocation."""

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np


@dataclass(frozen=True)
class TwinPropellers:
    """
    Two fixed propellers, port and starboard, each thrust k |n| n of its shaft speed n.

    :ivar k_pos: thrust coefficient ahead [N s^2/rad^2]. :ivar k_neg: astern.
    :ivar n_max: largest shaft speed ahead [rad/s]. :ivar n_min: astern (< 0).
    :ivar lever_m: each propeller's distance from the centre line [m].
    :ivar time_constant_s: the shaft's first-order response n_dot = (n_c - n) / T_n [s].
    """

    k_pos: float
    k_neg: float
    n_max: float
    n_min: float
    lever_m: float
    time_constant_s: float

    @property
    def surge_range_n(self) -> Tuple[float, float]:
        """Return the (astern, ahead) surge force of both propellers at their limits [N]."""
        return (2.0 * self.k_neg * self.n_min * abs(self.n_min),
                2.0 * self.k_pos * self.n_max * self.n_max)

    @property
    def moment_max_nm(self) -> float:
        """Return the largest yaw moment: one propeller full ahead, the other astern [N m]."""
        return self.lever_m * (self.thrust(self.n_max) - self.thrust(self.n_min))

    def thrust(self, n: float) -> float:
        """Return one propeller's thrust [N] at shaft speed n [rad/s] (saturated)."""
        n = min(max(n, self.n_min), self.n_max)
        return (self.k_pos if n > 0.0 else self.k_neg) * n * abs(n)

    def allocate(self, tau_x: float, tau_n: float) -> Tuple[float, float]:
        """
        Return the shaft speeds (port, starboard) [rad/s] for surge force and yaw moment.

        tau_x = T_p + T_s, tau_n = l (T_s - T_p) (yaw positive to port, REP 103); each
        thrust then set by the inverse of k |n| n, and saturated. Where the moment needs more
        than the propellers give beside the surge force, the moment wins (a heading is kept
        at the cost of speed, as an autopilot's priority would have it).
        """
        hi = self.k_pos * self.n_max ** 2
        lo = self.k_neg * self.n_min * abs(self.n_min)
        diff = tau_n / self.lever_m  # T_s - T_p
        diff = min(max(diff, lo - hi), hi - lo)
        mean_lo, mean_hi = lo + abs(diff) / 2.0, hi - abs(diff) / 2.0
        mean = min(max(tau_x / 2.0, mean_lo), mean_hi)
        return self._shaft(mean - diff / 2.0), self._shaft(mean + diff / 2.0)

    def _shaft(self, t: float) -> float:
        k = self.k_pos if t > 0.0 else self.k_neg
        n = math.copysign(math.sqrt(abs(t) / k), t)
        return min(max(n, self.n_min), self.n_max)

    def forces(self, shafts: np.ndarray) -> np.ndarray:
        """Return (X, Y, N) [N, N, N m] of the actual shaft speeds (port, starboard)."""
        tp, ts = self.thrust(float(shafts[0])), self.thrust(float(shafts[1]))
        return np.array([tp + ts, 0.0, self.lever_m * (ts - tp)])

    def start(self) -> np.ndarray:
        """Return the actuator state at rest (both shafts stopped)."""
        return np.zeros(2)

    def command(self, tau_x: float, tau_n: float) -> np.ndarray:
        """Return the commanded actuator state for (tau_x, tau_n)."""
        return np.array(self.allocate(tau_x, tau_n))


@dataclass(frozen=True)
class GeneralizedForces:
    """
    Thrusters reduced to a surge force and a yaw moment, each saturated, with a first-order lag.

    :ivar x_min_n: :ivar x_max_n: the surge force's range [N].
    :ivar n_max_nm: the yaw moment's magnitude [N m].
    :ivar time_constant_s: each force's first-order response [s].
    """

    x_min_n: float
    x_max_n: float
    n_max_nm: float
    time_constant_s: float

    @property
    def surge_range_n(self) -> Tuple[float, float]:
        """Return the (astern, ahead) surge force [N]."""
        return (self.x_min_n, self.x_max_n)

    @property
    def moment_max_nm(self) -> float:
        """Return the largest yaw moment [N m]."""
        return self.n_max_nm

    def start(self) -> np.ndarray:
        """Return the actuator state at rest (no force)."""
        return np.zeros(2)

    def command(self, tau_x: float, tau_n: float) -> np.ndarray:
        """Return the commanded (surge force, yaw moment), saturated."""
        return np.array([min(max(tau_x, self.x_min_n), self.x_max_n),
                         min(max(tau_n, -self.n_max_nm), self.n_max_nm)])

    def forces(self, state: np.ndarray) -> np.ndarray:
        """Return (X, Y, N) of the actuator state."""
        return np.array([float(state[0]), 0.0, float(state[1])])


def lag(state: np.ndarray, target: np.ndarray, time_constant_s: float,
        dt_s: float) -> np.ndarray:
    """Return a first-order lag's state ``dt_s`` later toward a held ``target`` (exact)."""
    if time_constant_s <= 0.0:
        return np.array(target, dtype=float)
    return target + (state - target) * math.exp(-dt_s / time_constant_s)
