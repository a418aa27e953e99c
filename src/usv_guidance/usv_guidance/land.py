"""
Static obstacles of Eq. (8) from the harbor map: the nearest land point to a USV.

The map's land cells are the static obstacles o_l. We take, as the one o_l acting on a USV, the
centre of the land cell nearest to it (an exact Euclidean distance transform with indices,
cached on disk by :mod:`usv_planner.distance`, so the look-up is O(1) per step); the paper
sums over every detected static obstacle, which on a raster would make the force grow with the
map's resolution. Unknown cells count as land. Off
the map there is no land term.

On land (beyond the paper, whose USVs never get there) the nearest land cell is the USV's
own, and Eq. (8) would push it nowhere in particular (toward the cell's centre's far side)
or not at all: :meth:`LandField.static_point` then puts o_l half a cell behind the USV on
the line from the nearest water cell, so that Eq. (8) pushes it, as hard as at the shore,
toward that water. A hull that cannot turn away from a shore in time (the 25 m CyberShip II)
is thus pushed back off the land instead of crossing it (docs/VESSELS.md, "Aground").
"""

import math
from typing import Optional, Tuple

import numpy as np
from usv_planner.distance import distances, nearest_indices
from usv_planner.map_io import HarborMap


class LandField:
    """Nearest-land look-up over a harbor map."""

    def __init__(self, harbor: HarborMap) -> None:
        """Precompute the nearest land cell of every cell (one distance transform)."""
        self._map = harbor
        self._water = water = harbor.water
        self._has_land = not bool(water.all())
        self._has_water = bool(water.any())
        if self._has_land:
            self._rows, self._cols = nearest_indices(water)
        self._depth: Optional[np.ndarray] = None  # on land: cells to the nearest water
        self._water_rows: Optional[np.ndarray] = None  # on land: the nearest water cell
        self._water_cols: Optional[np.ndarray] = None

    def nearest_land(self, x: float, y: float) -> Optional[Tuple[float, float]]:
        """Return the centre (x, y) [m] of the land cell nearest to (x, y), or None."""
        if not self._has_land:
            return None
        cell = self._map.world_to_cell(x, y)
        if cell is None:
            return None
        return self._map.cell_to_world(int(self._rows[cell]), int(self._cols[cell]))

    def static_point(self, x: float, y: float) -> Optional[Tuple[float, float]]:
        """
        Return the point o_l [m] Eq. (8) repels (x, y) from, or None (no land term).

        In water the nearest land cell's centre (:meth:`nearest_land`); on a land cell, the
        point half a cell from (x, y) on the far side from the nearest water cell's centre
        (module docstring).
        """
        m = self._map
        cell = m.world_to_cell(x, y) if self._has_land else None
        if cell is None:
            return None
        if bool(self._water[cell]) or not self._has_water:
            # In water (nearest_land's point), or a map without water (nothing to push to).
            return m.cell_to_world(int(self._rows[cell]), int(self._cols[cell]))
        if self._water_rows is None:
            self._water_rows, self._water_cols = nearest_indices(~self._water)
        wx, wy = m.cell_to_world(int(self._water_rows[cell]), int(self._water_cols[cell]))
        d = math.hypot(wx - x, wy - y)
        half = 0.5 * m.resolution
        return (x - half * (wx - x) / d, y - half * (wy - y) / d)

    def distance(self, x: float, y: float) -> float:
        """Return the distance [m] from (x, y) to the nearest land cell centre (inf: none)."""
        o = self.nearest_land(x, y)
        return math.inf if o is None else math.hypot(x - o[0], y - o[1])

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """
        Return the signed distance [m] of each point (K, 2) from land, (K,).

        In water: the distance to the nearest land cell centre (:meth:`distance`; at least
        half a cell). On a land cell (aground): minus the distance from that cell's centre
        to the nearest water cell centre, so 0 is never returned and deeper is more
        negative. inf off the map or on a map without land, as :meth:`distance`. For the
        metrics (``usv_guidance.metrics``: a hull aground, its clearance from land), not
        for the field.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(pts), math.inf)
        if not self._has_land or not len(pts):
            return out
        m = self._map
        # The map's own transforms, on arrays (world_to_cell and distance, vectorized).
        fx, fy = m.world_to_grid(pts[:, 0], pts[:, 1])
        col, row = np.floor(fx), np.floor(fy)
        rows, cols = m.shape
        inside = np.isfinite(col) & np.isfinite(row) & (row >= 0) & (row < rows) \
            & (col >= 0) & (col < cols)
        r, k = row[inside].astype(int), col[inside].astype(int)
        water = self._water[r, k]
        lx, ly = m.cell_to_world(self._rows[r, k], self._cols[r, k])
        near = np.hypot(pts[inside, 0] - lx, pts[inside, 1] - ly)
        if self._depth is None and not water.all():
            self._depth = distances(~self._water)
        depth = -self._depth[r, k] * m.resolution if self._depth is not None else near
        out[inside] = np.where(water, near, depth)
        return out
