"""Jump point search: the optimal cost of our graph (no corner cutting) for every query."""

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from usv_planner.jps import jps_cells, JumpTables
from usv_planner.map_io import HarborMap, load_map
from usv_planner.maps import DEFAULT_MAP
from usv_planner.planner import (astar_cells, NoPathError, plan_path, Planner, PlannerConfig,
                                 traversable_mask)


def graph_costs(mask, start, corner_cutting=False):
    """Every cell's shortest 8-connected cost [cells] from ``start`` by scipy's Dijkstra."""
    rows, cols = mask.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        ok = mask[r0:r1, c0:c1] & mask[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc and not corner_cutting:
            ok &= mask[r0 + dr:r1 + dr, c0:c1] & mask[r0:r1, c0 + dc:c1 + dc]
        u = idx[r0:r1, c0:c1][ok]
        v = idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok]
        src += [u, v]
        dst += [v, u]
        w += [np.full(u.size, math.sqrt(2.0) if dr and dc else 1.0)] * 2
    graph = coo_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))),
                       shape=(rows * cols, rows * cols)).tocsr()
    return dijkstra(graph, indices=idx[start]).reshape(rows, cols)


def assert_valid(mask, cells, start, goal, cost):
    """Every cell traversable, every move one step, no corner cut, and the cost adds up."""
    assert cells[0] == start and cells[-1] == goal
    total = 0.0
    for (r0, c0), (r1, c1) in zip(cells[:-1], cells[1:]):
        dr, dc = r1 - r0, c1 - c0
        assert mask[r1, c1] and max(abs(dr), abs(dc)) == 1, (r0, c0, r1, c1)
        if dr and dc:
            assert mask[r0 + dr, c0] and mask[r0, c0 + dc], f'corner cut at {(r0, c0)}'
        total += math.sqrt(2.0) if dr and dc else 1.0
    assert total == pytest.approx(cost, rel=1e-9)


def random_mask(rng, kind):
    rows, cols = rng.integers(2, 50, size=2)
    if kind == 'noise':
        return rng.random((rows, cols)) > rng.uniform(0.0, 0.55)
    mask = np.ones((rows, cols), dtype=bool)
    for _ in range(rng.integers(0, 10)):  # rectangles: long walls, corridors, corners
        r, c = rng.integers(0, rows), rng.integers(0, cols)
        mask[r:r + rng.integers(1, 15), c:c + rng.integers(1, 15)] = False
    return mask


@pytest.mark.parametrize('seed', range(8))
@pytest.mark.parametrize('kind', ['noise', 'rectangles'])
def test_cost_equals_dijkstra_for_every_goal_on_random_maps(seed, kind):
    rng = np.random.default_rng(1000 * seed + len(kind))
    for _ in range(6):
        mask = random_mask(rng, kind)
        free = [tuple(int(v) for v in p) for p in np.argwhere(mask)]
        if not free:
            continue
        tables = JumpTables(mask)
        start = free[rng.integers(len(free))]
        costs = graph_costs(mask, start)
        goals = [free[k] for k in rng.choice(len(free), min(len(free), 25), replace=False)]
        for goal in goals:
            cells, cost, _ = jps_cells(tables, start, goal)
            if math.isinf(costs[goal]):
                assert cells == [] and math.isinf(cost)
                continue
            assert cost == pytest.approx(costs[goal], rel=1e-9), (start, goal)
            assert_valid(mask, cells, start, goal, cost)


def test_the_corner_rule_is_ours_where_the_two_differ():
    # Two diagonal gaps: cutting the corners would go straight through, ours may not.
    mask = np.ones((7, 7), dtype=bool)
    mask[3, :] = False
    mask[3, 3] = True   # a one-cell opening in the wall ...
    mask[2, 3] = False  # ... reached only diagonally past a corner from above
    mask[4, 3] = False
    start, goal = (0, 3), (6, 3)
    ours = graph_costs(mask, start)[goal]
    cutting = graph_costs(mask, start, corner_cutting=True)[goal]
    assert math.isinf(ours) and math.isfinite(cutting)  # the rules differ here
    cells, cost, _ = jps_cells(JumpTables(mask), start, goal)
    assert cells == [] and math.isinf(cost)
    # A wall with a gap one cell wide, entered straight: both rules agree, JPS finds it.
    mask = np.ones((7, 9), dtype=bool)
    mask[3, :] = False
    mask[3, 6] = True
    start, goal = (0, 0), (6, 0)
    cells, cost, _ = jps_cells(JumpTables(mask), start, goal)
    assert cost == pytest.approx(graph_costs(mask, start)[goal], rel=1e-9)
    assert cost > graph_costs(mask, start, corner_cutting=True)[goal] - 1e-12
    assert_valid(mask, cells, start, goal, cost)
    # Diagonal squeezes (land touching only at corners): ours refuses, cutting would pass.
    mask = np.ones((6, 6), dtype=bool)
    for k in range(6):
        mask[k, 5 - k] = False
    mask[0, 5] = True
    start, goal = (0, 0), (5, 5)
    assert math.isfinite(graph_costs(mask, start, corner_cutting=True)[goal])
    ours = graph_costs(mask, start)[goal]
    cells, cost, _ = jps_cells(JumpTables(mask), start, goal)
    assert (math.isinf(ours) and cells == []) or cost == pytest.approx(ours, rel=1e-9)


def test_same_cost_as_the_reference_astar_on_the_shipped_map():
    harbor = load_map(DEFAULT_MAP)
    planner = Planner(harbor)
    mask = planner.mask(72.0)
    tables = planner.tables(72.0)
    free = np.argwhere(mask)
    rng = np.random.default_rng(5)
    start = tuple(int(v) for v in free[rng.integers(len(free))])
    costs = graph_costs(mask, start)
    for k in rng.choice(len(free), 12, replace=False):
        goal = tuple(int(v) for v in free[k])
        cells, cost, expanded = jps_cells(tables, start, goal)
        if math.isinf(costs[goal]):
            assert cells == []
            continue
        assert cost == pytest.approx(costs[goal], rel=1e-9)
        assert_valid(mask, cells, start, goal, cost)
        _, reference, cells_expanded = astar_cells(mask, start, goal)
        assert cost == pytest.approx(reference, rel=1e-9)
        assert expanded <= cells_expanded  # jump points are cells A* expands, and fewer


def test_planner_keeps_mask_and_tables_for_replans(monkeypatch):
    import usv_planner.planner as planner_module

    made = []

    class Counted(JumpTables):
        def __init__(self, mask):
            made.append(mask)
            super().__init__(mask)

    monkeypatch.setattr(planner_module, 'JumpTables', Counted)
    harbor = load_map(DEFAULT_MAP)
    planner = Planner(harbor)
    start, goal_a, goal_b = (2160.0, 1430.0), (1690.0, 6000.0), (1664.0, 3859.0)
    cold = planner.plan(start, goal_a)
    mask, tables = planner.mask(72.0), planner.tables(72.0)
    warm = planner.plan(start, goal_b)
    # One set of tables for both queries, the same mask object: the replan searched only.
    assert len(made) == 1 and made[0] is mask
    assert planner.mask(72.0) is mask and planner.tables(72.0) is tables
    assert cold.tables_time_s > 0.0 and cold.clearance_time_s > 0.0
    assert warm.grid_cost_m == pytest.approx(
        plan_path(harbor, start, goal_b, PlannerConfig(search='astar')).grid_cost_m, rel=1e-9)
    # Another safety distance is another mask and other tables, never the cached ones.
    other = planner.plan(start, goal_b, PlannerConfig(40.0))
    assert len(made) == 2 and made[1] is not mask
    assert other.grid_cost_m <= warm.grid_cost_m + 1e-9


def test_unreachable_goals_raise_no_path_error_and_unknown_searches_are_refused():
    occ = np.zeros((20, 20), dtype=np.int8)
    occ[:, 10] = 100  # a wall from edge to edge
    harbor = HarborMap(occupancy=occ, resolution=1.0)
    for search in ('jps', 'astar'):
        with pytest.raises(NoPathError, match='no path'):
            plan_path(harbor, (2.5, 3.5), (17.5, 16.5), PlannerConfig(0.0, search=search))
    with pytest.raises(ValueError, match='search must be one of jps, astar'):
        PlannerConfig(search='dijkstra')
    assert traversable_mask(harbor, 0.0)[:, 10].sum() == 0


def test_successor_directions_are_the_pruning_rules_of_the_module():
    from usv_planner.jps import _successor_directions, DIRECTIONS
    after = _successor_directions()
    assert set(after) == set(range(-1, 8))
    assert after[-1] == tuple(range(8))  # the start: every direction
    for k, (dr, dc) in enumerate(DIRECTIONS):
        got = [DIRECTIONS[j] for j in after[k]]
        if dr == 0 or dc == 0:
            # Straight: on, sideways both ways, diagonally forward both ways.
            side = [(1, 0), (-1, 0)] if dr == 0 else [(0, 1), (0, -1)]
            forward = [(1, dc), (-1, dc)] if dr == 0 else [(dr, 1), (dr, -1)]
            assert sorted(got) == sorted([(dr, dc)] + side + forward), (dr, dc)
        else:
            assert sorted(got) == sorted([(dr, dc), (dr, 0), (0, dc)]), (dr, dc)
        assert got[0] == (dr, dc) and len(set(got)) == len(got)


def _reference_tables(mask):
    """Return the tables' arrays by their definitions, cell by cell (padded, True: free)."""
    from usv_planner.jps import DIRECTIONS
    rows, cols = mask.shape
    free = np.zeros((rows + 2, cols + 2), dtype=bool)
    free[1:-1, 1:-1] = mask
    forced, reaches = {}, {}
    for k, (dr, dc) in enumerate(DIRECTIONS[:4]):
        f = np.zeros_like(free)
        for r in range(1, rows + 1):
            for c in range(1, cols + 1):
                if not free[r, c]:
                    continue
                pr, pc = r - dr, c - dc  # the predecessor on the run
                sides = [(1, 0), (-1, 0)] if dr == 0 else [(0, 1), (0, -1)]
                f[r, c] = any(free[r + sr, c + sc] and not free[pr + sr, pc + sc]
                              for sr, sc in sides)
        forced[k] = f
        m = np.zeros_like(free)
        for r in range(rows + 2):
            for c in range(cols + 2):
                i, j = r, c
                while free[i, j] and not f[i, j]:
                    i, j = i + dr, j + dc
                m[r, c] = bool(free[i, j] and f[i, j])
        reaches[k] = m
    turn, stop = {}, {}
    for k in range(4, 8):
        dr, dc = DIRECTIONS[k]
        kr, kc = DIRECTIONS.index((dr, 0)), DIRECTIONS.index((0, dc))
        t = np.zeros_like(free)
        ok = np.zeros_like(free)
        for r in range(1, rows + 1):
            for c in range(1, cols + 1):
                t[r, c] = free[r, c] and (reaches[kc][r, c + dc] or reaches[kr][r + dr, c])
                ok[r, c] = free[r, c + dc] and free[r + dr, c] and free[r + dr, c + dc]
        turn[k], stop[k] = t, t | ~ok | ~free
    return forced, turn, stop


@pytest.mark.parametrize('seed', range(6))
def test_the_tables_are_their_definitions_cell_by_cell(seed):
    rng = np.random.default_rng(77 + seed)
    for _ in range(4):
        mask = random_mask(rng, 'noise' if seed % 2 else 'rectangles')[:14, :14]
        tables = JumpTables(mask)
        forced, turn, stop = _reference_tables(mask)
        for k in range(4):
            got = np.frombuffer(tables._forced_bytes[k], dtype=bool).reshape(forced[k].shape)
            assert np.array_equal(got, forced[k]), k
        for k in range(4, 8):
            assert np.array_equal(tables.turn[k].reshape(turn[k].shape), turn[k]), k
            assert np.array_equal(tables.diagonal_stop[k].reshape(stop[k].shape), stop[k]), k


def test_on_open_water_only_the_turning_cell_is_a_jump_point():
    tables = JumpTables(np.ones((10, 10), dtype=bool))
    cells, cost, expanded = jps_cells(tables, (0, 0), (9, 9))  # on the diagonal
    assert expanded == 2 and cost == pytest.approx(9 * math.sqrt(2.0))
    assert cells == [(k, k) for k in range(10)]
    cells, cost, expanded = jps_cells(tables, (0, 0), (9, 4))  # diagonal to row... col 4, on
    assert expanded == 3 and cost == pytest.approx(4 * math.sqrt(2.0) + 5.0)
    assert cells == [(k, k) for k in range(5)] + [(k, 4) for k in range(5, 10)]
    cells, cost, expanded = jps_cells(tables, (9, 9), (5, 0))  # north-west, then west
    assert expanded == 3 and cost == pytest.approx(4 * math.sqrt(2.0) + 5.0)
    assert cells[4] == (5, 5) and cells[-1] == (5, 0)
    cells, cost, expanded = jps_cells(tables, (2, 7), (2, 1))  # straight west
    assert expanded == 2 and cells == [(2, c) for c in range(7, 0, -1)]
    assert all(type(v) is int for cell in cells for v in cell)
