"""
The artificial potentials of Eqs. (5)-(8) and their analytic gradients with respect to r_i.

Two forms of each: a scalar core (``*_terms``), plain Python over a few points, which the
guidance step calls (a step sums a handful of points, where numpy's per-call overhead would
dominate), and an array form taking ``r`` (shape (2,)) and the other points (shape (k, 2)),
returning ``(U, grad_r U)`` as a numpy vector, which the tests check against central finite
differences. The force is ``F = -grad U`` (Eq. (10) is loose with signs; we use the gradient
descent convention throughout).

Distances are floored at ``RHO_MIN_M`` so that coincident points give a large, finite force
(the paper assumes all distances non-zero at the start; a simulation must not produce NaN);
a coincident pair gets a fixed direction (east).
"""

import math
from typing import Iterable, Sequence, Tuple

import numpy as np

RHO_MIN_M = 1e-3

Terms = Tuple[float, float, float]


def _offset(x: float, y: float, ox: float, oy: float) -> Tuple[float, float, float]:
    dx, dy = x - ox, y - oy
    rho = math.sqrt(dx * dx + dy * dy)
    if rho < RHO_MIN_M:
        return RHO_MIN_M, 0.0, RHO_MIN_M
    return dx, dy, rho


def inter_usv_terms(x: float, y: float, others: Iterable[Sequence[float]], eta_11: float,
                    eta_12: float, d_ij: float) -> Terms:
    """
    Inter-USV potential of Eq. (5) summed over ``others``: (U, dU/dx, dU/dy).

    U = 1/2 eta_11 (ln rho + d_ij / rho) + 1/2 eta_12 (rho - d_ij)^2, rho = ||r_i - r_j||;
    dU/drho = 1/2 eta_11 (1/rho - d_ij/rho^2) + eta_12 (rho - d_ij), zero at rho = d_ij.
    """
    u = gx = gy = 0.0
    for ox, oy in others:
        dx, dy, rho = _offset(x, y, ox, oy)
        u += 0.5 * eta_11 * (math.log(rho) + d_ij / rho) + 0.5 * eta_12 * (rho - d_ij) ** 2
        k = (0.5 * eta_11 * (1.0 / rho - d_ij / (rho * rho)) + eta_12 * (rho - d_ij)) / rho
        gx += k * dx
        gy += k * dy
    return u, gx, gy


def closest_offset(dx: float, dy: float, dvx: float, dvy: float,
                   horizon_s: float) -> Tuple[float, float]:
    """
    Return the offset r_i - r_j [m] at the pair's closest approach within ``horizon_s`` [s].

    Both move at constant velocity, (dvx, dvy) = v_i - v_j [m/s]: the offset at time
    t* = clip(-(r . v) / |v|^2, 0, horizon_s), the present one for a pair that is opening or
    at rest relative to each other (t* = 0) or with no horizon.
    """
    vv = dvx * dvx + dvy * dvy
    if horizon_s <= 0.0 or vv <= 0.0:
        return dx, dy
    t = min(max(-(dx * dvx + dy * dvy) / vv, 0.0), horizon_s)
    return dx + t * dvx, dy + t * dvy


def waypoint_terms(x: float, y: float, wx: float, wy: float, eta_2: float) -> Terms:
    """Waypoint attraction of Eq. (6): U = 1/2 eta_2 ||r_h - w_p||^2, grad = eta_2 (r - w)."""
    dx, dy = x - wx, y - wy
    return 0.5 * eta_2 * (dx * dx + dy * dy), eta_2 * dx, eta_2 * dy


def moving_terms(x: float, y: float, points: Iterable[Sequence[float]],
                 weights: Iterable[float], eta_3: float, d_repel: float,
                 clearance: float = 0.0) -> Terms:
    """
    Moving-obstacle repulsion of Eq. (7), the weighted sum over the obstacle's points.

    U = sum_z 1/2 w_z eta_3 (d_repel - rho_z)^2 for 0 < rho_z <= d_repel (0 beyond), with
    w_z = a p^(z-1) for EAW (the points are m_{k,0} .. m_{k,Z}), w_s for AW (one point) and 1
    for the unweighted field. grad = -w_z eta_3 (d_repel - rho_z) (r - m_z) / |r - m_z|.

    Ship-sized obstacles (beyond the paper, whose vessels are points): rho_z is the distance
    between the hulls, the centre distance less ``clearance`` (the sum of the two hull
    radii [m]); the force still points away from the obstacle's centre. ``clearance`` 0 is
    the paper's field exactly.
    """
    u = gx = gy = 0.0
    for (ox, oy), w in zip(points, weights):
        dx, dy, rho = _offset(x, y, ox, oy)
        if rho - clearance >= d_repel:
            continue
        gap = d_repel - (rho - clearance)
        u += 0.5 * w * eta_3 * gap * gap
        k = -w * eta_3 * gap / rho
        gx += k * dx
        gy += k * dy
    return u, gx, gy


def static_terms(x: float, y: float, points: Iterable[Sequence[float]], eta_4: float,
                 d_io: float) -> Terms:
    """
    Static-obstacle repulsion of Eq. (8), summed over the land points o_l within d_io.

    U = 1/2 eta_4 (1/rho - 1/d_io)^2 for rho <= d_io (0 beyond);
    grad = -eta_4 (1/rho - 1/d_io) / rho^2 * (r - o) / rho.
    """
    u = gx = gy = 0.0
    for ox, oy in points:
        dx, dy, rho = _offset(x, y, ox, oy)
        gap = 1.0 / rho - 1.0 / d_io
        if gap <= 0.0:
            continue
        u += 0.5 * eta_4 * gap * gap
        k = -eta_4 * gap / (rho * rho * rho)
        gx += k * dx
        gy += k * dy
    return u, gx, gy


def _array(terms: Terms) -> Tuple[float, np.ndarray]:
    return terms[0], np.array([terms[1], terms[2]])


def inter_usv(r: np.ndarray, others: np.ndarray, eta_11: float, eta_12: float,
              d_ij: float) -> Tuple[float, np.ndarray]:
    """Eq. (5), array form: (U, grad_r U) summed over ``others`` (k, 2)."""
    return _array(inter_usv_terms(float(r[0]), float(r[1]), np.asarray(others).tolist(),
                                  eta_11, eta_12, d_ij))


def waypoint_attraction(r: np.ndarray, waypoint: np.ndarray,
                        eta_2: float) -> Tuple[float, np.ndarray]:
    """Eq. (6), array form: (U, grad_r U)."""
    return _array(waypoint_terms(float(r[0]), float(r[1]), float(waypoint[0]),
                                 float(waypoint[1]), eta_2))


def moving_repulsion(r: np.ndarray, points: np.ndarray, weights: np.ndarray, eta_3: float,
                     d_repel: float, clearance: float = 0.0) -> Tuple[float, np.ndarray]:
    """Eq. (7), array form: (U, grad_r U) of weighted points (k, 2)."""
    return _array(moving_terms(float(r[0]), float(r[1]), np.asarray(points).tolist(),
                               np.asarray(weights).tolist(), eta_3, d_repel, clearance))


def static_repulsion(r: np.ndarray, points: np.ndarray, eta_4: float,
                     d_io: float) -> Tuple[float, np.ndarray]:
    """Eq. (8), array form: (U, grad_r U) summed over land points (k, 2)."""
    return _array(static_terms(float(r[0]), float(r[1]), np.asarray(points).tolist(), eta_4,
                               d_io))


def team_equilibrium(n: int, d_ij: float, eta_11: float, eta_12: float) -> np.ndarray:
    """
    Return n points (n, 2) [m] at rest under Eq. (5) summed over all pairs, centred.

    The paper's field pulls every pair toward d_ij, which n > 3 points cannot all keep: the
    nearest pairs settle closer (six at d_ij = 35 m: 24.9 m). Every vessel is one point of
    the sum (the leader, which feels no Eq. (5), is where the followers' rest puts it). Two
    deterministic starts, the regular n-gon of side d_ij and the (n-1)-gon round a centre
    point, each descended by BFGS with the analytic gradient: the rest point of the lower
    potential is returned (a local minimum; the least of all is not guaranteed).
    """
    from scipy.optimize import minimize

    if n < 2:
        return np.zeros((max(n, 0), 2))

    def energy(z: np.ndarray) -> Tuple[float, np.ndarray]:
        p = z.reshape(n, 2)
        u, g = 0.0, np.zeros((n, 2))
        for i in range(n):
            others = np.delete(p, i, axis=0)
            ui, gi = inter_usv(p[i], others, eta_11, eta_12, d_ij)
            u += 0.5 * ui  # each pair counted from both ends
            g[i] = gi
        return u, g.ravel()

    def polygon(k: int) -> np.ndarray:
        a = 2.0 * math.pi * np.arange(k) / k
        r = d_ij / (2.0 * math.sin(math.pi / k)) if k > 1 else 0.0
        return np.column_stack([r * np.cos(a), r * np.sin(a)])

    starts = [polygon(n)]
    if n > 3:
        starts.append(np.vstack([polygon(n - 1), [[0.0, 0.0]]]))
    best = min((minimize(energy, s.ravel(), jac=True, method='BFGS',
                         options={'gtol': 1e-9, 'maxiter': 2000}) for s in starts),
               key=lambda r: r.fun)
    p = best.x.reshape(n, 2)
    return p - p.mean(axis=0)
