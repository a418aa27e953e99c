"""The guard's team check: mates kept team_radius_m apart between hulls, at constant velocity."""

import math

import pytest
from test_guard import _unicycle
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.prediction import Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState

LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
NORTH = math.pi / 2
STRAIGHT = Command(speed=5.0, yaw_rate=0.0)
ME = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, 0)


def guard(**kw):
    return SafetyGuard(GuardParams(**kw), LIMITS, 1.0)


# A team mate 20 m ahead, stopped: at 5 m/s the USV reaches it in 4 s, within one t_r.
STOPPED_AHEAD = Motion(0.0, 20.0, 0.0, 0.0, 0.0)


def test_a_mate_in_the_way_within_one_t_r_makes_it_act_and_the_loop_keeps_clear():
    g = guard(team_radius_m=5.0)
    verdict = g.check(ME, STRAIGHT, 0.0, [], team=[STOPPED_AHEAD])
    assert verdict.state == 'safe' and verdict.predicted_min_m < 5.0
    # Both sides clear a point straight ahead alike: starboard first.
    assert verdict.command.yaw_rate < 0.0
    s, closest = ME, math.inf
    for _ in range(100):  # 10 s, the guard in the loop against the field's straight course
        s = _unicycle(s, g.check(s, STRAIGHT, NORTH - s.yaw, [], team=[STOPPED_AHEAD]).command,
                      0.1)
        closest = min(closest, math.hypot(s.x, s.y - 20.0))
    assert closest >= 0.9 * 5.0


def test_with_team_radius_zero_mates_are_left_to_the_field_as_before():
    g = guard(team_radius_m=0.0)
    assert g.check(ME, STRAIGHT, 0.0, [], team=[STOPPED_AHEAD]).state == 'pass'
    obstacle = Motion(0.0, 120.0, 0.0, -8.0, 0.0)
    alone = g.check(ME, STRAIGHT, 0.0, [obstacle])
    assert g.check(ME, STRAIGHT, 0.0, [obstacle], team=[STOPPED_AHEAD]) == alone


def test_a_mate_reached_only_after_the_team_horizon_is_no_alarm():
    # 50 m ahead: reached after 10 s, beyond 1 t_r = 6 s but inside the obstacles' 12 s.
    far = Motion(0.0, 50.0, 0.0, 0.0, 0.0)
    assert guard(team_radius_m=5.0).check(ME, STRAIGHT, 0.0, [], team=[far]).state == 'pass'
    assert guard(team_radius_m=5.0, team_horizon_tr=2.0).check(
        ME, STRAIGHT, 0.0, [], team=[far]).state == 'safe'
    # The same point as an obstacle is checked over the whole horizon.
    assert guard(radius_m=5.0).check(ME, STRAIGHT, 0.0, [far]).state == 'safe'


def test_no_extension_past_the_team_horizon():
    # Head-on at 4 m/s, 90 m ahead: 9 m/s closing, contact after 10 s; within 6 s it is 36 m
    # away. An obstacle would count the extension's closest approach (0 m).
    mate = Motion(0.0, 90.0, 0.0, -4.0, 0.0)
    g = guard(team_radius_m=5.0, team_horizon_tr=1.0, horizon_tr=1.0, cpa_extension_tr=1.0)
    assert g.check(ME, STRAIGHT, 0.0, [], team=[mate]).state == 'pass'
    assert guard(radius_m=5.0, horizon_tr=1.0, cpa_extension_tr=1.0).check(
        ME, STRAIGHT, 0.0, [mate]).state == 'safe'


def test_the_hulls_count_a_mate_passing_clear_of_points_is_not_clear_of_hulls():
    # A mate stopped 8 m to starboard of the track, 20 m ahead: points pass 8 m apart.
    beside = Motion(8.0, 20.0, 0.0, 0.0, 0.0)
    g = guard(team_radius_m=5.0)
    assert g.check(ME, STRAIGHT, 0.0, [], team=[beside]).state == 'pass'
    assert g.check(ME, STRAIGHT, 0.0, [], team=[beside], team_clearance=[4.0]).state == 'safe'


def test_a_mate_is_predicted_straight_whatever_its_turn_rate():
    # 20 m to port, on a parallel course: straight on it never closes. Turning to starboard
    # at 0.25 rad/s (a 20 m radius), a constant-turn-rate forecast meets the USV at (0, 31.4)
    # after a quarter turn (6.3 s).
    parallel = Motion(-20.0, 11.4, 0.0, 5.0, -0.25)
    assert guard(team_radius_m=5.0).check(ME, STRAIGHT, 0.0, [], team=[parallel]).state \
        == 'pass'
    as_obstacle = guard(radius_m=5.0).check(ME, STRAIGHT, 0.0, [parallel])
    assert as_obstacle.state != 'pass' and as_obstacle.predicted_min_m < 5.0


def test_a_mate_already_inside_the_radius_must_not_close_in():
    # 4 m off abeam, parallel and matched: it holds 4 m, 95 % of it is enough.
    beside = Motion(4.0, 0.0, 0.0, 5.0, 0.0)
    assert guard(team_radius_m=5.0).check(ME, STRAIGHT, 0.0, [], team=[beside]).state == 'pass'
    closing = Motion(4.0, 0.0, -1.0, 5.0, 0.0)
    assert guard(team_radius_m=5.0).check(ME, STRAIGHT, 0.0, [], team=[closing]).state \
        == 'safe'


def test_team_params_are_checked_by_name():
    with pytest.raises(ValueError, match='team_radius_m'):
        GuardParams(team_radius_m=-1.0)
    with pytest.raises(ValueError, match='team_horizon_tr'):
        GuardParams(team_horizon_tr=0.0)
    with pytest.raises(ValueError, match='team_horizon_tr'):
        GuardParams(team_horizon_tr=math.nan)


def test_the_team_horizon_includes_its_last_step_and_a_small_radius_counts():
    # A mate stopped 30.9 m ahead: at 5 m/s the USV is 0.9 m off it at exactly 1 t_r (6 s),
    # 3.4 m off half a second before; a 1 m radius is broken at the horizon's last step only.
    mate = Motion(0.0, 30.9, 0.0, 0.0, 0.0)
    g = guard(team_radius_m=1.0)
    assert g.times[11] == LIMITS.t_r_s
    verdict = g.check(ME, STRAIGHT, 0.0, [], team=[mate])
    assert verdict.state == 'safe' and verdict.predicted_min_m == pytest.approx(0.9)


def test_a_held_maneuver_is_kept_while_safe_for_hold_s_then_the_field_again():
    buoy = [Motion(0.0, 40.0, 0.0, 0.0, 0.0)]  # 40 m ahead: straight on is unsafe
    g = guard(hold_s=10.0)
    first = g.check(ME, STRAIGHT, 0.0, buoy)
    assert first.state == 'safe' and first.command.yaw_rate < 0.0  # starboard first
    psi, speed, until = g._held
    assert until == ME.stamp_ns + 10 * 10 ** 9 and speed == first.command.speed
    assert psi < NORTH  # the chosen heading, in the map frame
    away = Command(speed=5.0, yaw_rate=-1.0)  # the field now turns hard to starboard: safe
    later = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, ME.stamp_ns + 4 * 10 ** 9)
    assert guard().check(later, away, -math.pi / 2, buoy).state == 'pass'  # no hold
    kept = g.check(later, away, -math.pi / 2, buoy)
    assert kept.state == 'safe' and kept.command.speed == first.command.speed
    assert kept.command.yaw_rate == pytest.approx(first.command.yaw_rate, abs=1e-12)
    # Turned part of the way to the held heading: steered for the rest of it (k_heading 1).
    turned = UsvState(0.0, 0.0, psi + 0.2, 5.0, 0.0, later.stamp_ns)
    assert g.check(turned, away, -math.pi / 2, buoy).command.yaw_rate == pytest.approx(-0.2)
    # After hold_s the field's command is judged afresh, and passes.
    done = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, until + 1)
    assert g.check(done, away, -math.pi / 2, buoy).state == 'pass' and g._held is None


def test_a_held_maneuver_that_turns_unsafe_is_dropped_for_a_new_choice():
    g = guard(hold_s=30.0)
    first = g.check(ME, STRAIGHT, 0.0, [Motion(0.0, 40.0, 0.0, 0.0, 0.0)])
    psi = g._held[0]
    # A vessel now coming down the held heading: the held maneuver is unsafe.
    ahead = (60.0 * math.cos(psi), 60.0 * math.sin(psi))
    threat = [Motion(0.0, 40.0, 0.0, 0.0, 0.0),
              Motion(ahead[0], ahead[1], -6.0 * math.cos(psi), -6.0 * math.sin(psi), 0.0)]
    soon = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, ME.stamp_ns + 10 ** 9)
    again = g.check(soon, STRAIGHT, 0.0, threat)
    assert again.state in ('safe', 'emergency')
    assert g._held is None or g._held[0] != pytest.approx(psi)
    assert first.state == 'safe'


def test_the_hold_ends_after_its_stamp_is_set_by_any_positive_hold_and_reports_the_nominal():
    buoy = [Motion(0.0, 40.0, 0.0, 0.0, 0.0)]
    away = Command(speed=5.0, yaw_rate=-1.0)
    g = guard(hold_s=0.5)  # under a second still holds
    assert g.check(ME, STRAIGHT, 0.0, buoy).state == 'safe' and g._held is not None
    until = g._held[2]
    at_end = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, until)
    kept = g.check(at_end, away, -math.pi / 2, buoy)
    assert kept.state == 'safe' and g._held is not None  # the last stamp of the hold
    # What it reports is the nominal's closest approach, as when it passes.
    assert kept.predicted_min_m == guard().check(at_end, away, -math.pi / 2,
                                                 buoy).predicted_min_m


def test_a_held_maneuver_that_runs_onto_land_is_dropped():
    coast = [math.inf]  # land east of x = coast[0]
    g = SafetyGuard(GuardParams(hold_s=30.0), LIMITS, 1.0,
                    land_distance=lambda x, y: coast[0] - x)
    g.check(ME, STRAIGHT, 0.0, [Motion(0.0, 40.0, 0.0, 0.0, 0.0)])
    psi = g._held[0]
    assert psi < NORTH  # to starboard, toward the east
    coast[0] = 15.0  # now land 15 m east: the held turn runs onto it
    soon = UsvState(0.0, 0.0, NORTH, 5.0, 0.0, ME.stamp_ns + 10 ** 9)
    again = g.check(soon, STRAIGHT, 0.0, [Motion(0.0, 40.0, 0.0, 0.0, 0.0)])
    assert again.state == 'safe' and g._held[0] >= NORTH  # to port, clear of the land
