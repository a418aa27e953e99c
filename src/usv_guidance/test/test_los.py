"""The leader's lookahead LOS point and the bounded attraction of Eq. (6) on it."""

import math

import pytest
from usv_guidance.guidance import UsvGuidance
from usv_guidance.params import GuidanceParams
from usv_guidance.waypoints import WaypointTracker
from usv_msgs_py.domain import UsvLimits, UsvState, WaypointPath

BENT = WaypointPath.from_points([(0.0, 0.0), (0.0, 100.0), (100.0, 100.0)])


def test_los_point_lies_the_lookahead_past_the_projection():
    w = WaypointTracker(WaypointPath.from_points([(0.0, 0.0), (0.0, 1000.0)]), 40.0)
    assert w.los_point(-30.0, 200.0, 80.0) == pytest.approx((0.0, 280.0))
    # Behind the start: the projection is clamped to the segment's start.
    assert w.los_point(5.0, -50.0, 80.0) == pytest.approx((0.0, 80.0))


def test_los_point_continues_onto_the_next_segment_and_stops_at_the_goal():
    w = WaypointTracker(BENT, 10.0)
    w.update(0.0, 60.0)
    assert w.los_point(0.0, 60.0, 80.0) == pytest.approx((40.0, 100.0))
    w.update(90.0, 100.0)
    assert w.los_point(90.0, 100.0, 80.0) == pytest.approx((100.0, 100.0))


def test_leader_attraction_points_along_the_los_heading_with_bounded_size():
    params = GuidanceParams(los_lookahead_m=80.0, eta_2=0.01)
    path = WaypointPath.from_points([(0.0, 0.0), (0.0, 2000.0)])
    g = UsvGuidance(1, 1, UsvLimits(6.0, 7.0), 'aw', params, path, 0.1)
    e = 30.0  # to starboard (east) of a path heading north
    out = g.step({1: UsvState(e, 500.0, math.pi / 2, 4.0, 0.0, 0)}, [])
    fx, fy = out.force_waypoint
    # chi_p + atan(-e / Delta) with chi_p = north and e measured to starboard: toward port.
    assert math.atan2(fy, fx) == pytest.approx(math.pi / 2 + math.atan(e / 80.0))
    # Its size depends on e and Delta only (eta_2 sqrt(Delta^2 + e^2)), not on the goal 1.5 km
    # away, which the waypoint form of Eq. (6) would pull with 15 m/s^2.
    assert math.hypot(fx, fy) == pytest.approx(0.01 * math.hypot(80.0, e))


LINE = WaypointPath.from_points([(0.0, 0.0), (0.0, 100.0), (0.0, 200.0), (0.0, 300.0)])


def test_a_waypoint_is_reached_on_the_acceptance_radius_and_passed_at_its_projection():
    w = WaypointTracker(LINE, 10.0)
    assert (w.target, w.last, w.index) == ((0.0, 100.0), 3, 1)
    assert w.update(0.0, 89.9) == 1
    assert w.update(0.0, 90.0) == 2  # on the radius counts
    w = WaypointTracker(LINE, 10.0)
    assert w.update(50.0, 99.9) == 1  # wide of it, not yet level with it
    assert w.update(50.0, 100.0) == 2  # level with it: passed
    w = WaypointTracker(LINE, 10.0)
    assert w.update(0.0, 250.0) == 3  # several at once
    assert w.update(0.0, 400.0) == 3  # never past the goal
    assert not w.reached_goal(0.0, 289.9) and w.reached_goal(0.0, 290.0)
    assert w.reached_goal(10.0, 300.0) and not w.reached_goal(10.01, 300.0)


def test_a_segment_of_no_length_neither_passes_nor_divides_by_zero():
    w = WaypointTracker(WaypointPath.from_points([(0.0, 0.0), (0.0, 0.0), (0.0, 50.0)]), 1.0)
    assert not w._passed(5.0, 5.0)
    assert w.los_point(5.0, 5.0, 10.0) == (0.0, 0.0)


def test_los_point_ends_exactly_on_a_waypoint_and_on_the_goal():
    w = WaypointTracker(LINE, 1.0)
    assert w.los_point(3.0, 40.0, 60.0) == (0.0, 100.0)  # remaining == left: the waypoint
    assert w.los_point(3.0, 40.0, 110.0) == pytest.approx((0.0, 150.0))
    assert w.los_point(3.0, 40.0, 1000.0) == (0.0, 300.0)  # stops at the goal
    w.update(0.0, 300.0)
    assert w.los_point(0.0, 300.0, 50.0) == (0.0, 300.0)  # at the goal: no length left
    w = WaypointTracker(LINE, 1.0)
    # Past the segment's end (before update): clamped to its end, then on along the next.
    assert w.los_point(-4.0, 120.0, 30.0) == pytest.approx((0.0, 130.0))


# A path away from the axes and the origin, segments of 100 m along (0.6, 0.8) then (0.8, -0.6).
OFFSET = WaypointPath.from_points([(200.0, 300.0), (260.0, 380.0), (340.0, 320.0)])


def test_los_point_on_a_path_away_from_the_origin_and_the_axes():
    w = WaypointTracker(OFFSET, 10.0)
    # 40 m along the first segment and 10 m to its starboard side.
    assert w.update(232.0, 326.0) == 1
    assert w.los_point(232.0, 326.0, 30.0) == pytest.approx((242.0, 356.0))
    # 60 m left of the first segment, then 20 m along the second.
    assert w.los_point(232.0, 326.0, 80.0) == pytest.approx((276.0, 368.0))


def test_switching_and_the_goal_on_a_path_away_from_the_origin():
    w = WaypointTracker(OFFSET, 10.0)
    assert w.update(283.94, 361.92) == 1  # 30 m wide of w_1, 0.1 m short of level with it
    assert w.update(287.0, 366.0) == 2  # 30 m wide, 5 m past level: passed
    w = WaypointTracker(OFFSET, 10.0)
    assert w.update(254.06, 372.08) == 2  # 9.9 m short of w_1 on the segment: reached
    assert w.reached_goal(334.0, 328.0)  # 10 m from the goal
    assert not w.reached_goal(334.0, 328.1)


def test_a_segment_shorter_than_a_metre_is_passed_at_its_projection():
    w = WaypointTracker(WaypointPath.from_points([(0.0, 0.0), (0.3, 0.4), (0.3, 50.0)]), 0.1)
    assert w.update(10.0, 10.0) == 2  # projection 28 lengths along a 0.5 m segment


def test_los_point_inside_the_last_metre_of_a_segment_and_on_its_end_exactly():
    w = WaypointTracker(LINE, 1.0)
    # One metre left to the waypoint, half of it asked for: the point between.
    assert w.los_point(0.0, 99.0, 0.5) == pytest.approx((0.0, 99.5))
    # The lookahead equals the length left in floating point: the waypoint itself, exactly
    # (y + 1 x (7.3 - 3.1) is not 7.3 in floating point).
    w = WaypointTracker(WaypointPath.from_points([(3.0, 2.7), (3.0, 7.3), (3.0, 20.0)]), 0.1)
    left = math.hypot(0.0, 7.3 - 3.1)
    assert w.los_point(3.0, 3.1, left) == (3.0, 7.3)
