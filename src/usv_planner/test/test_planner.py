"""The constrained A* is optimal on its graph, keeps the clearance and names its errors."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from usv_planner.cli import main as cli_main
from usv_planner.map_io import HarborMap, load_map
from usv_planner.maps import DEFAULT_MAP
from usv_planner.planner import (_fast_len, clearance_m, EndpointError, fft_convolve_same,
                                 NoPathError, plan_path, PlannerConfig, segment_cells,
                                 traversable_mask)

START, GOAL = (2160.0, 1430.0), (1690.0, 6000.0)


def dijkstra_cost(mask, start, goal, res):
    """Shortest 8-connected path cost [m] by scipy's Dijkstra (no corner cutting)."""
    from test_jps import graph_costs

    return graph_costs(mask, start)[goal] * res


def random_harbor(rng, rows=60, cols=80, land=0.25):
    occ = np.where(rng.random((rows, cols)) < land, 100, 0).astype(np.int8)
    return HarborMap(occupancy=occ, resolution=2.5)


def brute_force_mask(harbor, d_s):
    """Water cells whose centre is at least d_s [m] from every land cell centre."""
    land = np.argwhere(~harbor.water)
    mask = harbor.water.copy()
    for r, c in np.argwhere(harbor.water):
        d = harbor.resolution * np.hypot(*(land - (r, c)).T).min() if len(land) else np.inf
        mask[r, c] = d >= d_s
    return mask


@pytest.mark.parametrize('seed', range(6))
def test_the_safety_distance_mask_equals_a_brute_force_one(seed):
    rng = np.random.default_rng(100 + seed)
    harbor = random_harbor(rng, 30, 40, land=0.03)
    for d_s in (0.0, 2.5, 4.0, 7.5, 12.5):
        expected = brute_force_mask(harbor, d_s)
        assert np.array_equal(traversable_mask(harbor, d_s), expected), d_s
    # The distance bites: at 7.5 m (three cells) a sizeable share of the water is refused.
    assert traversable_mask(harbor, 7.5).sum() < 0.8 * harbor.water.sum()


def test_the_fft_length_is_the_least_5_smooth_one():
    def smooth(n):
        for p in (2, 3, 5):
            while n % p == 0:
                n //= p
        return n == 1
    for n in range(1, 700):
        assert _fast_len(n) == next(m for m in range(n, 2 * n + 2) if smooth(m)), n


@pytest.mark.parametrize('shape, kernel', [((7, 9), (3, 3)), ((30, 20), (7, 5)),
                                           ((6, 6), (9, 9)), ((11, 4), (4, 6)), ((1, 1), (1, 1))])
def test_the_fft_convolution_is_the_direct_one_cropped_to_the_image(shape, kernel):
    rng = np.random.default_rng(sum(shape) + sum(kernel))
    a, k = rng.random(shape), rng.random(kernel)
    full = np.zeros((shape[0] + kernel[0] - 1, shape[1] + kernel[1] - 1))
    for i, j in np.ndindex(*kernel):
        full[i:i + shape[0], j:j + shape[1]] += k[i, j] * a
    r0, r1 = (kernel[0] - 1) // 2, (kernel[1] - 1) // 2
    expected = full[r0:r0 + shape[0], r1:r1 + shape[1]]
    got = fft_convolve_same(a, k)
    assert got.shape == shape and np.allclose(got, expected, rtol=0, atol=1e-12)
    assert fft_convolve_same(a.astype(np.float32), k.astype(np.float32)).dtype == np.float32


def test_the_fast_mask_equals_the_distance_transform_one_on_the_shipped_map():
    harbor = load_map(DEFAULT_MAP)
    clearance = clearance_m(harbor)
    for d_s in (0.0, 3.6, 36.0, 72.0, 72.1, 150.0):
        fast = traversable_mask(harbor, d_s)
        assert np.array_equal(fast, traversable_mask(harbor, d_s, clearance)), d_s
    # The planner's mask is the fast one, and an endpoint inside d_s still names its clearance.
    near = np.argwhere(harbor.water & (clearance > 10.0) & (clearance < 60.0))[0]
    with pytest.raises(EndpointError, match=r'clearance \d+\.\d m < d_s = 72.0 m'):
        plan_path(harbor, harbor.cell_to_world(*near), GOAL)


@pytest.mark.parametrize('seed', range(12))
def test_optimal_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    # Dense land with d_s up to one cell, or sparse land with d_s of two to three cells, so
    # the safety distance closes passages as well as narrowing them.
    if seed % 2:
        harbor, d_s = random_harbor(rng), float(rng.choice([0.0, 2.5]))
    else:
        harbor, d_s = random_harbor(rng, land=0.04), float(rng.choice([5.0, 7.5]))
    mask = traversable_mask(harbor, d_s)
    free = np.argwhere(mask)
    s, g = free[rng.integers(len(free))], free[rng.integers(len(free))]
    start, goal = harbor.cell_to_world(*s), harbor.cell_to_world(*g)
    expected = dijkstra_cost(mask, tuple(s), tuple(g), harbor.resolution)
    if not math.isfinite(expected):
        with pytest.raises(NoPathError):
            plan_path(harbor, start, goal, PlannerConfig(d_s))
        return
    plan = plan_path(harbor, start, goal, PlannerConfig(d_s))
    assert plan.grid_cost_m == pytest.approx(expected, rel=1e-9)
    assert_segments_clear(harbor, mask, plan.waypoints)
    assert plan.waypoints[0] == start and plan.waypoints[-1] == goal


def test_optimal_on_shipped_map():
    harbor = load_map(DEFAULT_MAP)
    clearance = clearance_m(harbor)
    plan = plan_path(harbor, START, GOAL, PlannerConfig(72.0), clearance=clearance)
    mask = traversable_mask(harbor, 72.0, clearance)
    expected = dijkstra_cost(mask, harbor.world_to_cell(*START), harbor.world_to_cell(*GOAL),
                             harbor.resolution)
    assert plan.grid_cost_m == pytest.approx(expected, rel=1e-9)
    assert_segments_clear(harbor, mask, plan.waypoints)
    # The polyline is never longer than the cell path it simplifies (plus the end offsets).
    assert plan.path_length_m <= plan.grid_cost_m + 2 * harbor.resolution
    # Every cell of the cell path has the clearance.
    assert all(clearance[c] >= 72.0 for c in plan.cells)


def assert_segments_clear(harbor, mask, waypoints):
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        # Independent check: dense sampling (a tenth of a cell) along the segment.
        n = int(math.hypot(b[0] - a[0], b[1] - a[1]) / (0.1 * harbor.resolution)) + 2
        for t in np.linspace(0.0, 1.0, n):
            cell = harbor.world_to_cell(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            assert cell is not None and mask[cell], f'segment {a} -> {b} leaves the clearance'


def test_supercover_holds_every_cell_the_segment_crosses():
    harbor = HarborMap(occupancy=np.zeros((10, 10), dtype=np.int8), resolution=1.0)
    cells = {tuple(c) for c in segment_cells(harbor, (0.5, 0.5), (3.5, 1.5))}
    assert {(0, 0), (0, 1), (1, 2), (1, 3)} <= cells
    assert all(0 <= r <= 1 for r, _ in cells)


def test_max_spacing_splits_segments():
    harbor = load_map(DEFAULT_MAP)
    plan = plan_path(harbor, START, GOAL, PlannerConfig(72.0, 100.0))
    steps = np.hypot(*np.diff(np.asarray(plan.waypoints), axis=0).T)
    assert steps.max() <= 100.0 + 1e-9


def test_resample_splits_each_leg_into_equal_parts_and_length_sums_them():
    from usv_planner.planner import polyline_length, resample

    pts = [(1.0, 2.0), (11.0, 2.0), (11.0, 5.0), (11.0, 5.5)]
    out = resample(pts, 4.0)
    assert np.asarray(out) == pytest.approx(np.array(
        [(1.0, 2.0), (1.0 + 10 / 3, 2.0), (1.0 + 20 / 3, 2.0), (11.0, 2.0), (11.0, 5.0),
         (11.0, 5.5)]))
    assert out[3] == (11.0, 2.0) and out[-1] == (11.0, 5.5)  # corners kept exactly
    assert resample(pts, 0.0) == pts
    half = resample([(0.0, 0.0), (0.0, 2.0)], 0.5)
    assert np.asarray(half) == pytest.approx(np.array(
        [(0.0, 0.0), (0.0, 0.5), (0.0, 1.0), (0.0, 1.5), (0.0, 2.0)]))
    assert resample([(0.0, 0.0), (8.0, 0.0)], 4.0) == [(0.0, 0.0), (4.0, 0.0), (8.0, 0.0)]
    # The leg's end is the corner itself, not a + 1.0 (b - a) (0.3 + 0.6 is not 0.9).
    assert resample([(0.3, 0.0), (0.9, 0.0)], 0.25)[-1] == (0.9, 0.0)
    assert polyline_length(pts) == pytest.approx(13.5)
    assert polyline_length([(0.0, 0.0), (3.0, 4.0), (3.0, 10.0)]) == pytest.approx(11.0)


@pytest.mark.parametrize('start, reason', [
    ((-50.0, 10.0), 'off_map'), ((1.0e5, 1.0e5), 'off_map'), ((200.0, 6000.0), 'on_land'),
    ((1580.0, 5960.0), 'inside_safety_distance'), ((math.nan, 0.0), 'not_finite')])
def test_endpoint_errors_name_the_reason(start, reason):
    harbor = load_map(DEFAULT_MAP)
    with pytest.raises(EndpointError) as err:
        plan_path(harbor, start, GOAL)
    assert err.value.reason == reason and str(err.value).startswith('start (')
    with pytest.raises(EndpointError) as err:
        plan_path(harbor, START, start)
    assert err.value.reason == reason and str(err.value).startswith('goal (')


def test_no_path_between_two_basins():
    occ = np.zeros((20, 20), dtype=np.int8)
    occ[:, 10] = 100
    harbor = HarborMap(occupancy=occ, resolution=1.0)
    with pytest.raises(NoPathError) as err:
        plan_path(harbor, (2.5, 3.5), (17.5, 16.5), PlannerConfig(0.0))
    assert err.value.reason == 'no_path'
    assert 'no path from start (2.5, 3.5) m to goal (17.5, 16.5) m' in str(err.value)


def test_cli_json_and_mask(tmp_path, capsys):
    mask_file = tmp_path / 'mask.npy'
    assert cli_main(['--start', '2160,1430', '--goal', '1690,6000', '--json',
                     '--export-free-mask', str(mask_file)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['waypoints'][0] == [2160.0, 1430.0] and out['waypoints'][-1] == [1690.0, 6000.0]
    assert {'path_length_m', 'grid_cost_m', 'expanded', 'plan_time_s'} <= set(out)
    mask = np.load(mask_file)
    harbor = load_map(DEFAULT_MAP)
    assert mask.dtype == bool and mask.shape == harbor.shape
    assert mask[harbor.world_to_cell(2160.0, 1430.0)]


@pytest.mark.parametrize('args', [
    ['--start', '0,0', '--goal', '200,6000'],           # goal on land
    ['--start', 'a,b', '--goal', '1,1'],                # not numbers
    ['--map', '/no/such.yaml', '--start', '1,1', '--goal', '2,2'],
    ['--start', '2160,1430', '--goal', '1690,6000', '--safety-distance', '-3'],
])
def test_cli_bad_input_is_one_line_and_exit_2(args):
    proc = subprocess.run([sys.executable, '-m', 'usv_planner.cli'] + args,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('usv-plan: error:'), proc.stderr


def test_segment_clear_on_the_edge_cells_and_off_the_map():
    from usv_planner.planner import segment_clear

    harbor = HarborMap(np.zeros((10, 20), dtype=np.int8), 1.0, (0.0, 0.0, 0.0))
    mask = harbor.water
    # Along the first and last row and column: every cell on the map and water.
    for a, b in (((0.5, 0.5), (19.5, 0.5)), ((0.5, 0.5), (0.5, 9.5)),
                 ((0.5, 9.5), (19.5, 9.5)), ((19.5, 0.5), (19.5, 9.5))):
        assert segment_clear(harbor, mask, a, b), (a, b)
    # Leaving the map on any side is not clear.
    for b in ((-0.5, 5.0), (5.0, -0.5), (20.5, 5.0), (5.0, 10.5)):
        assert not segment_clear(harbor, mask, (5.5, 5.5), b), b
    blocked = mask.copy()
    blocked[5, 10] = False
    assert not segment_clear(harbor, blocked, (0.5, 5.5), (19.5, 5.5))
    assert segment_clear(harbor, blocked, (0.5, 4.5), (19.5, 4.5))


def test_simplify_keeps_only_the_corners_line_of_sight_allows():
    from usv_planner.planner import simplify

    harbor = HarborMap(np.zeros((30, 30), dtype=np.int8), 1.0, (0.0, 0.0, 0.0))
    mask = harbor.water.copy()
    straight = [(0.5 + k, 2.5) for k in range(25)]
    assert simplify(harbor, mask, straight) == [straight[0], straight[-1]]
    # An L around a block of land: the corner must stay, nothing else.
    mask[5:30, 5:30] = False
    ell = [(2.5, 28.5 - k) for k in range(27)] + [(3.5 + k, 1.5) for k in range(26)]
    out = simplify(harbor, mask, ell)
    assert out[0] == ell[0] and out[-1] == ell[-1] and len(out) == 3
    from usv_planner.planner import segment_clear
    assert all(segment_clear(harbor, mask, a, b) for a, b in zip(out, out[1:]))


def test_the_octile_heuristic_guides_the_search_and_the_result_reports_it():
    harbor = HarborMap(np.zeros((60, 60), dtype=np.int8), 1.0)
    # On open water the heuristic is exact: a straight query expands the 51 cells of the line.
    astar = PlannerConfig(0.0, search='astar')
    plan = plan_path(harbor, (5.5, 2.5), (5.5, 52.5), astar)
    assert plan.expanded == 51 and plan.grid_cost_m == 50.0
    assert 0.0 < plan.search_time_s <= plan.plan_time_s
    diagonal = plan_path(harbor, (2.5, 2.5), (42.5, 32.5), astar)
    assert diagonal.grid_cost_m == pytest.approx(10.0 + 30.0 * math.sqrt(2.0))
    assert diagonal.expanded <= 70  # a weaker heuristic would flood the open water
    assert diagonal.path_length_m == pytest.approx(50.0)  # one straight segment
    # JPS on open water: no obstacle, no jump point but the goal: start and goal expanded
    # (the diagonal one turns once, where it meets the goal's column).
    jps = plan_path(harbor, (5.5, 2.5), (5.5, 52.5), PlannerConfig(0.0))
    assert jps.expanded == 2 and jps.grid_cost_m == 50.0
    jps = plan_path(harbor, (2.5, 2.5), (42.5, 32.5), PlannerConfig(0.0))
    assert jps.expanded == 3 and jps.grid_cost_m == pytest.approx(10.0 + 30.0 * math.sqrt(2.0))
    assert 0.0 < jps.search_time_s <= jps.plan_time_s


def test_planner_config_and_an_all_water_map():
    from usv_planner.planner import clearance_m

    for bad, name in (({'safety_distance_m': -1.0}, 'safety_distance_m'),
                      ({'safety_distance_m': math.nan}, 'safety_distance_m'),
                      ({'safety_distance_m': 5.0, 'max_spacing_m': -2.0}, 'max_spacing_m'),
                      ({'safety_distance_m': 5.0, 'max_spacing_m': math.inf},
                       'max_spacing_m')):
        with pytest.raises(ValueError, match=f'^{name} must be >= 0, got '):
            PlannerConfig(**bad)
    water = HarborMap(np.zeros((4, 6), dtype=np.int8), 2.0)
    c = clearance_m(water)
    assert c.shape == (4, 6) and np.all(np.isinf(c))


def test_off_map_message_names_the_grid():
    harbor = HarborMap(np.zeros((4, 6), dtype=np.int8), 2.0, (10.0, 20.0, 0.0))
    with pytest.raises(EndpointError, match=r'off the map \(6 x 4 cells of 2.0 m from origin '
                                            r'\(10.0, 20.0\)\)'):
        plan_path(harbor, (0.0, 0.0), (13.0, 23.0), PlannerConfig(0.0))
