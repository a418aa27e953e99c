"""
Safety-distance constrained A* (Section 3.1 of the paper; Singh et al., 2018).

The USV is a circle of radius d_s (72 m in the paper, after IMO inland-waterway guidance): a
cell is traversable when it is water and its clearance, the Euclidean distance from its centre
to the centre of the nearest land cell (scipy's exact distance transform, in metres, cached
on disk by :mod:`usv_planner.distance`), is at least d_s. Cells outside the image are not
land: the map's edge is open water or the end of the chart, and a plan never leaves the grid
anyway. Unknown cells count as land (conservative).

The search graph: 8-connected cells, a straight move costs ``res`` and a diagonal one
``res * sqrt(2)`` metres, and a diagonal move is allowed only when both cells it passes between
are traversable (no corner cutting). The search is jump point search (:mod:`usv_planner.jps`),
exact on this graph; :func:`astar_cells`, A* over every cell with the octile heuristic, is the
reference it is tested against (both against scipy's Dijkstra), and ``PlannerConfig.search =
'astar'`` selects it. :class:`Planner` keeps what depends only on the map and d_s (the
clearance transform, the traversable mask, the jump tables), so a replan on the same map pays
for the search alone.

Waypoints: the cell path is reduced greedily to the fewest points such that each straight
segment crosses only traversable cells (an exact supercover of the segment), then optionally
subdivided so that no segment is longer than a maximum spacing (for LOS guidance). The first
waypoint is the start, the last the goal, both exactly as given.
"""

from dataclasses import dataclass
import heapq
import math
import time
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np
from usv_planner.distance import distances
from usv_planner.jps import jps_cells, JumpTables
from usv_planner.map_io import HarborMap

SQRT2 = math.sqrt(2.0)
Point = Tuple[float, float]
SEARCHES = ('jps', 'astar')
"""The searches :class:`PlannerConfig` accepts."""


class PlanningError(ValueError):
    """A plan that cannot be made; ``reason`` is a short machine-readable tag."""

    def __init__(self, message: str, reason: str) -> None:
        """Keep the reason tag beside the message."""
        super().__init__(message)
        self.reason = reason


class EndpointError(PlanningError):
    """Start or goal is off the map, on land, or inside the safety distance."""


class NoPathError(PlanningError):
    """Start and goal are both valid but no traversable path joins them."""


@dataclass(frozen=True)
class PlannerConfig:
    """
    Tunables of layer 1.

    :ivar safety_distance_m: radius d_s of the safety circle [m] (paper: 72 m).
    :ivar max_spacing_m: longest waypoint segment [m]; 0 keeps the simplified path as it is.
    :ivar search: ``jps`` (jump point search, the default) or ``astar`` (the reference A* on
        every cell); both return an optimal cell path, not always the same one.
    """

    safety_distance_m: float = 72.0
    max_spacing_m: float = 0.0
    search: str = 'jps'

    def __post_init__(self) -> None:
        """Refuse out-of-range values."""
        if not (math.isfinite(self.safety_distance_m) and self.safety_distance_m >= 0.0):
            raise ValueError(f'safety_distance_m must be >= 0, got {self.safety_distance_m}')
        if not (math.isfinite(self.max_spacing_m) and self.max_spacing_m >= 0.0):
            raise ValueError(f'max_spacing_m must be >= 0, got {self.max_spacing_m}')
        if self.search not in SEARCHES:
            raise ValueError(f"search must be one of {', '.join(SEARCHES)}, got {self.search!r}")


@dataclass(frozen=True)
class Plan:
    """
    Result of :func:`plan_path`.

    :ivar waypoints: ((x, y), ...) [m], map frame; first is the start, last the goal.
    :ivar cells: the optimal cell path ((row, col), ...).
    :ivar grid_cost_m: cost of the optimal 8-connected cell path [m].
    :ivar path_length_m: length of the waypoint polyline [m].
    :ivar expanded: nodes the search expanded (JPS: jump points; A*: cells).
    :ivar search_time_s: time of the search alone [s].
    :ivar plan_time_s: total time, clearance transform included [s].
    :ivar clearance_time_s: time of the safety-distance mask in this call [s] (0 when a
        :class:`Planner` had it already).
    :ivar tables_time_s: time of the jump tables in this call [s] (0 when cached, or A*).
    """

    waypoints: Tuple[Point, ...]
    cells: Tuple[Tuple[int, int], ...]
    grid_cost_m: float
    path_length_m: float
    expanded: int
    search_time_s: float
    plan_time_s: float
    clearance_time_s: float = 0.0
    tables_time_s: float = 0.0


def clearance_m(harbor: HarborMap) -> np.ndarray:
    """Return the distance [m] from each cell centre to the nearest land (non-water) cell."""
    water = harbor.water
    if water.all():
        return np.full(water.shape, np.inf)
    return distances(water) * harbor.resolution


def traversable_mask(harbor: HarborMap, safety_distance_m: float,
                     clearance: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the cells the search may use: water with clearance >= d_s (row 0 = image bottom).

    With ``clearance`` (a :func:`clearance_m`) the test is read off it; without, it is made by
    :func:`near_land`, without the full distance transform. Both give the same mask.
    """
    if clearance is None:
        return harbor.water & ~near_land(harbor, safety_distance_m)
    return harbor.water & (clearance >= safety_distance_m)


def _fast_len(n: int) -> int:
    """Return the least 5-smooth integer (2^a 3^b 5^c) >= n: a size pocketfft does quickly."""
    best = 1 << max(n - 1, 0).bit_length()
    f5 = 1
    while f5 < best:
        f35 = f5
        while f35 < best:
            f = f35
            while f < n:
                f *= 2
            best = min(best, f)
            f35 *= 3
        f5 *= 5
    return best


def fft_convolve_same(image: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """
    Return the linear convolution of ``image`` with ``kernel``, cropped to ``image``'s shape.

    Centred as ``scipy.signal.fftconvolve(image, kernel, mode='same')`` centres it (for an odd
    kernel, each output cell is the sum over the kernel centred on that cell); zero outside the
    image; computed in the input's float precision (numpy's FFT keeps float32).
    """
    full = [a + b - 1 for a, b in zip(image.shape, kernel.shape)]
    size = [_fast_len(n) for n in full]
    spectrum = np.fft.rfft2(image, size) * np.fft.rfft2(kernel, size)
    out = np.fft.irfft2(spectrum, size)
    r0, r1 = [(f - n) // 2 for f, n in zip(full, image.shape)]
    return out[r0:r0 + image.shape[0], r1:r1 + image.shape[1]]


def near_land(harbor: HarborMap, distance_m: float) -> np.ndarray:
    """
    Return the cells whose centre is closer than ``distance_m`` [m] to a land cell's centre.

    The same test as ``clearance_m(harbor) < distance_m``, made as a count: land convolved (by
    FFT, float32) with the disk of offsets (dy, dx) with ``sqrt(dy^2 + dx^2) * res <
    distance_m``, the very float expression the distance transform's value is compared by, so
    the two masks are equal cell for cell (a test checks it). The counts are integers; float32
    rounding moves them by about 1e-3 on the shipped map, far from the 0.5 threshold, and
    should the largest deviation from an integer ever exceed 0.05, the count is redone in
    float64. Outside the image is not land, as for the transform. About 3x faster than the
    transform on the shipped map. The FFT is numpy's (:func:`fft_convolve_same`): importing
    scipy.signal cost every process that plans about 1.2 s of CPU.
    """
    water = harbor.water
    reach = int(math.ceil(distance_m / harbor.resolution)) if distance_m > 0.0 else 0
    dy, dx = np.mgrid[-reach:reach + 1, -reach:reach + 1]
    disk = np.sqrt(dy * dy + dx * dx) * harbor.resolution < distance_m
    if water.all() or not disk.any():
        return np.zeros(water.shape, dtype=bool)
    land = ~water
    for dtype in (np.float32, np.float64):
        count = fft_convolve_same(land.astype(dtype), disk.astype(dtype))
        if np.abs(count - np.rint(count)).max() <= 0.05:
            break
    return count > 0.5


def _check_endpoint(harbor: HarborMap, mask: np.ndarray,
                    clearance: Callable[[], np.ndarray], name: str, point: Point,
                    d_s: float) -> Tuple[int, int]:
    x, y = point
    if not (math.isfinite(x) and math.isfinite(y)):
        raise EndpointError(f'{name} ({x}, {y}) is not a finite point', 'not_finite')
    cell = harbor.world_to_cell(x, y)
    if cell is None:
        rows, cols = harbor.shape
        raise EndpointError(
            f'{name} ({x:.1f}, {y:.1f}) m is off the map ({cols} x {rows} cells of '
            f'{harbor.resolution} m from origin {harbor.origin[:2]})', 'off_map')
    if not harbor.water[cell]:
        raise EndpointError(f'{name} ({x:.1f}, {y:.1f}) m is on land (cell {cell})', 'on_land')
    if not mask[cell]:
        raise EndpointError(
            f'{name} ({x:.1f}, {y:.1f}) m is inside the safety distance: clearance '
            f'{clearance()[cell]:.1f} m < d_s = {d_s:.1f} m', 'inside_safety_distance')
    return cell


def astar_cells(mask: np.ndarray, start: Tuple[int, int],
                goal: Tuple[int, int]) -> Tuple[List[Tuple[int, int]], float, int]:
    """
    Run A* on the 8-connected grid of ``mask`` (True = traversable), costs in cells.

    The grid is flattened with a one-cell blocked border, so a neighbour is an index offset and
    needs no bounds check; g and parents are flat lists. Ties on f go to the deeper node (larger
    g), which expands fewer nodes and changes no cost.

    :returns: (cell path start..goal, cost in cells (straight 1, diagonal sqrt 2), expanded).
        An empty path and cost inf when the goal is unreachable.
    """
    rows, cols = mask.shape
    width = cols + 2
    padded = np.zeros((rows + 2, width), dtype=np.uint8)
    padded[1:-1, 1:-1] = mask
    trav = padded.tobytes()
    n = (rows + 2) * width
    s = (start[0] + 1) * width + start[1] + 1
    t = (goal[0] + 1) * width + goal[1] + 1
    gr, gc = divmod(t, width)
    km1 = SQRT2 - 2.0
    inf = math.inf
    g = [inf] * n
    parent = [-1] * n
    closed = bytearray(n)
    g[s] = 0.0
    dr, dc = abs(s // width - gr), abs(s % width - gc)
    heap = [(dr + dc + km1 * min(dr, dc), 0.0, s)]
    push, pop = heapq.heappush, heapq.heappop
    up = width
    expanded = 0
    found = False
    while heap:
        _, neg_g, u = pop(heap)
        if closed[u]:
            continue
        closed[u] = 1
        expanded += 1
        if u == t:
            found = True
            break
        gu = -neg_g
        n_ok, s_ok, e_ok, w_ok = trav[u + up], trav[u - up], trav[u + 1], trav[u - 1]
        for v, ok, step in (
                (u + up, n_ok, 1.0), (u - up, s_ok, 1.0), (u + 1, e_ok, 1.0),
                (u - 1, w_ok, 1.0), (u + up + 1, n_ok and e_ok, SQRT2),
                (u + up - 1, n_ok and w_ok, SQRT2), (u - up + 1, s_ok and e_ok, SQRT2),
                (u - up - 1, s_ok and w_ok, SQRT2)):
            if not ok or closed[v] or not trav[v]:
                continue
            ng = gu + step
            if ng < g[v]:
                g[v] = ng
                parent[v] = u
                vr, vc = divmod(v, width)
                dr = vr - gr if vr > gr else gr - vr
                dc = vc - gc if vc > gc else gc - vc
                push(heap, (ng + dr + dc + km1 * (dr if dr < dc else dc), -ng, v))
    if not found:
        return [], inf, expanded
    path = []
    u = t
    while u != -1:
        r, c = divmod(u, width)
        path.append((r - 1, c - 1))
        u = parent[u]
    path.reverse()
    return path, g[t], expanded


def segment_cells(harbor: HarborMap, a: Point, b: Point) -> np.ndarray:
    """
    Return every cell (row, col) whose square the segment a-b passes through (its supercover).

    Exact and conservative: the segment is cut at each crossing of a grid line and the cell of
    each piece's midpoint is taken; at each crossing point every cell touching that point is
    added too, so a segment through a grid corner counts all four cells there (it may not cut
    a land corner, just as A* may not move diagonally past land).
    """
    ax, ay = harbor.world_to_grid(*a)
    bx, by = harbor.world_to_grid(*b)
    ts = [np.array([0.0, 1.0])]
    for p, q in ((ax, bx), (ay, by)):
        if q != p:
            lo, hi = sorted((p, q))
            lines = np.arange(math.floor(lo) + 1, math.ceil(hi))
            ts.append((lines - p) / (q - p))
    t = np.unique(np.concatenate(ts))
    mid = 0.5 * (t[:-1] + t[1:])
    cols = [np.floor(ax + mid * (bx - ax))]
    rows = [np.floor(ay + mid * (by - ay))]
    px, py = ax + t * (bx - ax), ay + t * (by - ay)
    eps = 1e-9
    for ex in (-eps, eps):
        for ey in (-eps, eps):
            cols.append(np.floor(px + ex))
            rows.append(np.floor(py + ey))
    cells = np.stack([np.concatenate(rows), np.concatenate(cols)], axis=1).astype(np.int64)
    return np.unique(cells, axis=0)


def segment_clear(harbor: HarborMap, mask: np.ndarray, a: Point, b: Point) -> bool:
    """Return True when every cell the segment a-b crosses is on the map and traversable."""
    cells = segment_cells(harbor, a, b)
    rows, cols = mask.shape
    r, c = cells[:, 0], cells[:, 1]
    if r.min() < 0 or c.min() < 0 or r.max() >= rows or c.max() >= cols:
        return False
    return bool(mask[r, c].all())


def simplify(harbor: HarborMap, mask: np.ndarray, points: Sequence[Point]) -> List[Point]:
    """
    Reduce a polyline to waypoints whose segments stay on traversable cells.

    Greedy line of sight: the goal alone if it is in sight of the start, else from each kept
    point the farthest later point still in sight, found by galloping then bisection (each
    accepted segment is checked, so the result is always valid even though sight along a path
    is not monotone). Trying the goal first makes the result the same for every optimal cell
    path when the goal is in sight (A* and JPS return different ones of equal cost).
    """
    out = [points[0]]
    i, last = 0, len(points) - 1
    if last > 0 and segment_clear(harbor, mask, points[0], points[last]):
        return [points[0], points[last]]
    while i < last:
        step, good = 1, i + 1
        while good + step <= last and segment_clear(harbor, mask, points[i], points[good + step]):
            good += step
            step *= 2
        lo, hi = good, min(good + step, last + 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if segment_clear(harbor, mask, points[i], points[mid]):
                lo = mid
            else:
                hi = mid
        out.append(points[lo])
        i = lo
    return out


def resample(points: Sequence[Point], max_spacing_m: float) -> List[Point]:
    """Split every segment longer than ``max_spacing_m`` into equal parts (0: no change)."""
    if max_spacing_m <= 0.0:
        return list(points)
    out = [points[0]]
    for (ax, ay), (bx, by) in zip(points[:-1], points[1:]):
        parts = max(1, math.ceil(math.hypot(bx - ax, by - ay) / max_spacing_m - 1e-9))
        for j in range(1, parts + 1):
            f = j / parts
            out.append((ax + f * (bx - ax), ay + f * (by - ay)) if j < parts else (bx, by))
    return out


def polyline_length(points: Sequence[Point]) -> float:
    """Return the length [m] of a polyline."""
    return float(sum(math.hypot(bx - ax, by - ay)
                     for (ax, ay), (bx, by) in zip(points[:-1], points[1:])))


class Planner:
    """
    Layer 1 on one map: plans any query, keeping what depends only on (map, d_s).

    The clearance transform is computed once per map, the traversable mask and the jump tables
    once per safety distance (the few last ones kept), so ``planner_node`` answers a
    ``/goal_pose`` replan with the search alone.
    """

    KEEP = 4
    """How many safety distances' masks and tables are kept."""

    def __init__(self, harbor: HarborMap, clearance: Optional[np.ndarray] = None) -> None:
        """Plan on ``harbor``; ``clearance``: its :func:`clearance_m`, if already computed."""
        self.harbor = harbor
        self._clearance = clearance
        self._masks: dict = {}
        self._tables: dict = {}

    def clearance(self) -> np.ndarray:
        """Return the clearance [m] of every cell (computed on the first call)."""
        if self._clearance is None:
            self._clearance = clearance_m(self.harbor)
        return self._clearance

    def mask(self, d_s: float) -> np.ndarray:
        """
        Return the traversable mask for safety distance ``d_s`` [m] (cached).

        Made by :func:`near_land` unless the clearance is known already; the full transform
        is needed only to say by how much an endpoint misses d_s.
        """
        if d_s not in self._masks:
            self._masks[d_s] = traversable_mask(self.harbor, d_s, self._clearance)
            _trim(self._masks, self.KEEP)
        return self._masks[d_s]

    def tables(self, d_s: float) -> JumpTables:
        """Return the jump tables for safety distance ``d_s`` [m] (cached)."""
        if d_s not in self._tables:
            self._tables[d_s] = JumpTables(self.mask(d_s))
            _trim(self._tables, self.KEEP)
        return self._tables[d_s]

    def plan(self, start: Point, goal: Point, config: PlannerConfig = PlannerConfig()) -> Plan:
        """
        Plan waypoints from ``start`` to ``goal`` (map frame, metres).

        :raises EndpointError: start or goal off the map, not finite, on land or inside d_s.
        :raises NoPathError: no traversable path joins them.
        """
        harbor = self.harbor
        t0 = time.perf_counter()
        d_s = config.safety_distance_m
        mask = self.mask(d_s)
        t1 = time.perf_counter()
        start = (float(start[0]), float(start[1]))
        goal = (float(goal[0]), float(goal[1]))
        s_cell = _check_endpoint(harbor, mask, self.clearance, 'start', start, d_s)
        g_cell = _check_endpoint(harbor, mask, self.clearance, 'goal', goal, d_s)
        if config.search == 'jps':
            tables = self.tables(d_s)
            t2 = time.perf_counter()
            cells, cost_cells, expanded = jps_cells(tables, s_cell, g_cell)
        else:
            t2 = time.perf_counter()
            cells, cost_cells, expanded = astar_cells(mask, s_cell, g_cell)
        t3 = time.perf_counter()
        if not cells:
            raise NoPathError(
                f'no path from start ({start[0]:.1f}, {start[1]:.1f}) m to goal ({goal[0]:.1f}, '
                f'{goal[1]:.1f}) m keeps the safety distance d_s = {d_s:.1f} m '
                f'({expanded} {"jump points" if config.search == "jps" else "cells"} '
                'searched)', 'no_path')
        centres = [harbor.cell_to_world(r, c) for r, c in cells[1:-1]]
        polyline = [start] + centres + [goal]
        waypoints = resample(simplify(harbor, mask, polyline), config.max_spacing_m)
        t4 = time.perf_counter()
        return Plan(waypoints=tuple(waypoints), cells=tuple(cells),
                    grid_cost_m=cost_cells * harbor.resolution,
                    path_length_m=polyline_length(waypoints), expanded=expanded,
                    search_time_s=t3 - t2, plan_time_s=t4 - t0, clearance_time_s=t1 - t0,
                    tables_time_s=t2 - t1)


def _trim(cache: dict, keep: int) -> None:
    """Drop the oldest entries of ``cache`` beyond ``keep``."""
    while len(cache) > keep:
        del cache[next(iter(cache))]


def plan_path(harbor: HarborMap, start: Point, goal: Point,
              config: PlannerConfig = PlannerConfig(),
              clearance: Optional[np.ndarray] = None) -> Plan:
    """
    Plan waypoints from ``start`` to ``goal`` (map frame, metres), from a cold start.

    :param clearance: a precomputed :func:`clearance_m` of ``harbor`` (saves the transform).
    :raises EndpointError: start or goal off the map, not finite, on land or inside d_s.
    :raises NoPathError: no traversable path joins them.
    """
    return Planner(harbor, clearance).plan(start, goal, config)
