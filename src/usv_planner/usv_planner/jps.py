"""
Jump point search (JPS, Harabor and Grastien 2011, 2014) on the planner's graph, exact.

The graph: 8-connected, uniform costs (straight 1, diagonal sqrt 2 cells), and a diagonal move
only when both cells it passes between are traversable (no corner cutting).

Why it is exact. On a uniform-cost grid most shortest paths are *symmetric*: the same moves in
another order. JPS expands only *jump points*, the cells where some optimal path must change
direction (next to an obstacle corner, a *forced neighbour*) or the goal, and it reaches each
by a straight or diagonal run of free cells, whose cost is the octile distance. Every optimal
cell path has a symmetric twin that turns only at jump points, so A* on jump points with the
octile heuristic (consistent, as on the full grid) returns the optimal cost. Without corner
cutting the rules are (the variant of Harabor and Grastien 2014, as in PathFinding.js'
``OnlyWhenNoObstacles``):

* a straight run east stops at cell c, a jump point, when the cell north (or south) of c is
  free and the one north (south) of c's predecessor is not: a gap opens beside the run
  (likewise for the other three straight directions);
* a diagonal run north-east stops at c when a straight run east from c's east neighbour, or
  north from its north neighbour, would reach a jump point (or the goal); a diagonal step is
  taken only if both cells it passes between are free;
* from a node reached moving straight, the search continues straight, sideways both ways, and
  diagonally forward both ways; from one reached diagonally, diagonally on and along both of
  its components; from the start, in all eight directions.

What is precomputed (per traversable mask, so per map and d_s; :class:`JumpTables`): for each
straight direction, the forced cells (jump points of runs along it) and whether a run from a
cell meets one before a wall; for each diagonal direction, the *turn* cells (jump points of
diagonal runs) and where a diagonal run must stop. All are boolean arrays made with numpy in a
few elementwise passes; "a run meets a forced cell first" needs no scan per cell, because
forced cells are few: the cells of a free segment that lead to its forced cell are marked with
a +1 and a -1 at the stretch's ends and one cumulative sum. At search time a run's first stop
is found in C, never cell by cell in Python: ``bytes.find`` (memchr) on the row, or on a
transposed copy for a column, and ``argmax`` on a strided view for a diagonal. The goal is
handled at search time: a run that passes the goal, or a diagonal run that meets the goal's row
or column from where a straight run reaches it, stops there.

The reference A* on every cell (:func:`usv_planner.planner.astar_cells`) stays, and the tests
compare the two costs against scipy's Dijkstra.
"""

import heapq
import math
from typing import List, Tuple

import numpy as np

SQRT2 = math.sqrt(2.0)
DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))
"""(d_row, d_col) of the 8 moves; rows grow with the row index."""


def _now_and_before(step: int) -> Tuple[slice, slice]:
    """Return the slices of a run's cells and of their predecessors, for a step of +-1."""
    if step > 0:
        return slice(1, None), slice(None, -1)
    return slice(None, -1), slice(1, None)


def _reaches_forced(forced: np.ndarray, blocked_at: np.ndarray, along_rows: bool,
                    forward: bool) -> np.ndarray:
    """
    Return, per cell, whether a straight run from it (inclusive) meets a forced cell first.

    The run goes along rows (``along_rows``) or columns, towards higher indices if ``forward``;
    ``blocked_at``: the sorted flat indices of the blocked cells in the same layout (rows as
    they are, or the transposed grid for columns). Forced cells are few: in each free segment
    the cells that lead to its last (forward; else its first) forced cell are marked, a +1 and
    a -1 at the stretch's ends and one cumulative sum of bytes, no scan per cell.
    """
    f = forced if along_rows else np.ascontiguousarray(forced.T)
    shape, n = f.shape, f.size
    fi = np.flatnonzero(f)
    found = np.zeros(n + 1, dtype=np.int8)
    if fi.size:
        at = np.searchsorted(blocked_at, fi)  # the border is blocked: at >= 1, < len
        if forward:
            last = np.r_[at[1:] != at[:-1], True]
            found[blocked_at[at[last] - 1] + 1] = 1
            found[fi[last] + 1] = -1
        else:
            first = np.r_[True, at[1:] != at[:-1]]
            found[fi[first]] = 1
            found[blocked_at[at[first]]] = -1
    out = (np.cumsum(found[:n], dtype=np.int8) > 0).reshape(shape)
    return out if along_rows else out.T


class JumpTables:
    """
    What the search needs of one traversable mask (see the module docstring).

    Per straight direction k: the forced cells (jump points of runs along k) and the stops of
    runs along k (forced or blocked), both kept as bytes; per diagonal direction:
    ``turn[k]`` (a straight run along one of its components, started from the next cell, finds
    a jump point: a jump point for diagonal runs) and ``diagonal_stop[k]`` (a turn, or a cell
    from which the diagonal step is not allowed). All are flat boolean arrays over the padded
    grid (a blocked one-cell border, row width w). A straight run's first stop is one
    ``bytes.find`` on a bytes copy (rows as they are, columns transposed), a diagonal run's one
    ``argmax`` on the strided view ``a[i:end:o]``, bounded by the grid's side: the search pays
    for the cells of a run in C, never in Python.

    :ivar width: row width of the padded flat grid (columns + 2).
    :ivar free: padded flat mask (bytes: 1 traversable).
    """

    def __init__(self, mask: np.ndarray) -> None:
        """Compute the arrays of ``mask`` (rows x cols, True = traversable)."""
        rows, cols = mask.shape
        w = cols + 2
        self.width = w
        t2 = np.zeros((rows + 2, w), dtype=bool)
        t2[1:-1, 1:-1] = mask
        self.free = t2.tobytes()
        self.offsets = tuple(dr * w + dc for dr, dc in DIRECTIONS)
        # No run is longer than the padded grid's side along it (the border stops every run):
        # a view of that many cells holds its stop, and argmax scans no further.
        self.spans = tuple(o * (w if dr == 0 else rows + 2 if dc == 0 else min(w, rows + 2))
                           for o, (dr, dc) in zip(self.offsets, DIRECTIONS))
        b2 = ~t2
        b2_cols = np.ascontiguousarray(b2.T)
        blocked_rows, blocked_cols = np.flatnonzero(b2), np.flatnonzero(b2_cols)
        # Straight scans by bytes.find (memchr): rows as they are, columns from a transposed
        # copy, where a step of +-w is a step of +-1.
        self.rows_padded = rows + 2
        self._forced_bytes: List[bytes] = []
        self._stop_bytes: List[bytes] = []
        found: List[np.ndarray] = []
        for dr, dc in DIRECTIONS[:4]:
            f = np.zeros_like(t2)
            if dr == 0:
                # East (dc = 1): the cell north of c free, the one north of c - 1 not (south too).
                a, p = _now_and_before(dc)
                n_now, n_prev = t2[2:, a], t2[2:, p]
                s_now, s_prev = t2[:-2, a], t2[:-2, p]
                f[1:-1, a] = t2[1:-1, a] & ((n_now & ~n_prev) | (s_now & ~s_prev))
            else:
                a, p = _now_and_before(dr)
                e_now, e_prev = t2[a, 2:], t2[p, 2:]
                w_now, w_prev = t2[a, :-2], t2[p, :-2]
                f[a, 1:-1] = t2[a, 1:-1] & ((e_now & ~e_prev) | (w_now & ~w_prev))
            stop = f | b2
            self._forced_bytes.append(f.tobytes())
            self._stop_bytes.append(stop.tobytes() if dr == 0 else stop.T.tobytes())
            found.append(_reaches_forced(f, blocked_rows if dr == 0 else blocked_cols,
                                         dr == 0, (dc if dr == 0 else dr) > 0))
        self.turn: List[np.ndarray] = [None] * 8  # type: ignore[list-item]
        self.diagonal_stop: List[np.ndarray] = [None] * 8  # type: ignore[list-item]
        for k in range(4, 8):
            dr, dc = DIRECTIONS[k]
            kr, kc = DIRECTIONS.index((dr, 0)), DIRECTIONS.index((0, dc))
            fr, fc = found[kr], found[kc]
            turn = np.zeros_like(t2)
            step_ok = np.zeros_like(t2)
            rs = slice(1, -1)
            r_next = slice(2, None) if dr > 0 else slice(None, -2)
            c_next = slice(2, None) if dc > 0 else slice(None, -2)
            turn[rs, rs] = t2[rs, rs] & (fc[rs, c_next] | fr[r_next, rs])
            step_ok[rs, rs] = t2[rs, c_next] & t2[r_next, rs] & t2[r_next, c_next]
            self.turn[k] = turn.reshape(-1)
            self.diagonal_stop[k] = (turn | ~step_ok | b2).reshape(-1)
        self._blocked_rows = b2.tobytes()
        self._blocked_cols = b2_cols.tobytes()

    def straight(self, k: int, v1: int, goal_steps: int):
        """
        Return the steps from u to the stop of the straight run along k entering v1 = u + o.

        ``goal_steps``: steps from u to the goal if the goal is on this ray, else 0.
        :returns: the steps to the goal or the run's jump point, whichever comes first, or None.
        """
        m = _scan(self._stop_bytes[k], k, v1, self.width, self.rows_padded)
        if goal_steps and goal_steps - 1 <= m:
            return goal_steps
        return m + 1 if self._forced_bytes[k][v1 + m * self.offsets[k]] else None

    def free_run(self, k: int, q: int) -> int:
        """Return how many cells from q (inclusive) along straight direction k are free."""
        return _scan(self._blocked_rows if k >= 2 else self._blocked_cols, k, q, self.width,
                     self.rows_padded)


def _scan(data: bytes, k: int, i: int, w: int, rows: int) -> int:
    """Return m >= 0, the steps from flat cell i to the first 1 of ``data`` along k (0-3)."""
    if k >= 2:  # east, west: the flat layout
        if k == 2:
            return data.find(b'\x01', i) - i
        return i - data.rfind(b'\x01', 0, i + 1)
    p = (i % w) * rows + i // w  # north, south: the transposed layout
    if k == 0:
        return data.find(b'\x01', p) - p
    return p - data.rfind(b'\x01', 0, p + 1)


def jps_cells(tables: JumpTables, start: Tuple[int, int],
              goal: Tuple[int, int]) -> Tuple[List[Tuple[int, int]], float, int]:
    """
    Run JPS from ``start`` to ``goal`` (cells (row, col) of the mask the tables were made of).

    :returns: (cell path start..goal, cost in cells, jump points expanded); an empty path and
        cost inf when the goal is unreachable (as :func:`usv_planner.planner.astar_cells`).
    """
    w = tables.width
    free = tables.free
    offsets = tables.offsets
    s = (start[0] + 1) * w + start[1] + 1
    t = (goal[0] + 1) * w + goal[1] + 1
    gr, gc = divmod(t, w)
    km1 = SQRT2 - 2.0
    g = {s: 0.0}
    parent = {s: -1}
    direction = {s: -1}
    closed = set()
    dr0, dc0 = abs(s // w - gr), abs(s % w - gc)
    heap = [(dr0 + dc0 + km1 * min(dr0, dc0), 0.0, s)]
    push, pop = heapq.heappush, heapq.heappop
    expanded = 0
    found = False
    while heap:
        _, neg_g, u = pop(heap)
        if u in closed:
            continue
        closed.add(u)
        expanded += 1
        if u == t:
            found = True
            break
        gu = -neg_g
        ur, uc = divmod(u, w)
        for k in _AFTER[direction[u]]:
            o = offsets[k]
            v1 = u + o
            if not free[v1]:
                continue
            dr, dc = DIRECTIONS[k]
            if k < 4:
                if dr == 0:
                    kg = (gc - uc) * dc if gr == ur else 0
                else:
                    kg = (gr - ur) * dr if gc == uc else 0
                steps = tables.straight(k, v1, kg if kg > 0 else 0)
                if steps is None:
                    continue
                cost = steps
            else:
                if not (free[u + dc] and free[u + dr * w]):
                    continue
                steps = _diagonal(tables, k, v1, ur, uc, dr, dc, gr, gc)
                if steps is None:
                    continue
                cost = steps * SQRT2
            v = u + steps * o
            ng = gu + cost
            if ng < g.get(v, math.inf) and v not in closed:
                g[v] = ng
                parent[v] = u
                direction[v] = k
                vr, vc = divmod(v, w)
                a = vr - gr if vr > gr else gr - vr
                b = vc - gc if vc > gc else gc - vc
                push(heap, (ng + a + b + km1 * (a if a < b else b), -ng, v))
    if not found:
        return [], math.inf, expanded
    points = []
    u = t
    while u != -1:
        points.append(divmod(u, w))
        u = parent[u]
    points.reverse()
    return _cells_between(points), g[t], expanded


def _end(i: int, span: int):
    """Return the stop of a slice from i over ``span`` (offset times length); None past 0."""
    e = i + span
    return None if e < 0 else e


def _successor_directions() -> dict:
    """Directions to try from a node, by the direction it was entered (-1: the start)."""
    after = {-1: tuple(range(8))}
    for k, (dr, dc) in enumerate(DIRECTIONS):
        if dr == 0:
            nxt = [(0, dc), (1, 0), (-1, 0), (1, dc), (-1, dc)]
        elif dc == 0:
            nxt = [(dr, 0), (0, 1), (0, -1), (dr, 1), (dr, -1)]
        else:
            nxt = [(dr, dc), (dr, 0), (0, dc)]
        after[k] = tuple(DIRECTIONS.index(d) for d in nxt)
    return after


_AFTER = _successor_directions()


def _diagonal(tables: JumpTables, k: int, v1: int, ur: int, uc: int, dr: int, dc: int,
              gr: int, gc: int):
    """Return the steps from u to the stop of a diagonal run entering v1 (goal first)."""
    o = tables.offsets[k]
    m = int(np.argmax(tables.diagonal_stop[k][v1:_end(v1, tables.spans[k]):o]))
    reach = m + 1  # u + j * o is on the run for 1 <= j <= reach
    best = reach if tables.turn[k][v1 + m * o] else None
    w = tables.width
    rr = (gr - ur) * dr  # steps until the goal's row
    cc = (gc - uc) * dc  # steps until the goal's column
    if 0 < rr <= reach and (best is None or rr < best):
        if rr == cc:
            return rr  # the goal is on the diagonal
        if cc > rr:
            # At the goal's row: does a straight run from there along dc reach the goal?
            q = (ur + rr * dr) * w + uc + rr * dc
            if tables.free_run(2 if dc > 0 else 3, q + dc) >= cc - rr:
                best = rr
    if 0 < cc <= reach and (best is None or cc < best) and rr > cc:
        q = (ur + cc * dr) * w + uc + cc * dc
        if tables.free_run(0 if dr > 0 else 1, q + dr * w) >= rr - cc:
            best = cc
    return best


def _cells_between(points: List[Tuple[int, int]]) -> List[Tuple[int, int]]:
    """Expand jump points (padded coordinates) to every cell of the path (unpadded)."""
    cells = [(points[0][0] - 1, points[0][1] - 1)]
    for (ar, ac), (br, bc) in zip(points[:-1], points[1:]):
        n = max(abs(br - ar), abs(bc - ac))
        sr = (br > ar) - (br < ar)
        sc = (bc > ac) - (bc < ac)
        cells += [(ar + m * sr - 1, ac + m * sc - 1) for m in range(1, n + 1)]
    return cells
