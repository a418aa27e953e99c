"""
Adaptive weight (Eq. (2)) and the diminishing series of repulsion weights (Eqs. (3), (4)).

The series sum, a choice the paper leaves open: Eq. (4) counts Z terms but Eq. (7) sums Z + 1
(z = 1 .. Z + 1: the obstacle's actual position m_{k,0} and the Z predicted points
m_{k,1..Z}). We follow Eq. (7): the series has **Z + 1 terms**, the first (weight
a = w_s / 2) on the actual position, and p in (0, 1) solves

    a (1 - p^(Z+1)) / (1 - p) = w_s,  i.e.  p + p^2 + ... + p^Z = 1,

so the Z + 1 weights a p^(z-1) are strictly decreasing and sum to w_s exactly as Eq. (4)
demands of the whole series. p does not depend on w_s (a is a fixed share of it), so it is
solved once per Z. Z >= 2 is needed: with Z = 1 the two weights would be equal (p = 1).

p is found by bisection to the last bit: the largest double at which the excess is not
positive. (Until 2026-12 it came from SciPy's brentq, which lands on either neighbour of the
root; for the default Z = 5 that was this same double, so every result stands. Importing
``scipy.optimize`` cost each guidance process about 0.25 s of CPU at start-up.)
"""

from functools import lru_cache
import math

import numpy as np


def adaptive_weight(d_m: float, t_r_s: float, k_w: float = 0.2) -> float:
    """
    Return w_s = exp(-K_w d_m / t_r), Eq. (2).

    :param d_m: distance from the USV to the detected moving obstacle [m], >= 0.
    :param t_r_s: maneuvering response time t_r [s], > 0.
    :param k_w: K_w [1/s] (paper: 0.2).
    :returns: w_s in (0, 1] (1 only at d_m = 0).
    """
    return math.exp(-k_w * max(d_m, 0.0) / t_r_s)


@lru_cache(maxsize=64)
def common_ratio(z_points: int) -> float:
    """Return p in (0, 1) with p + p^2 + ... + p^Z = 1 (series of Z + 1 terms, a = w_s/2)."""
    if z_points < 2:
        raise ValueError(f'Z must be >= 2 for a strictly diminishing series, got {z_points}')

    def excess(p: float) -> float:
        return sum(p ** k for k in range(1, z_points + 1)) - 1.0

    lo, hi = 0.5, 1.0  # excess(0.5) = -0.5 ** Z < 0 and excess(1) = Z - 1 > 0 for Z >= 2
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:  # lo and hi are neighbouring doubles
            return lo
        if excess(mid) > 0.0:
            hi = mid
        else:
            lo = mid


def series_weights(w_s: float, z_points: int) -> np.ndarray:
    """
    Return the Z + 1 weights a p^(z-1), z = 1 .. Z + 1, of Eqs. (3), (4), (7).

    :param w_s: adaptive weight of Eq. (2), the sum of the returned weights.
    :param z_points: Z, the number of predicted points.
    """
    return w_s * _unit_series(int(z_points))


@lru_cache(maxsize=64)
def _unit_series(z_points: int) -> np.ndarray:
    w = 0.5 * common_ratio(z_points) ** np.arange(z_points + 1)
    w.setflags(write=False)
    return w
