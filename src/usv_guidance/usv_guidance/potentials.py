"""
The artificial potentials of Eqs. (5)-(8) and their analytic gradients with respect to r_i.

Every function takes the USV position ``r`` (shape (2,)) and the other points (shape (k, 2)),
and returns
``(U, grad_r U)``; the force is ``F = -grad U`` (Eq. (10) is loose with signs; we use the
gradient descent convention throughout).

Distances are floored at ``RHO_MIN_M`` so that coincident points give a large, finite force
(the paper assumes all distances non-zero at the start; a simulation must not produce NaN).
"""

from typing import Tuple

import numpy as np

RHO_MIN_M = 1e-3


def _offsets(r: np.ndarray, others: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    diff = r - others
    rho = np.sqrt(np.einsum('ij,ij->i', diff, diff))
    small = rho < RHO_MIN_M
    if small.any():
        # A coincident pair gets a fixed direction (east) and the floor distance.
        diff = diff.copy()
        diff[small] = (RHO_MIN_M, 0.0)
        rho = np.where(small, RHO_MIN_M, rho)
    return diff, rho


def inter_usv(r: np.ndarray, others: np.ndarray, eta_11: float, eta_12: float,
              d_ij: float) -> Tuple[float, np.ndarray]:
    """
    Inter-USV potential of Eq. (5), summed over ``others``.

    U = 1/2 eta_11 (ln rho + d_ij / rho) + 1/2 eta_12 (rho - d_ij)^2, rho = ||r_i - r_j||;
    dU/drho = 1/2 eta_11 (1/rho - d_ij/rho^2) + eta_12 (rho - d_ij), zero at rho = d_ij.
    """
    if len(others) == 0:
        return 0.0, np.zeros(2)
    diff, rho = _offsets(r, others)
    u = 0.5 * eta_11 * (np.log(rho) + d_ij / rho) + 0.5 * eta_12 * (rho - d_ij) ** 2
    du = 0.5 * eta_11 * (1.0 / rho - d_ij / rho ** 2) + eta_12 * (rho - d_ij)
    grad = (du / rho)[:, None] * diff
    return float(u.sum()), grad.sum(axis=0)


def waypoint_attraction(r: np.ndarray, waypoint: np.ndarray,
                        eta_2: float) -> Tuple[float, np.ndarray]:
    """Waypoint attraction of Eq. (6): U = 1/2 eta_2 ||r_h - w_p||^2, grad = eta_2 (r - w)."""
    diff = r - waypoint
    return float(0.5 * eta_2 * diff @ diff), eta_2 * diff


def moving_repulsion(r: np.ndarray, points: np.ndarray, weights: np.ndarray, eta_3: float,
                     d_repel: float) -> Tuple[float, np.ndarray]:
    """
    Moving-obstacle repulsion of Eq. (7), the weighted sum over the obstacle's points.

    U = sum_z 1/2 w_z eta_3 (d_repel - rho_z)^2 for 0 < rho_z <= d_repel (0 beyond), with
    w_z = a p^(z-1) for EAW (the points are m_{k,0} .. m_{k,Z}), w_s for AW (one point) and 1
    for the unweighted field. grad = -w_z eta_3 (d_repel - rho_z) (r - m_z) / rho_z.
    """
    if len(points) == 0:
        return 0.0, np.zeros(2)
    diff, rho = _offsets(r, points)
    gap = np.maximum(d_repel - rho, 0.0)
    u = 0.5 * weights * eta_3 * gap ** 2
    grad = (-(weights * eta_3 * gap) / rho)[:, None] * diff
    return float(u.sum()), grad.sum(axis=0)


def static_repulsion(r: np.ndarray, points: np.ndarray, eta_4: float,
                     d_io: float) -> Tuple[float, np.ndarray]:
    """
    Static-obstacle repulsion of Eq. (8), summed over the land points o_l within d_io.

    U = 1/2 eta_4 (1/rho - 1/d_io)^2 for rho <= d_io (0 beyond);
    grad = -eta_4 (1/rho - 1/d_io) / rho^2 * (r - o) / rho.
    """
    if len(points) == 0:
        return 0.0, np.zeros(2)
    diff, rho = _offsets(r, points)
    gap = np.maximum(1.0 / rho - 1.0 / d_io, 0.0)
    u = 0.5 * eta_4 * gap ** 2
    grad = (-eta_4 * gap / rho ** 3)[:, None] * diff
    return float(u.sum()), grad.sum(axis=0)
