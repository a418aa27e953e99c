"""The land field's signed distance (``LandField.clearance``) on maps drawn by hand."""

import math

import numpy as np
import pytest
from usv_guidance.land import LandField
from usv_planner.map_io import HarborMap


def _map(occ, resolution=2.0, origin=(-10.0, -20.0, 0.0)):
    return LandField(HarborMap(np.asarray(occ, dtype=np.int8), resolution, origin))


def test_clearance_in_water_is_the_distance_to_the_nearest_land_cell_centre():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100                                # land from col 6: x >= 2 m
    land = _map(occ)
    pts = np.array([[-9.0, -19.0], [0.3, -11.0], [-3.5, 0.5]])
    assert land.clearance(pts) == pytest.approx([land.distance(x, y) for x, y in pts])
    # Next to the shore, half a cell and more: never 0 in water.
    assert land.clearance(np.array([[1.99, -15.0]]))[0] == pytest.approx(1.01)


def test_clearance_on_land_is_minus_the_depth_to_the_nearest_water_cell_centre():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100                                # col 5 the last water (centre x = 1 m)
    land = _map(occ)
    # Cells 6, 7, 9 hold x = 2.5, 5.9, 9.9 m: 1, 2 and 4 cells (of 2 m) from col 5.
    got = land.clearance(np.array([[2.5, -15.0], [5.9, -3.0], [9.9, -1.0]]))
    assert got == pytest.approx([-2.0, -4.0, -8.0])
    # Unknown cells count as land, as everywhere in the field.
    occ[0, 0] = -1
    assert _map(occ).clearance(np.array([[-9.0, -19.0]]))[0] == pytest.approx(-2.0)


def test_clearance_is_inf_off_the_map_and_without_land():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100
    land = _map(occ)
    off = land.clearance(np.array([[-10.5, -5.0], [0.0, -0.01], [math.nan, -5.0], [0.0, 0.01]]))
    assert off[0] == off[2] == off[3] == math.inf
    assert math.isfinite(off[1])
    assert np.all(_map(np.zeros((5, 5))).clearance(np.array([[0.0, -15.0], [1.0, 1.0]]))
                  == math.inf)
    assert land.clearance(np.empty((0, 2))).shape == (0,)


def test_clearance_follows_a_rotated_map():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100                                # land from grid x = 12 m
    land = _map(occ, 2.0, (0.0, 0.0, math.pi / 2))  # grid x runs north
    assert land.clearance(np.array([[-5.0, 13.0]]))[0] == pytest.approx(-2.0)
    assert land.clearance(np.array([[-5.0, 9.0]]))[0] == pytest.approx(
        land.distance(-5.0, 9.0))
    assert land.clearance(np.array([[-5.0, 9.0]]))[0] > 0.0


def test_eq8_point_in_water_is_the_nearest_land_cell_and_on_land_pushes_to_water():
    from usv_guidance.potentials import static_terms

    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100                                # land from x = 2 m; last water col 5
    land = _map(occ)
    assert land.static_point(-3.0, -15.0) == land.nearest_land(-3.0, -15.0)
    # 3.9 m onto land (cell 7, centre x = 5): the nearest water cell's centre is x = 1 m,
    # due west; o_l half a cell (1 m) east of the USV, so Eq. (8) pushes it west.
    ox, oy = land.static_point(5.9, -15.0)
    assert (ox, oy) == pytest.approx((6.9, -15.0))
    _, gx, gy = static_terms(5.9, -15.0, [(ox, oy)], 1.0, 60.0)
    assert -gx < 0.0 and gy == pytest.approx(0.0)    # the force (-grad) points west
    # ... as hard as half a cell off the shore in water.
    _, wx, _ = static_terms(0.0, -15.0, [(1.0, -15.0)], 1.0, 60.0)
    assert gx == pytest.approx(wx)
    assert land.static_point(-10.5, -15.0) is None   # off the map
    assert _map(np.zeros((5, 5))).static_point(-5.0, -15.0) is None  # no land
    full = _map(np.full((5, 5), 100))               # no water: the own cell, as before
    assert full.static_point(-9.0, -19.0) == full.nearest_land(-9.0, -19.0)


def test_eq8_point_on_land_looks_for_water_not_the_own_cell_in_either_axis():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100                                # water west of x = 2 m
    land = _map(occ)
    # West of its cell's centre (x = 5): the push is still west, toward the water.
    assert land.static_point(4.5, -15.0) == pytest.approx((5.5, -15.0))
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[7:, :] = 100                                # land from y = -6 m; water south
    land = _map(occ)
    # On row 8 (centre y = -3); the nearest water is row 6 (y = -7), due south.
    assert land.static_point(-3.0, -2.5) == pytest.approx((-3.0, -1.5))
    # Diagonal: a corner of water to the south-west.
    occ = np.full((10, 10), 100, dtype=np.int8)
    occ[0, 0] = 0                                   # water only at (-9, -19)
    land = _map(occ)
    ox, oy = land.static_point(-5.0, -15.0)
    assert (ox, oy) == pytest.approx((-5.0 + 1.0 / math.sqrt(2), -15.0 + 1.0 / math.sqrt(2)))


def test_clearance_at_the_map_edges_and_of_a_map_without_land():
    occ = np.zeros((10, 10), dtype=np.int8)
    occ[:, 6:] = 100
    land = _map(occ)
    # The map spans x in [-10, 10), y in [-20, 0): its far edges are off it.
    edges = land.clearance(np.array([[10.0, -15.0], [0.0, 0.0], [-10.0, -20.0]]))
    assert edges[0] == math.inf and edges[1] == math.inf and math.isfinite(edges[2])
    water = _map(np.zeros((10, 10), dtype=np.int8))
    assert water.clearance(np.array([[0.0, -15.0]]))[0] == math.inf
    assert water.distance(0.0, -15.0) == math.inf
