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
