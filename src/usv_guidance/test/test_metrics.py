"""The shared metrics module on runs whose answers are known by hand."""

import math

import numpy as np
import pytest
from usv_guidance.metrics import effort_reduction_percent, ROW_FIELDS, run_metrics
from usv_guidance.path_geometry import cross_track_error

PATH = np.array([[0.0, 0.0], [0.0, 100.0], [100.0, 100.0]])


def test_cross_track_error_to_the_polyline():
    pts = np.array([[5.0, 50.0], [-3.0, -4.0], [50.0, 90.0], [50.0, 130.0], [130.0, 96.0],
                    [-1.0, 100.5]])
    # Astern of the start and beyond the goal the end segments extend as rays.
    assert cross_track_error(pts, PATH) == pytest.approx([5.0, 3.0, 10.0, 30.0, 4.0,
                                                          math.hypot(1.0, 0.5)])


def test_run_metrics_fields_and_values():
    t = np.arange(0.0, 5.0)
    # USV 0 on the path heading north; USV 1 20 m east, swinging 0.3 rad off the course.
    pos = np.zeros((5, 2, 2))
    pos[:, 0, 1] = 10.0 * t
    pos[:, 1, 0] = 20.0
    pos[:, 1, 1] = 10.0 * t
    yaw = np.full((5, 2), math.pi / 2)
    yaw[2, 1] += 0.3
    obs = np.stack([np.full(5, 0.0), 80.0 - 10.0 * t], axis=1)[:, None, :]
    m = run_metrics(t, pos, yaw, obs, PATH, goal_time_s=4.0)
    assert set(ROW_FIELDS) <= set(m)
    assert m['max_cross_track_m'] == pytest.approx(20.0)
    assert m['mean_cross_track_m'] == pytest.approx(10.0)
    assert m['max_heading_change_rad'] == pytest.approx(0.3)
    assert m['total_heading_change_rad'] == pytest.approx(0.3)  # mean of 0 and 0.6
    assert m['min_obstacle_distance_m'] == pytest.approx(0.0)
    assert m['collided'] is True
    assert m['min_inter_usv_distance_m'] == pytest.approx(20.0)
    assert m['time_to_goal_s'] == 4.0 and m['reached_goal'] is True
    assert m['distance_travelled_m'] == pytest.approx(40.0)
    never = run_metrics(t, pos, yaw, np.zeros((5, 0, 2)), PATH, goal_time_s=None)
    assert math.isnan(never['time_to_goal_s']) and never['reached_goal'] is False
    assert never['min_obstacle_distance_m'] == math.inf and never['collided'] is False


def test_effort_reduction():
    assert effort_reduction_percent(0.25, 1.0) == pytest.approx(75.0)
    assert math.isnan(effort_reduction_percent(0.25, 0.0))


def _still_team(points):
    """Two samples of a team standing at ``points`` (n, 2), heading north."""
    pos = np.repeat(np.asarray(points, dtype=float)[None], 2, axis=0)
    return np.array([0.0, 1.0]), pos, np.full(pos.shape[:2], math.pi / 2)


def test_collision_threshold_is_strict_at_the_paper_10_m():
    t, pos, yaw = _still_team([[0.0, 50.0]])
    for gap, hit in ((9.99, True), (10.0, False), (10.01, False), (19.0, False)):
        obs = np.array([[[gap, 50.0]], [[gap, 50.0]]])
        m = run_metrics(t, pos, yaw, obs, PATH, None)
        assert m['min_obstacle_distance_m'] == pytest.approx(gap)
        assert m['collided'] is hit


def test_closest_approach_is_over_every_usv_not_the_first():
    # USV 3 (the last) passes the obstacle at 7 m; the first is 60 m away: a collision.
    t, pos, yaw = _still_team([[0.0, 40.0], [-30.0, 10.0], [53.0, 100.0]])
    obs = np.array([[[60.0, 100.0]], [[60.0, 100.0]]])
    m = run_metrics(t, pos, yaw, obs, PATH, None)
    assert m['min_obstacle_distance_m'] == pytest.approx(7.0)
    assert [u['min_obstacle_distance_m'] for u in m['per_usv']] == pytest.approx(
        [math.hypot(60.0, 60.0), math.hypot(90.0, 90.0), 7.0])
    assert m['collided'] is True


def test_centroid_cross_track_cancels_a_symmetric_formation():
    # A wedge about the path (x = 0): the worst vessel is 25 m off, the centroid on the line.
    t, pos, yaw = _still_team([[0.0, 50.0], [-25.0, 20.0], [25.0, 20.0]])
    m = run_metrics(t, pos, yaw, np.zeros((2, 0, 2)), PATH, None)
    assert m['max_cross_track_m'] == pytest.approx(25.0)
    assert m['max_centroid_cross_track_m'] == pytest.approx(0.0, abs=1e-12)
    # Shifted 6 m east as a whole: the centroid is 6 m off.
    shifted = pos + np.array([6.0, 0.0])
    m = run_metrics(t, shifted, yaw, np.zeros((2, 0, 2)), PATH, None)
    assert m['max_centroid_cross_track_m'] == pytest.approx(6.0)
    assert m['mean_centroid_cross_track_m'] == pytest.approx(6.0)


def test_guard_ticks_count_replaced_commands_only():
    t, pos, yaw = _still_team([[0.0, 50.0], [5.0, 40.0]])
    # States: off 0, pass 1, safe 2, emergency 3 (NaN: no output at the final sample).
    guard = np.array([[1.0, 2.0], [3.0, math.nan]])
    m = run_metrics(t, pos, yaw, np.zeros((2, 0, 2)), PATH, None, guard=guard)
    assert m['guard_acted_ticks'] == 2 and m['guard_emergency_ticks'] == 1
    m = run_metrics(t, pos, yaw, np.zeros((2, 0, 2)), PATH, None)
    assert m['guard_acted_ticks'] == 0 and m['guard_emergency_ticks'] == 0
