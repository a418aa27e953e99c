"""
Distances and directions with respect to a planned path polyline (cross-track error).

The cross-track error is the distance to the nearest point of the path, where the first segment
is extended backwards and the last one forwards as rays (as LOS guidance measures it against
the line of the current segment): a vessel waiting astern of the start in formation, or one
that overshoots the goal, is measured by its lateral offset, not by its distance to an end.
"""

import math
from typing import Tuple

import numpy as np


def project_to_polyline(points: np.ndarray,
                        polyline: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Project points onto a polyline.

    :param points: (N, 2) [m].
    :param polyline: (M, 2) [m], M >= 2.
    :returns: (distance (N,) [m] to the nearest point of the polyline, course (N,) [rad] of the
        segment holding that nearest point).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    a = polyline[:-1]
    seg = polyline[1:] - a
    length2 = np.einsum('ij,ij->i', seg, seg)
    length2 = np.where(length2 > 0.0, length2, 1.0)
    rel = pts[:, None, :] - a[None, :, :]
    lo = np.zeros(len(seg))
    hi = np.ones(len(seg))
    lo[0], hi[-1] = -np.inf, np.inf
    t = np.clip(np.einsum('nmj,mj->nm', rel, seg) / length2, lo, hi)
    nearest = a[None, :, :] + t[:, :, None] * seg[None, :, :]
    d = np.hypot(pts[:, None, 0] - nearest[..., 0], pts[:, None, 1] - nearest[..., 1])
    best = np.argmin(d, axis=1)
    course = np.arctan2(seg[:, 1], seg[:, 0])[best]
    return d[np.arange(len(pts)), best], course


def cross_track_error(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Return the distance [m] of each point (N, 2) to the polyline (M, 2)."""
    return project_to_polyline(points, polyline)[0]


class PolylineDistance:
    """:func:`cross_track_error` of single points against one polyline, its segments cached."""

    def __init__(self, polyline: np.ndarray) -> None:
        """Precompute the segments of ``polyline`` (M, 2), M >= 2."""
        pts = np.asarray(polyline, dtype=float).tolist()
        self._segments = []
        last = len(pts) - 2
        for k, ((ax, ay), (bx, by)) in enumerate(zip(pts[:-1], pts[1:])):
            sx, sy = bx - ax, by - ay
            length2 = sx * sx + sy * sy
            inv = 1.0 / length2 if length2 > 0.0 else 0.0
            lo = -math.inf if k == 0 else 0.0
            hi = math.inf if k == last else 1.0
            self._segments.append((ax, ay, sx, sy, inv, lo, hi))

    def __call__(self, x: float, y: float) -> float:
        """Return the cross-track error [m] of point (x, y)."""
        best = math.inf
        for ax, ay, sx, sy, inv, lo, hi in self._segments:
            rx, ry = x - ax, y - ay
            t = (rx * sx + ry * sy) * inv
            if t < lo:
                t = lo
            elif t > hi:
                t = hi
            ex, ey = rx - t * sx, ry - t * sy
            d2 = ex * ex + ey * ey
            if d2 < best:
                best = d2
        return math.sqrt(best)
