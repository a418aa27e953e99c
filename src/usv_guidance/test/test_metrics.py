"""The shared metrics module on runs whose answers are known by hand."""

import math

import numpy as np
import pytest
from usv_guidance.metrics import effort_reduction_percent, ROW_FIELDS, run_metrics, summarize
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
    assert m['swing_over_90_ticks'] == 0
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
    assert effort_reduction_percent(1.5, 2.0) == pytest.approx(25.0)
    assert effort_reduction_percent(3.0, 2.0) == pytest.approx(-50.0)  # more effort: negative
    for baseline in (0.0, -1.0, math.inf, math.nan):
        assert math.isnan(effort_reduction_percent(0.25, baseline))


def test_summarize_ignores_missing_and_non_finite_values():
    got = summarize([3.0, None, math.nan, 1.0, math.inf, 8.0, -math.inf])
    assert got == {'mean': 4.0, 'min': 1.0, 'max': 8.0}
    for empty in ([], [None, math.nan, math.inf]):
        got = summarize(empty)
        assert set(got) == {'mean', 'min', 'max'} and all(math.isnan(v) for v in got.values())


def test_time_to_goal_counts_from_the_first_sample():
    t, pos, yaw = _still_team([[0.0, 50.0]])
    m = run_metrics(t + 100.0, pos, yaw, np.zeros((2, 0, 2)), PATH, goal_time_s=100.75)
    assert m['time_to_goal_s'] == pytest.approx(0.75)


def test_heading_change_wraps_and_swing_is_against_the_local_course():
    # A USV on the second (eastbound) leg: heading east is no swing at all; yaw steps across
    # +-pi count as the short way round.
    t = np.array([0.0, 1.0, 2.0])
    pos = np.array([[[40.0, 100.0]], [[50.0, 100.0]], [[60.0, 100.0]]])
    yaw = np.array([[0.0], [0.25], [-0.1]])
    m = run_metrics(t, pos, yaw, np.zeros((3, 0, 2)), PATH, None)
    assert m['max_heading_change_rad'] == pytest.approx(0.25)
    assert m['total_heading_change_rad'] == pytest.approx(0.6)
    assert m['distance_travelled_m'] == pytest.approx(20.0)
    yaw = np.array([[3.1], [-3.1], [3.1]])
    m = run_metrics(t, pos, yaw, np.zeros((3, 0, 2)), PATH, None)
    assert m['total_heading_change_rad'] == pytest.approx(4 * math.pi - 12.4)
    assert m['max_heading_change_rad'] == pytest.approx(3.1)


def test_closest_approach_is_at_the_same_instant_and_over_every_obstacle():
    t = np.array([0.0, 1.0])
    pos = np.array([[[0.0, 0.0]], [[0.0, 30.0]]])
    yaw = np.full((2, 1), math.pi / 2)
    # Obstacle 1 is at t = 0 where the USV will be at t = 1 (gone by then): no collision.
    # Obstacle 2 (the second column) passes 15 m off at t = 1; NaN where not yet present.
    obs = np.array([[[0.0, 30.0], [math.nan, math.nan]], [[0.0, 90.0], [15.0, 30.0]]])
    m = run_metrics(t, pos, yaw, obs, PATH, None)
    assert m['min_obstacle_distance_m'] == pytest.approx(15.0)
    assert m['collided'] is False
    absent = np.full((2, 1, 2), math.nan)
    assert run_metrics(t, pos, yaw, absent, PATH, None)['min_obstacle_distance_m'] == math.inf


def test_inter_usv_distance_is_the_closest_pair_at_one_instant():
    t = np.array([0.0, 1.0])
    pos = np.array([[[0.0, 0.0], [30.0, 40.0], [100.0, 0.0]],
                    [[0.0, 10.0], [0.0, 60.0], [6.0, 18.0]]]) + np.array([7.0, 3.0])
    yaw = np.full((2, 3), math.pi / 2)
    m = run_metrics(t, pos, yaw, np.zeros((2, 0, 2)), PATH, None)
    assert m['min_inter_usv_distance_m'] == pytest.approx(10.0)  # USVs 1 and 3 at t = 1
    alone = run_metrics(t, pos[:, :1], yaw[:, :1], np.zeros((2, 0, 2)), PATH, None)
    assert alone['min_inter_usv_distance_m'] == math.inf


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


def test_nearest_distances_at_one_instant_by_hand():
    from usv_guidance.metrics import nearest_distances

    team = [(0.0, 0.0), (30.0, 40.0), (0.0, 100.0)]
    obstacles = [(60.0, 80.0), (math.nan, math.nan), (0.0, -12.0)]
    d_obstacle, d_team = nearest_distances(team, obstacles)
    # usv 0: obstacle 2 at 12 m; usv 1: obstacle 0 at 50 m; usv 2: obstacle 0 at hypot(60, 20).
    assert d_obstacle.tolist() == pytest.approx([12.0, 50.0, math.hypot(60.0, 20.0)])
    # Team mates: 0-1 50 m, 1-2 hypot(30, 60), 0-2 100 m.
    assert d_team.tolist() == pytest.approx([50.0, 50.0, math.hypot(30.0, 60.0)])
    alone, nobody = nearest_distances([(1.0, 2.0)], np.zeros((0, 2)))
    assert alone.tolist() == [math.inf] and nobody.tolist() == [math.inf]
    # The per-tick value agrees with the run metric over a one-sample run.
    m = run_metrics(np.array([0.0]), np.array([team]), np.zeros((1, 3)),
                    np.array([obstacles]), np.array([[0.0, -50.0], [0.0, 150.0]]), None)
    assert m['min_obstacle_distance_m'] == pytest.approx(d_obstacle.min())
    assert m['min_inter_usv_distance_m'] == pytest.approx(d_team.min())


def test_swings_past_90_degrees_are_counted_over_the_usvs_and_not_at_90():
    t = np.arange(0.0, 6.0)
    pos = np.zeros((6, 2, 2))
    pos[:, :, 1] = 10.0 * t[:, None]
    pos[:, 1, 0] = 20.0
    yaw = np.full((6, 2), math.pi / 2)  # on the path's course, north
    yaw[1, 0] = math.pi / 2 + math.pi / 2  # exactly 90 degrees off: not past it
    yaw[2, 0] = math.pi / 2 + math.pi / 2 + 1e-6  # to port, just past
    yaw[3, 0] = -math.pi / 2  # turned round
    yaw[4, 1] = math.pi / 2 - 1.7  # to starboard, past
    m = run_metrics(t, pos, yaw, np.zeros((6, 0, 2)), PATH, goal_time_s=None)
    assert [u['swing_over_90_ticks'] for u in m['per_usv']] == [2, 1]
    assert m['swing_over_90_ticks'] == 3


def test_goal_distance_is_the_farthest_usv_from_the_paths_end_at_the_last_sample():
    # The path ends at (100, 0). The leader arrives; a follower lost behind it is 300 m
    # off at the last sample; what they were earlier does not count.
    path = np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]])
    t = np.array([0.0, 1.0, 2.0])
    pos = np.array([[[0.0, 0.0], [0.0, 10.0]],
                    [[50.0, 0.0], [-100.0, 10.0]],
                    [[97.0, 4.0], [-200.0, 0.0]]])
    m = run_metrics(t, pos, np.zeros((3, 2)), np.zeros((3, 0, 2)), path, goal_time_s=2.0)
    assert [u['goal_distance_m'] for u in m['per_usv']] == [5.0, 300.0]
    assert m['max_goal_distance_m'] == 300.0 and m['reached_goal']
    # The team at the goal: the farthest is the one a little farther.
    pos[-1, 1] = (100.0, 30.0)
    m = run_metrics(t, pos, np.zeros((3, 2)), np.zeros((3, 0, 2)), path, goal_time_s=2.0)
    assert m['max_goal_distance_m'] == 30.0
    assert 'max_goal_distance_m' in ROW_FIELDS


def _half_plane(points):
    """Water south of y = 10 m, land north of it: the signed distance from land [m]."""
    return 10.0 - np.asarray(points, dtype=float).reshape(-1, 2)[:, 1]


def test_land_clearance_and_time_aground():
    # USV 0 sails north at 2 m/s across the shore at y = 10 m; USV 1 keeps 40 m south of it.
    t = np.arange(0.0, 11.0)
    pos = np.zeros((11, 2, 2))
    pos[:, 0, 1] = 2.0 * t - 4.0   # -4 .. 16 m: on land from t = 7 s (y = 10 exactly: 0)
    pos[:, 1, 1] = -30.0
    m = run_metrics(t, pos, np.full((11, 2), math.pi / 2), np.zeros((11, 0, 2)), PATH, None,
                    land=_half_plane, hull_radii=[2.5, 1.0])
    u0, u1 = m['per_usv']
    # Samples at y = 12, 14 (t = 8, 9) count 1 s each; the last (t = 10, y = 16) does not.
    assert u0['aground_s'] == pytest.approx(2.0)
    assert u0['min_land_clearance_m'] == pytest.approx(10.0 - 16.0 - 2.5)
    assert u1['aground_s'] == 0.0
    assert u1['min_land_clearance_m'] == pytest.approx(40.0 - 1.0)
    assert m['aground_s'] == pytest.approx(2.0)
    assert m['min_land_clearance_m'] == pytest.approx(-8.5)


def test_land_fields_unmeasured_without_a_map_and_clear_in_open_water():
    from usv_guidance.metrics import open_water
    t = np.arange(0.0, 3.0)
    pos = np.zeros((3, 1, 2))
    yaw = np.zeros((3, 1))
    m = run_metrics(t, pos, yaw, np.zeros((3, 0, 2)), PATH, None)
    assert math.isnan(m['min_land_clearance_m']) and math.isnan(m['aground_s'])
    m = run_metrics(t, pos, yaw, np.zeros((3, 0, 2)), PATH, None, land=open_water)
    assert m['min_land_clearance_m'] == math.inf and m['aground_s'] == 0.0
    # Hull radii default to points.
    m = run_metrics(t, pos, yaw, np.zeros((3, 0, 2)), PATH, None, land=_half_plane)
    assert m['min_land_clearance_m'] == pytest.approx(10.0)
