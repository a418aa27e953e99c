#!/usr/bin/env python3
"""
Benchmark: layer-1 planning on the shipped map against other shortest-path solvers.

Default start, goal and d_s = 72 m; every solver gets the same traversable mask. Times (median
of REPEATS runs each): this planner's search alone and its total (clearance transform and
waypoints included), pyastar2d (C++ A*), tcod's A* and scikit-image's MCP_Geometric, with each
one's path cost in metres (peers may cut corners, which we forbid, so their costs can be a
little lower). Peers come from ``benchmarks/requirements.txt``
(``pip install -r benchmarks/requirements.txt``); a missing one is skipped with a note.
Not a test: it measures and prints. Last line:
``planner_search_s=<median> pyastar2d_s=<median> ratio=<ours/pyastar2d>``.
"""

import math
import statistics
import time

import numpy as np
from usv_planner.map_io import load_map
from usv_planner.maps import DEFAULT_MAP
from usv_planner.planner import clearance_m, plan_path, PlannerConfig, traversable_mask

START, GOAL, D_S = (2160.0, 1430.0), (1690.0, 6000.0), 72.0
REPEATS = 5


def timed(fun):
    times, result = [], None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = fun()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def path_cost(cells, res):
    cells = np.asarray(cells, dtype=float)
    steps = np.abs(np.diff(cells, axis=0))
    return float(np.sum(np.where(steps.sum(axis=1) == 2, math.sqrt(2.0), 1.0)) * res)


def main() -> None:
    harbor = load_map(DEFAULT_MAP)
    res = harbor.resolution
    mask = traversable_mask(harbor, D_S)
    s, g = harbor.world_to_cell(*START), harbor.world_to_cell(*GOAL)
    rows = []

    total, plan = timed(lambda: plan_path(harbor, START, GOAL, PlannerConfig(D_S)))
    clearance = clearance_m(harbor)
    searches = [plan_path(harbor, START, GOAL, PlannerConfig(D_S), clearance=clearance)
                .search_time_s for _ in range(REPEATS)]
    ours = statistics.median(searches)
    rows.append(('usv_planner A* (search)', ours, plan.grid_cost_m))
    rows.append(('usv_planner total', total, plan.grid_cost_m))

    peers = {}
    try:
        import pyastar2d
        weights = np.where(mask, 1.0, np.inf).astype(np.float32)
        t, path = timed(lambda: pyastar2d.astar_path(weights, s, g, allow_diagonal=True))
        peers['pyastar2d'] = t
        rows.append(('pyastar2d (C++)', t, path_cost(path, res)))
    except ImportError:
        print('pyastar2d not installed: skipped')
    try:
        import tcod.path
        cost = mask.astype(np.int8)
        astar = tcod.path.AStar(cost, diagonal=math.sqrt(2.0))
        t, path = timed(lambda: astar.get_path(s[0], s[1], g[0], g[1]))
        rows.append(('tcod AStar', t, path_cost([s] + list(path), res)))
    except ImportError:
        print('tcod not installed: skipped')
    try:
        from skimage.graph import MCP_Geometric
        costs = np.where(mask, 1.0, np.inf)

        def mcp():
            m = MCP_Geometric(costs, fully_connected=True)
            m.find_costs([s], [g])
            return m.traceback(g)
        t, path = timed(mcp)
        rows.append(('scikit-image MCP_Geometric', t, path_cost(path, res)))
    except ImportError:
        print('scikit-image not installed: skipped')

    print(f'map {harbor.shape[1]} x {harbor.shape[0]} px, {int(mask.sum())} traversable cells, '
          f'{plan.expanded} expanded by our A*')
    print(f'{"solver":30s} {"median s":>10s} {"cost m":>10s} {"ratio to ours":>14s}')
    for name, t, cost in rows:
        print(f'{name:30s} {t:10.4f} {cost:10.1f} {t / ours:14.2f}')
    py = peers.get('pyastar2d', math.nan)
    print(f'goal: search <= pyastar2d, total < 0.3 s; total = {total:.3f} s')
    print(f'planner_search_s={ours:.4f} pyastar2d_s={py:.4f} ratio={ours / py:.2f}')


if __name__ == '__main__':
    main()
