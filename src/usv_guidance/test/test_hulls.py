"""Ship-sized obstacles: repulsion, weights and metrics count between hulls (hand-checked)."""

import math

import numpy as np
from usv_guidance import potentials
from usv_guidance.metrics import run_metrics


def test_repulsion_between_hulls_by_hand():
    # USV at the origin, the obstacle's centre 100 m east, hull radii summing to 60 m:
    # 40 m between the hulls; d_repel = 120 m, so gap = 80 m.
    u, gx, gy = potentials.moving_terms(0.0, 0.0, [(100.0, 0.0)], [0.5], 0.01, 120.0, 60.0)
    assert math.isclose(u, 0.5 * 0.5 * 0.01 * 80.0 ** 2)
    # grad = -w eta_3 gap (r - m) / |r - m| = -0.5 * 0.01 * 80 * (-1) = +0.4 (away: -grad).
    assert math.isclose(gx, 0.4) and gy == 0.0
    # Points (clearance 0): the paper's field, bit for bit.
    assert potentials.moving_terms(3.0, 4.0, [(50.0, 20.0)], [1.0], 0.02, 120.0) == \
        potentials.moving_terms(3.0, 4.0, [(50.0, 20.0)], [1.0], 0.02, 120.0, 0.0)
    # Beyond d_repel between the hulls: nothing.
    assert potentials.moving_terms(0.0, 0.0, [(190.0, 0.0)], [1.0], 0.01, 120.0, 60.0) == (
        0.0, 0.0, 0.0)


def test_metrics_count_between_hulls():
    t = np.array([0.0, 1.0])
    pos = np.array([[[0.0, 0.0]], [[1.0, 0.0]]])
    yaw = np.zeros((2, 1))
    obs = np.array([[[50.0, 0.0]], [[50.0, 0.0]]])
    path = np.array([[0.0, 0.0], [100.0, 0.0]])
    points = run_metrics(t, pos, yaw, obs, path, None, 10.0)
    hulls = run_metrics(t, pos, yaw, obs, path, None, 10.0, clearance=np.array([[45.0]]))
    assert points['min_obstacle_distance_m'] == 49.0 and not points['collided']
    assert hulls['min_obstacle_distance_m'] == 4.0 and hulls['collided']
