#!/usr/bin/env python3
"""
Benchmark: layer-1 planning on the shipped map against other shortest-path solvers.

Default start, goal and d_s = 72 m; every solver gets the same traversable mask. Times (median
of REPEATS runs each): this planner's jump point search alone, its total from a cold start
(safety-distance mask, jump tables, search and waypoints: a new ``Planner`` each time), a
warm replan (the same ``Planner``, another goal: what ``planner_node`` pays on /goal_pose), the
reference A* over every cell, pyastar2d (C++ A*), tcod's A* and scikit-image's
MCP_Geometric, with each one's path cost in metres (peers may cut corners, which we forbid, so
their costs can be a little lower). Peers come from ``benchmarks/requirements.txt``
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
from usv_planner.planner import Planner, PlannerConfig

START, GOAL, D_S = (2160.0, 1430.0), (1690.0, 6000.0), 72.0
REPLAN_GOAL = (1664.0, 3859.0)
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
    mask = Planner(harbor).mask(D_S)
    s, g = harbor.world_to_cell(*START), harbor.world_to_cell(*GOAL)
    rows = []

    cold = [Planner(harbor).plan(START, GOAL, PlannerConfig(D_S)) for _ in range(REPEATS)]
    plan = cold[-1]
    ours = statistics.median(p.search_time_s for p in cold)
    total = statistics.median(p.plan_time_s for p in cold)
    clearance = statistics.median(p.clearance_time_s for p in cold)
    tables = statistics.median(p.tables_time_s for p in cold)
    warm_planner = Planner(harbor)
    warm_planner.plan(START, GOAL, PlannerConfig(D_S))
    warm, _ = timed(lambda: warm_planner.plan(START, REPLAN_GOAL, PlannerConfig(D_S)))
    astar = statistics.median(
        warm_planner.plan(START, GOAL, PlannerConfig(D_S, search='astar')).search_time_s
        for _ in range(REPEATS))
    rows.append(('usv_planner JPS (search)', ours, plan.grid_cost_m))
    rows.append(('usv_planner total, cold', total, plan.grid_cost_m))
    rows.append(('  of which the d_s mask', clearance, math.nan))
    rows.append(('  of which jump tables', tables, math.nan))
    rows.append(('usv_planner replan, warm', warm, math.nan))
    rows.append(('usv_planner A* (reference)', astar, plan.grid_cost_m))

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
          f'{plan.expanded} jump points expanded by our search')
    print(f'{"solver":30s} {"median s":>10s} {"cost m":>10s} {"ratio to ours":>14s}')
    for name, t, cost in rows:
        shown = '-' if math.isnan(cost) else f'{cost:.1f}'
        print(f'{name:30s} {t:10.4f} {shown:>10s} {t / ours:14.2f}')
    py = peers.get('pyastar2d', math.nan)
    print(f'goal: search <= pyastar2d, total < 0.3 s; total cold = {total:.3f} s, '
          f'warm replan = {warm * 1e3:.1f} ms')
    print(f'planner_search_s={ours:.4f} pyastar2d_s={py:.4f} ratio={ours / py:.2f}')


if __name__ == '__main__':
    main()
