"""
Static obstacles of Eq. (8) from the harbor map: the nearest land point to a USV.

The map's land cells are the static obstacles o_l. We take, as the one o_l acting on a USV, the
centre of the land cell nearest to it (an exact Euclidean distance transform with indices,
cached on disk by :mod:`usv_planner.distance`, so the look-up is O(1) per step); the paper
sums over every detected static obstacle, which on a raster would make the force grow with the
map's resolution. Unknown cells count as land. Off
the map there is no land term.
"""

import math
from typing import Optional, Tuple

from usv_planner.distance import nearest_indices
from usv_planner.map_io import HarborMap


class LandField:
    """Nearest-land look-up over a harbor map."""

    def __init__(self, harbor: HarborMap) -> None:
        """Precompute the nearest land cell of every cell (one distance transform)."""
        self._map = harbor
        water = harbor.water
        self._has_land = not bool(water.all())
        if self._has_land:
            self._rows, self._cols = nearest_indices(water)

    def nearest_land(self, x: float, y: float) -> Optional[Tuple[float, float]]:
        """Return the centre (x, y) [m] of the land cell nearest to (x, y), or None."""
        if not self._has_land:
            return None
        cell = self._map.world_to_cell(x, y)
        if cell is None:
            return None
        return self._map.cell_to_world(int(self._rows[cell]), int(self._cols[cell]))

    def distance(self, x: float, y: float) -> float:
        """Return the distance [m] from (x, y) to the nearest land cell centre (inf: none)."""
        o = self.nearest_land(x, y)
        return math.inf if o is None else math.hypot(x - o[0], y - o[1])
