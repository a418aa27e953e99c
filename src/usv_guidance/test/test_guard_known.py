"""The safety guard's parts against hand-computed values: grid, rollout, margins, choice."""

import math

import numpy as np
import pytest
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.prediction import arc_points, Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState

LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)  # a_max 20/6, omega_max 10/6
W_MAX, A_MAX = 10.0 / 6.0, 20.0 / 6.0


def state(x=0.0, y=0.0, yaw=math.pi / 2, speed=0.0, stamp_ns=0):
    return UsvState(x, y, yaw, speed, 0.0, stamp_ns)


def test_the_maneuver_grid_and_the_horizon_times():
    g = SafetyGuard(GuardParams(), LIMITS, 1.0)
    headings = np.radians(15.0) * np.arange(-8, 9)  # 120 / 15 = 8 to each side, exactly
    assert len(g.dpsi) == 17 * 4 and len(g.speeds) == 17 * 4
    assert np.allclose(g.dpsi[::4], headings) and np.all(g.dpsi[:4] == g.dpsi[0])
    assert np.allclose(g.speeds[:4], [0.0, 7.0 / 3, 14.0 / 3, 7.0])
    # H = 2 t_r = 12 s in steps of 0.5 s.
    assert np.allclose(g.times, 0.5 * np.arange(1, 25))
    g = SafetyGuard(GuardParams(heading_span_deg=100.0, speed_levels=2, horizon_tr=1.1,
                                step_s=1.0), LIMITS, 1.0)
    assert np.allclose(sorted(set(np.round(g.dpsi, 12))), np.radians(15.0) * np.arange(-6, 7))
    assert np.allclose(g.speeds[:2], [0.0, 7.0])
    assert np.allclose(g.times, np.arange(1, 8))  # ceil(6.6 / 1.0) = 7 steps
    # A horizon shorter than one step still has one.
    g = SafetyGuard(GuardParams(horizon_tr=0.01, step_s=1.0), LIMITS, 1.0)
    assert np.allclose(g.times, [1.0])


def test_rollout_turns_and_accelerates_at_the_limits_by_the_midpoint_rule():
    g = SafetyGuard(GuardParams(horizon_tr=0.5, step_s=1.0), LIMITS, 1.0)  # times 1, 2, 3
    me = state(10.0, 20.0, yaw=0.0, speed=2.0)
    out = g.rollout(me, [0.0, 1.0, -1.0], [2.0, 5.0, 0.0])
    assert out.shape == (3, 3, 2)
    assert np.allclose(out[0], [[12.0, 20.0], [14.0, 20.0], [16.0, 20.0]])
    # Mid-step times 0.5, 1.5, 2.5: heading min(1, omega_max t), speed 2 + min(3, a_max t).
    psi = np.array([W_MAX * 0.5, 1.0, 1.0])
    vel = np.array([2.0 + A_MAX * 0.5, 5.0, 5.0])
    assert np.allclose(out[1, :, 0], 10.0 + np.cumsum(vel * np.cos(psi)))
    assert np.allclose(out[1, :, 1], 20.0 + np.cumsum(vel * np.sin(psi)))
    # To starboard and slowing to 0: the mirror image in heading, speed 2 - min(2, a_max t).
    vel = np.array([2.0 - A_MAX * 0.5, 0.0, 0.0])
    assert np.allclose(out[2, :, 0], 10.0 + np.cumsum(vel * np.cos(-psi)))
    assert np.allclose(out[2, :, 1], 20.0 + np.cumsum(vel * np.sin(-psi)))
    # A vessel going astern is rolled out from speed 0.
    back = g.rollout(state(speed=-3.0), [0.0], [0.0])
    assert np.allclose(back, 0.0)


def test_final_velocity_is_the_limited_heading_and_speed_at_the_horizon_end():
    g = SafetyGuard(GuardParams(horizon_tr=0.5, step_s=1.0), LIMITS, 1.0)  # T = 3 s
    me = state(yaw=0.5, speed=2.0)
    v = g.final_velocity(me, [1.0, 6.0, -6.0], [5.0, 7.0, 0.0])
    assert np.allclose(v[0], 5.0 * np.array([math.cos(1.5), math.sin(1.5)]))
    # 6 rad is more than omega_max T = 5 rad; 7 m/s from 2 within a_max T = 10 m/s.
    assert np.allclose(v[1], 7.0 * np.array([math.cos(5.5), math.sin(5.5)]))
    assert np.allclose(v[2], 0.0)
    # To starboard past the limit, at full speed: the heading stops at -omega_max T.
    v = g.final_velocity(me, [-6.0], [7.0])
    assert np.allclose(v[0], 7.0 * np.array([math.cos(-4.5), math.sin(-4.5)]))
    g = SafetyGuard(GuardParams(horizon_tr=0.25, step_s=0.5), LIMITS, 1.0)  # T = 1.5 s
    v = g.final_velocity(state(yaw=0.0, speed=0.0), [0.0, 3.0], [7.0, 7.0])
    assert np.allclose(v[0], [A_MAX * 1.5, 0.0])  # speed limited by a_max T
    assert np.allclose(v[1], A_MAX * 1.5 * np.array([math.cos(W_MAX * 1.5),
                                                     math.sin(W_MAX * 1.5)]))
    assert np.allclose(g.final_velocity(state(speed=-4.0), [0.0], [0.0]), 0.0)
    # Slowing from 7 to 0 within 1.5 s: a_max T = 5 m/s of it.
    assert np.allclose(g.final_velocity(state(yaw=0.0, speed=7.0), [0.0], [0.0]), [[2.0, 0.0]])


def test_obstacle_paths_one_row_per_hypothesis_with_owners():
    g = SafetyGuard(GuardParams(horizon_tr=0.5, step_s=1.0), LIMITS, 1.0)  # times 1, 2, 3
    straight = Motion(5.0, 6.0, 1.0, -2.0, 0.0)
    turning = Motion(-10.0, 0.0, 0.0, 4.0, 0.2)
    slow_turn = Motion(0.0, 0.0, 3.0, 0.0, 5e-7)  # under 1e-6 rad/s: straight only
    still = Motion(1.0, 1.0, 0.0, 0.0, 0.3)  # no speed: nothing to turn
    paths, final, owner = g.obstacle_paths([straight, turning, slow_turn, still])
    assert paths.shape == (5, 3, 2) and final.shape == (5, 2)
    assert owner.tolist() == [0, 1, 1, 2, 3]
    assert np.allclose(paths[0], [[6.0, 4.0], [7.0, 2.0], [8.0, 0.0]])
    assert np.allclose(final[0], [1.0, -2.0])
    assert np.allclose(paths[1], [[-10.0, 4.0], [-10.0, 8.0], [-10.0, 12.0]])
    assert np.allclose(paths[2], arc_points(-10.0, 0.0, math.pi / 2, 0.2, 4.0,
                                            4.0 * np.arange(1, 4)))
    end = math.pi / 2 + 0.2 * 3.0
    assert np.allclose(final[2], [4.0 * math.cos(end), 4.0 * math.sin(end)])
    assert np.allclose(paths[3, :, 0], [3.0, 6.0, 9.0]) and np.allclose(paths[4], 1.0)
    p, f, o = g.obstacle_paths([Motion(0.0, 0.0, 3.0, 0.0, 2e-6)])
    assert p.shape == (2, 3, 2) and o.tolist() == [0, 0]
    p, f, o = g.obstacle_paths([Motion(0.0, 0.0, 0.0, 2e-6, 0.5)])
    assert p.shape == (2, 3, 2)  # over 1e-6 m/s: turns
    # Exactly 1e-6 rad/s, or exactly 1e-6 m/s: not turning (both bounds are strict).
    assert g.obstacle_paths([Motion(0.0, 0.0, 3.0, 0.0, 1e-6)])[0].shape == (1, 3, 2)
    assert g.obstacle_paths([Motion(0.0, 0.0, 1e-6, 0.0, 0.5)])[0].shape == (1, 3, 2)


def test_a_safe_nominal_passes_unchanged_with_its_closest_approach():
    g = SafetyGuard(GuardParams(), LIMITS, 1.0)
    cmd = Command(speed=5.0, yaw_rate=0.1)
    nothing = g.check(state(), cmd, 0.0, [])
    assert nothing.command is cmd and nothing.predicted_min_m == math.inf
    cmd = Command(speed=5.0, yaw_rate=0.1, stamp_ns=7)
    me = state(speed=5.0)
    # A buoy-like obstacle 50 m east; the USV runs north away from its beam at 5 m/s.
    verdict = g.check(me, cmd, 0.0, [Motion(50.0, 0.0, 0.0, 0.0, 0.0)])
    assert verdict.state == 'pass' and verdict.command is cmd
    assert verdict.predicted_min_m == pytest.approx(math.hypot(50.0, 2.5))  # after one step
    # The nominal is judged at v_max when it asks more, and straight when its heading is NaN.
    fast = g.check(me, Command(speed=50.0, yaw_rate=0.0), math.nan,
                   [Motion(50.0, 0.0, 0.0, 0.0, 0.0)])
    ref = g.check(me, Command(speed=7.0, yaw_rate=0.0), 0.0, [Motion(50.0, 0.0, 0.0, 0.0, 0.0)])
    assert fast.predicted_min_m == ref.predicted_min_m
    assert fast.predicted_min_m == pytest.approx(math.hypot(50.0, 2.5 + 0.5 * A_MAX * 0.25))


def test_the_closest_approach_past_the_horizon_counts():
    # The USV stopped; a vessel runs south 5 m east of it, CPA at t = 15 s, past H = 12 s
    # (24.5 m there) but inside the extension of one t_r.
    target = [Motion(5.0, 120.0, 0.0, -8.0, 0.0)]
    stop = Command(speed=0.0, yaw_rate=0.0)
    with_ext = SafetyGuard(GuardParams(radius_m=20.0), LIMITS, 1.0).check(
        state(), stop, 0.0, target)
    assert with_ext.state != 'pass' and with_ext.predicted_min_m == pytest.approx(5.0)
    without = SafetyGuard(GuardParams(radius_m=20.0, cpa_extension_tr=0.0), LIMITS, 1.0).check(
        state(), stop, 0.0, target)
    assert without.state == 'pass'
    assert without.predicted_min_m == pytest.approx(math.hypot(5.0, 24.0))
    # Half a t_r of extension: the CPA is cut at t = 15 s exactly (the clip's upper end).
    half = SafetyGuard(GuardParams(radius_m=20.0, cpa_extension_tr=0.25), LIMITS, 1.0).check(
        state(), stop, 0.0, target)
    assert half.predicted_min_m == pytest.approx(math.hypot(5.0, 12.0))
    # The CPA half a second past the horizon (4 m north of abeam at its end).
    g = SafetyGuard(GuardParams(radius_m=20.0), LIMITS, 1.0)
    soon = g.check(state(), stop, 0.0, [Motion(5.0, 100.0, 0.0, -8.0, 0.0)])
    assert soon.predicted_min_m == pytest.approx(5.0)
    # A slow target (0.5 m/s, under 1 m/s relative): its CPA 3 s past the horizon, exactly.
    slow = g.check(state(), stop, 0.0, [Motion(5.0, 7.5, 0.0, -0.5, 0.0)])
    assert slow.predicted_min_m == pytest.approx(5.0)
    # Away from the origin, the same geometry gives the same answer, past the horizon and
    # within it (abeam at 6 s; moving apart at its end).
    away = g.check(state(300.0, -200.0), stop, 0.0, [Motion(305.0, -100.0, 0.0, -8.0, 0.0)])
    assert away.predicted_min_m == pytest.approx(5.0)
    within = g.check(state(300.0, -200.0), stop, 0.0, [Motion(305.0, -152.0, 0.0, -8.0, 0.0)])
    assert within.predicted_min_m == pytest.approx(5.0)


def test_inside_the_radius_it_must_not_close_in_and_hulls_add_their_clearance():
    g = SafetyGuard(GuardParams(), LIMITS, 1.0)
    buoy = [Motion(0.0, 20.0, 0.0, 0.0, 0.0)]  # 20 m ahead, inside the 30 m radius
    hold = g.check(state(), Command(speed=0.0, yaw_rate=0.0), 0.0, buoy)
    assert hold.state == 'pass'  # 20 m kept >= 0.95 x 20 m
    closing = g.check(state(), Command(speed=1.0, yaw_rate=0.0), 0.0, buoy)
    assert closing.state != 'pass'
    strict = SafetyGuard(GuardParams(inside_ratio=1.0), LIMITS, 1.0)
    assert strict.check(state(), Command(speed=0.0, yaw_rate=0.0), 0.0, buoy).state == 'pass'
    # 60 m ahead at 1 m/s: 42 m at the extension's end. Point obstacles: 30 m needed, kept;
    # hulls with 15 m of clearance: 15 + min(30, 0.95 x 45) = 45 m needed between centres.
    ahead = [Motion(0.0, 60.0, 0.0, 0.0, 0.0)]
    slow = Command(speed=1.0, yaw_rate=0.0)
    me = state(speed=1.0)
    point = g.check(me, slow, 0.0, ahead)
    assert point.state == 'pass' and point.predicted_min_m == pytest.approx(42.0)
    assert g.check(me, slow, 0.0, ahead, clearance=[0.0]).state == 'pass'
    assert g.check(me, slow, 0.0, ahead, clearance=[15.0]).state == 'safe'
    assert g.check(me, slow, 0.0, ahead, clearance=[11.0]).state == 'pass'  # 41 m needed
    # The present distance is between the hulls: 20 m between centres, 5 m of clearance,
    # 15 m between hulls: 5 + 0.95 x 15 = 19.25 m needed, kept by a vessel that stays.
    me, stay = state(100.0, 200.0), Command(speed=0.0, yaw_rate=0.0)
    buoy = [Motion(112.0, 216.0, 0.0, 0.0, 0.0)]
    assert g.check(me, stay, 0.0, buoy, clearance=[5.0]).state == 'pass'
    # Closing on it at 0.25 m/s: 20 - 4.5 = 15.5 m at the extension's end, under 0.95 x 20.
    toward = state(100.0, 200.0, yaw=math.atan2(16.0, 12.0), speed=0.25)
    verdict = g.check(toward, Command(speed=0.25, yaw_rate=0.0), 0.0, buoy)
    assert verdict.state != 'pass' and verdict.predicted_min_m == pytest.approx(15.5)


def test_the_port_penalty_decides_between_two_turns_of_one_size():
    head_on = [Motion(0.0, 120.0, 0.0, -8.0, 0.0)]
    me = state(speed=5.0)
    straight = Command(speed=5.0, yaw_rate=0.0)
    # The field steers 0.1 rad to port: the port turn of each size is 0.2/pi cheaper.
    prefer = SafetyGuard(GuardParams(), LIMITS, 1.0).check(me, straight, 0.1, head_on)
    assert prefer.state == 'safe' and prefer.command.yaw_rate < 0.0
    free = SafetyGuard(GuardParams(port_penalty=0.0), LIMITS, 1.0).check(
        me, straight, 0.1, head_on)
    assert free.state == 'safe' and free.command.yaw_rate > 0.0
    # No penalty and no preference: the tie goes to the grid's order, starboard first.
    tie = SafetyGuard(GuardParams(port_penalty=0.0), LIMITS, 1.0).check(
        me, straight, 0.0, head_on)
    assert tie.state == 'safe' and tie.command.yaw_rate < 0.0


def test_slowing_down_is_taken_when_it_costs_less_than_turning():
    # A vessel crossing ahead from port: letting it pass (7/3 m/s, on course) costs
    # (5 - 7/3) / 7 = 0.38, less than the turn the field's cost would otherwise need.
    g = SafetyGuard(GuardParams(), LIMITS, 1.0)
    verdict = g.check(state(speed=5.0, stamp_ns=9), Command(speed=5.0, yaw_rate=0.0), 0.0,
                      [Motion(-30.0, 80.0, 6.0, -3.0, 0.0)])
    assert verdict.state == 'safe'
    assert verdict.command == Command(speed=7.0 / 3.0, yaw_rate=0.0, stamp_ns=9)


def test_the_cheapest_safe_maneuver_is_taken_and_its_command_is_its_first_step():
    g = SafetyGuard(GuardParams(), LIMITS, 0.5)
    me = state(speed=5.0, stamp_ns=123)
    head_on = [Motion(0.0, 120.0, 0.0, -8.0, 0.0)]
    verdict = g.check(me, Command(speed=5.0, yaw_rate=0.0), 0.0, head_on)
    cost = (np.abs(g.dpsi) / math.pi + np.abs(g.speeds - 5.0) / 7.0 + 0.25 * (g.dpsi > 1e-9))
    # Each maneuver's worst margin, as the guard defines it (horizon, then the extension).
    paths = g.rollout(me, g.dpsi, g.speeds)
    obst, ob_vel, _ = g.obstacle_paths(head_on)
    d = np.hypot(*(paths - obst[0]).transpose(2, 0, 1)).min(axis=1)
    r = paths[:, -1, :] - obst[0, -1]
    v = g.final_velocity(me, g.dpsi, g.speeds) - ob_vel[0]
    t = np.clip(-(r * v).sum(axis=1) / np.maximum((v * v).sum(axis=1), 1e-12), 0.0, 6.0)
    d = np.minimum(d, np.hypot(*(r + v * t[:, None]).T))
    safe = np.flatnonzero(d >= 30.0)
    k = safe[np.argmin(cost[safe])]
    assert verdict.state == 'safe'
    assert verdict.command.speed == g.speeds[k]
    assert verdict.command.yaw_rate == pytest.approx(max(-W_MAX, min(W_MAX, 0.5 * g.dpsi[k])))
    assert verdict.command.stamp_ns == 123
    # The emergency: no maneuver keeps 500 m; the one that keeps the most is taken.
    g = SafetyGuard(GuardParams(radius_m=500.0, inside_ratio=1.0), LIMITS, 3.0)
    verdict = g.check(me, Command(speed=5.0, yaw_rate=0.0), 0.0, head_on)
    assert verdict.state == 'emergency'
    # It reports the nominal's closest approach, as a guard that let it pass would.
    lenient = SafetyGuard(GuardParams(radius_m=1.0), LIMITS, 3.0)
    nominal = lenient.check(me, Command(speed=5.0, yaw_rate=0.0), 0.0, head_on)
    assert nominal.state == 'pass' and verdict.predicted_min_m == nominal.predicted_min_m
    k = int(np.argmax(d))
    assert verdict.command.speed == g.speeds[k]
    assert verdict.command.yaw_rate == pytest.approx(max(-W_MAX, min(W_MAX, 3.0 * g.dpsi[k])))
    assert abs(verdict.command.yaw_rate) == pytest.approx(W_MAX)  # saturated


def test_land_is_checked_on_every_second_point_and_its_margin_counts_as_kept():
    seen = []

    def land(x, y):
        seen.append((x, y))
        return 10.0  # exactly the margin: clear

    g = SafetyGuard(GuardParams(), LIMITS, 1.0, land_distance=land)
    me = state(speed=5.0)
    verdict = g.check(me, Command(speed=5.0, yaw_rate=0.0), 0.0,
                      [Motion(0.0, 120.0, 0.0, -8.0, 0.0)])
    assert verdict.state == 'safe'
    assert len(seen) == 12  # 24 points of the first safe maneuver, every second one
    k = int(np.flatnonzero((g.speeds == verdict.command.speed)
                           & np.isclose(np.clip(g.dpsi, -W_MAX, W_MAX),
                                        verdict.command.yaw_rate))[0])
    assert np.allclose(seen, g.rollout(me, g.dpsi[k:k + 1], g.speeds[k:k + 1])[0, ::2])
    # One centimetre short of the margin everywhere: no safe maneuver clears land.
    g = SafetyGuard(GuardParams(), LIMITS, 1.0, land_distance=lambda x, y: 9.99)
    assert g.check(me, Command(speed=5.0, yaw_rate=0.0), 0.0,
                   [Motion(0.0, 120.0, 0.0, -8.0, 0.0)]).state == 'emergency'


@pytest.mark.parametrize('field', ['radius_m', 'horizon_tr', 'cpa_extension_tr', 'step_s',
                                   'heading_span_deg', 'heading_step_deg', 'speed_levels',
                                   'port_penalty', 'inside_ratio', 'land_margin_m'])
def test_every_param_must_be_a_finite_number(field):
    for bad in (math.nan, math.inf, True, '1'):
        with pytest.raises(ValueError, match=f'{field} must be'):
            GuardParams(**{field: bad})


def test_param_ranges_are_refused_by_name_and_their_ends_accepted():
    for name in ('radius_m', 'horizon_tr', 'step_s', 'heading_span_deg', 'heading_step_deg'):
        with pytest.raises(ValueError, match=f'{name} must be > 0'):
            GuardParams(**{name: 0.0})
    for name in ('port_penalty', 'land_margin_m', 'cpa_extension_tr'):
        GuardParams(**{name: 0.0})
        with pytest.raises(ValueError, match=f'{name} must be >= 0'):
            GuardParams(**{name: -0.01})
    GuardParams(speed_levels=2)
    for bad in (1, 2.5):
        with pytest.raises(ValueError, match='speed_levels must be an integer >= 2'):
            GuardParams(speed_levels=bad)
    GuardParams(inside_ratio=1.0)
    for bad in (0.0, 1.01):
        with pytest.raises(ValueError, match=r'inside_ratio must be in \(0, 1\]'):
            GuardParams(inside_ratio=bad)
