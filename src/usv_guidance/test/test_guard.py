"""The safety guard: silent when nothing is near, safe when it can be, starboard first."""

import math

import pytest
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.prediction import Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState

LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
NORTH = math.pi / 2
PARAMS = GuardParams()


def guard(**kw):
    return SafetyGuard(GuardParams(**kw), LIMITS, 1.0)


def me(x=0.0, y=0.0, yaw=NORTH, speed=5.0):
    return UsvState(x, y, yaw, speed, 0.0, 0)


STRAIGHT = Command(speed=5.0, yaw_rate=0.0)


def test_it_never_acts_when_nothing_is_near():
    g = guard()
    assert g.check(me(), STRAIGHT, 0.0, []).state == 'pass'
    # A vessel 140 m off to port, on a parallel course the other way: never within 30 m.
    passing = Motion(-140.0, 100.0, 0.0, -8.0, 0.0)
    # One overtaking far astern, one crossing well ahead.
    astern = Motion(0.0, -140.0, 0.0, 3.0, 0.0)
    ahead = Motion(-300.0, 400.0, 8.0, 0.0, 0.0)
    for m in (passing, astern, ahead):
        verdict = g.check(me(), STRAIGHT, 0.0, [m])
        assert verdict.state == 'pass' and verdict.command == STRAIGHT
        assert verdict.predicted_min_m > PARAMS.radius_m


def _unicycle(s, cmd, dt):
    w = min(max(cmd.yaw_rate, -LIMITS.w_max), LIMITS.w_max)
    target = min(max(cmd.speed, 0.0), LIMITS.v_max_mps)
    v = s.speed + min(max(target - s.speed, -LIMITS.a_max * dt), LIMITS.a_max * dt)
    yaw = s.yaw + w * dt
    mid = s.yaw + 0.5 * w * dt
    return UsvState(s.x + 0.5 * (s.speed + v) * dt * math.cos(mid),
                    s.y + 0.5 * (s.speed + v) * dt * math.sin(mid), yaw, v, w, 0)


def _closed_loop(obstacle_vx, obstacle_vy, start, seconds=30.0, dt=0.1):
    """Run the guard in the loop against a straight-running vessel; return min distance."""
    g = guard()
    s = me()
    ox, oy = start
    closest, acted, sides = math.inf, 0, []
    for _ in range(int(seconds / dt)):
        verdict = g.check(s, STRAIGHT, NORTH - s.yaw,
                          [Motion(ox, oy, obstacle_vx, obstacle_vy, 0.0)])
        if verdict.state != 'pass':
            acted += 1
            sides.append(verdict.command.yaw_rate)
        s = _unicycle(s, verdict.command, dt)
        ox, oy = ox + obstacle_vx * dt, oy + obstacle_vy * dt
        closest = min(closest, math.hypot(s.x - ox, s.y - oy))
    return closest, acted, sides


def test_head_on_it_finds_a_safe_maneuver_and_keeps_the_radius():
    # Without the guard this is a collision: both on the same line, 14 m/s closing.
    closest, acted, sides = _closed_loop(0.0, -8.0, (0.0, 200.0))
    assert acted > 0
    assert closest >= 0.9 * PARAMS.radius_m
    # It gives way to starboard (clockwise, negative yaw rate in REP 103), as Rule 14 asks.
    assert sides[0] < 0.0


def test_crossing_from_starboard_is_avoided():
    # Rule 15: a vessel crossing from starboard; the give-way USV keeps clear.
    closest, acted, _ = _closed_loop(-8.0, 0.0, (100.0, 70.0))
    assert acted > 0 and closest >= 0.9 * PARAMS.radius_m


def test_the_first_replacement_is_the_cheapest_safe_maneuver_and_starboard_when_symmetric():
    g = guard()
    head_on = Motion(0.0, 120.0, 0.0, -8.0, 0.0)
    verdict = g.check(me(), STRAIGHT, 0.0, [head_on])
    assert verdict.state == 'safe'
    k = min(range(len(g.dpsi)), key=lambda i: abs(g.dpsi[i] * 1.0 - verdict.command.yaw_rate)
            + abs(g.speeds[i] - verdict.command.speed))
    mirror = g.check(me(), STRAIGHT, 0.0, [head_on])
    assert mirror.command == verdict.command  # deterministic
    assert g.dpsi[k] < 0.0
    # The mirrored maneuver to port is just as safe in this symmetric case; starboard wins.
    paths = g.rollout(me(), [g.dpsi[k], -g.dpsi[k]], [g.speeds[k]] * 2)
    obst, _, _ = g.obstacle_paths([head_on])
    d = [min(math.hypot(*(p - o)) for p, o in zip(path, obst[0])) for path in paths]
    assert d[1] == pytest.approx(d[0], rel=1e-9)


def test_with_land_to_starboard_it_turns_to_port():
    # Land begins 15 m to starboard (east).
    g = SafetyGuard(GuardParams(), LIMITS, 1.0, land_distance=lambda x, y: max(0.0, 15.0 - x))
    verdict = g.check(me(), STRAIGHT, 0.0, [Motion(0.0, 120.0, 0.0, -8.0, 0.0)])
    assert verdict.state == 'safe' and verdict.command.yaw_rate > 0.0


def test_when_nothing_is_safe_it_takes_the_least_unsafe_maneuver():
    g = guard(radius_m=500.0, inside_ratio=1.0)
    verdict = g.check(me(), STRAIGHT, 0.0, [Motion(0.0, 60.0, 0.0, -8.0, 0.0)])
    assert verdict.state == 'emergency'
    assert verdict.command.speed >= 0.0 and abs(verdict.command.yaw_rate) <= LIMITS.w_max


def test_params_are_checked_by_name():
    with pytest.raises(ValueError, match='radius_m'):
        GuardParams(radius_m=0.0)
    with pytest.raises(ValueError, match='speed_levels'):
        GuardParams(speed_levels=1)
