"""The own drift estimate (usv_guidance.drift) and where a step uses it: guard, rules, avoiders."""

import math

import numpy as np
import pytest
from test_guidance_step import EPOCH_NS, guidance, obs, watch
from usv_guidance.drift import DriftEstimator
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.params import GuidanceParams
from usv_guidance.prediction import Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState

CURRENT = (0.3, -0.4)  # 0.5 m/s toward the south-south-east


def straight_track(window_s, current=CURRENT, u=2.0, yaw=1.0, dt=0.1, seconds=80.0):
    """Feed a straight run at log speed u in ``current``; return (times, estimates)."""
    est = DriftEstimator(window_s)
    times = np.arange(0.0, seconds + 1e-9, dt)
    out = [est.update(t, (u * math.cos(yaw) + current[0]) * t,
                      (u * math.sin(yaw) + current[1]) * t, yaw, u) for t in times]
    return times, np.array(out)


def test_a_constant_current_is_found_exactly_once_the_track_spans_the_window():
    times, out = straight_track(30.0)
    before = times < 30.0 - 1e-9
    assert np.all(out[before] == 0.0)  # not known yet: the paper's still water
    assert np.allclose(out[~before], CURRENT, atol=1e-9)


def test_a_steady_turn_in_a_current_is_off_by_at_most_the_chords_share():
    u, omega, dt = 2.0, 0.2, 0.5
    est = DriftEstimator(40.0)
    for k in range(201):
        t = k * dt
        yaw = 0.3 + omega * t
        # The arc through the water, exactly, plus the drift.
        x = u / omega * (math.sin(yaw) - math.sin(0.3)) + CURRENT[0] * t
        y = -u / omega * (math.cos(yaw) - math.cos(0.3)) + CURRENT[1] * t
        d = est.update(t, x, y, yaw, u)
    err = math.hypot(d[0] - CURRENT[0], d[1] - CURRENT[1])
    # Each step's chord is shorter than u dt by u dt (omega dt)^2 / 24 (to leading order).
    assert 0.0 < err <= 1.01 * u * (omega * dt) ** 2 / 24.0


def test_the_window_slides_onto_a_new_current():
    est = DriftEstimator(20.0)
    x = y = 0.0
    for k in range(1201):  # 60 s in the first current, then 60 s in a second one
        t = 0.1 * k
        c = (0.5, 0.0) if t < 60.0 - 1e-9 else (0.0, 0.8)
        if k:
            x += (1.5 + c[0]) * 0.1
            y += c[1] * 0.1
        d = est.update(t, x, y, 0.0, 1.5)
        if 45.0 < t < 60.0 - 1e-9:
            assert d == pytest.approx((0.5, 0.0), abs=1e-9)
    assert d == pytest.approx((0.0, 0.8), abs=1e-9)  # 60 s on, the window holds the new one


def test_the_window_starts_at_the_newest_sample_at_least_w_old():
    # Samples every second, W = 2 s, the log speed changing every step; a drift of 0.2 m/s
    # north to t = 5 s, 0.6 m/s after. At t = 6 the window is [4, 6] (a sample exactly W old
    # starts it): half of each; at t = 8, [6, 8]: the new drift alone.
    est, x, y = DriftEstimator(2.0), 0.0, 0.0
    out, u_prev = {}, 0.0
    for k in range(9):
        u = 1.0 + 0.3 * k + 0.2 * (k % 3)
        if k:
            x += 0.5 * (u_prev + u)
            y += 0.2 if k <= 5 else 0.6
        out[k] = est.update(float(k), x, y, 0.0, u)
        u_prev = u
    assert out[1] == out[0] == (0.0, 0.0)  # the track spans 1 s of the 2
    assert out[2] == pytest.approx((0.0, 0.2), abs=1e-12)
    assert out[6] == pytest.approx((0.0, 0.4), abs=1e-12)
    assert out[7] == pytest.approx((0.0, 0.6), abs=1e-12)
    assert out[8] == pytest.approx((0.0, 0.6), abs=1e-12)


def test_a_window_shorter_than_a_step_spans_one_step():
    est = DriftEstimator(0.5)  # a window under one second, and one under a step
    assert est.update(0.0, 0.0, 0.0, 0.0, 1.0) == (0.0, 0.0)
    assert est.update(1.0, 1.0, 0.3, 0.0, 1.0) == pytest.approx((0.0, 0.3))
    assert est.update(2.0, 2.0, 0.0, 0.0, 1.0) == pytest.approx((0.0, -0.3))
    assert est.update(3.0, 3.5, 0.0, 0.0, 2.0) == pytest.approx((0.0, 0.0))


def test_the_heading_s_mean_goes_the_short_way_round_across_pi():
    est = DriftEstimator(10.0)
    x = 0.0
    for k in range(201):  # westward at 2 m/s, the heading chattering across +-pi
        yaw = math.pi - 0.01 if k % 2 else -math.pi + 0.01
        if k:
            x -= 2.0 * 0.1  # the two ends' mean heading is pi (the long way: 0, east)
        d = est.update(0.1 * k, x, 0.0, yaw, 2.0)
    assert d == pytest.approx((0.0, 0.0), abs=1e-9)


def test_samples_not_finite_or_not_newer_leave_the_estimate_as_it_was():
    times = np.arange(0.0, 10.0 + 1e-9, 0.1)
    est = DriftEstimator(5.0)
    for t in times:
        d = est.update(t, (2.0 * math.cos(1.0) + CURRENT[0]) * t,
                       (2.0 * math.sin(1.0) + CURRENT[1]) * t, 1.0, 2.0)
    assert d == pytest.approx(CURRENT, abs=1e-9)
    for bad in ((math.nan, 0.0, 0.0, 1.0, 2.0), (11.0, math.inf, 0.0, 1.0, 2.0),
                (11.0, 0.0, 0.0, math.nan, 2.0), (11.0, 0.0, 0.0, 1.0, -math.inf),
                (times[-1], 500.0, 500.0, 1.0, 2.0), (3.0, 500.0, 500.0, 1.0, 2.0)):
        assert est.update(*bad) == d


@pytest.mark.parametrize('window', [0.0, -1.0, math.nan, math.inf, '60', None])
def test_a_window_that_is_not_a_positive_number_is_refused(window):
    with pytest.raises(ValueError, match='window_s'):
        DriftEstimator(window)


def test_gnss_like_noise_enters_as_the_docstring_says():
    # Gauss-Markov position error, sigma 1.5 m per axis, tau 20 s; W = 60 s, 0.1 s steps.
    sigma, tau, window, dt = 1.5, 20.0, 60.0, 0.1
    rng = np.random.default_rng(0)
    phi = math.exp(-dt / tau)
    errors = []
    for _ in range(300):
        est = DriftEstimator(window)
        e = rng.normal(0.0, sigma, 2)
        for k in range(int(window / dt) + 1):
            t = k * dt
            if k:
                e = phi * e + rng.normal(0.0, sigma * math.sqrt(1.0 - phi * phi), 2)
            d = est.update(t, 2.0 * t + e[0], e[1], 0.0, 2.0)
        errors.append(d)
    std = np.std(np.array(errors), axis=0)
    expected = sigma * math.sqrt(2.0 * (1.0 - math.exp(-window / tau))) / window
    assert expected == pytest.approx(0.035, abs=0.001)
    assert np.all((0.8 * expected < std) & (std < 1.25 * expected))


LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)


def test_the_guard_rolls_out_over_ground_with_the_drift():
    g = SafetyGuard(GuardParams(horizon_tr=0.5, step_s=1.0), LIMITS, 1.0)  # times 1, 2, 3
    me = UsvState(10.0, 20.0, 0.0, 2.0, 0.0, 0)
    still = g.rollout(me, [0.0, 1.0], [2.0, 5.0])
    drifted = g.rollout(me, [0.0, 1.0], [2.0, 5.0], CURRENT)
    assert np.allclose(drifted - still, np.array(CURRENT) * g.times[None, :, None])
    assert np.allclose(g.final_velocity(me, [0.0, 1.0], [2.0, 5.0], CURRENT)
                       - g.final_velocity(me, [0.0, 1.0], [2.0, 5.0]), CURRENT)


def test_a_buoy_the_current_sets_the_usv_onto_makes_the_guard_act():
    # Heading east at 2 m/s, a 1 m/s current to the north: over ground the USV makes for a
    # buoy at (24, 12), which it would pass 12 m abeam at its heading.
    g = SafetyGuard(GuardParams(radius_m=10.0), LIMITS, 1.0)
    me = UsvState(0.0, 0.0, 0.0, 2.0, 0.0, 0)
    buoy = [Motion(24.0, 12.0, 0.0, 0.0, 0.0)]
    ahead = Command(speed=2.0, yaw_rate=0.0)
    assert g.check(me, ahead, 0.0, buoy).state == 'pass'
    verdict = g.check(me, ahead, 0.0, buoy, drift=(0.0, 1.0))
    assert verdict.state == 'safe' and verdict.predicted_min_m < 1.0
    # A mate given over ground with the same drift is where the drifted rollout says.
    g = SafetyGuard(GuardParams(team_radius_m=5.0), LIMITS, 1.0)
    mate = Motion(0.0, 30.0, 2.0, 1.0, 0.0)  # abeam to port, in the same water
    assert g.check(me, ahead, 0.0, [], team=[mate], drift=(0.0, 1.0)).predicted_min_m \
        == pytest.approx(30.0)


def _drifting(params, method='aw', **kw):
    """Return a leader after 70 s of a straight run east at 3 m/s in a 0.5 m/s current north."""
    g = guidance(method, params=params, **kw)
    x = y = 0.0
    for k in range(700):
        stamp = EPOCH_NS + k * 100_000_000
        g.step({1: UsvState(x, y, 0.0, 3.0, stamp_ns=stamp)}, [])
        x, y = x + 0.3, y + 0.05
    return g, x, y, EPOCH_NS + 700 * 100_000_000


def test_a_step_gives_the_guard_its_drift_and_the_mates_over_ground():
    params = GuidanceParams(drift_window_s=60.0)
    g, x, y, stamp = _drifting(params, guard=GuardParams(team_radius_m=5.0))
    checks = watch(g.guard, 'check')
    team = {1: UsvState(x, y, 0.0, 3.0, stamp_ns=stamp),
            2: UsvState(x - 40.0, y, 0.0, 3.0, stamp_ns=stamp)}
    g.step(team, [obs(7, x + 100.0, y, stamp)])
    args = checks[-1][0]
    assert args[7] == pytest.approx((0.0, 0.5), abs=1e-9)
    assert args[5] == [pytest.approx((x - 40.0, y, 3.0, 0.5, 0.0), abs=1e-9)]
    # Off (the default): no drift, the mates along their heading, as the paper's water is still.
    g, x, y, stamp = _drifting(GuidanceParams(), guard=GuardParams(team_radius_m=5.0))
    checks = watch(g.guard, 'check')
    g.step({1: UsvState(x, y, 0.0, 3.0, stamp_ns=stamp),
            2: UsvState(x - 40.0, y, 0.0, 3.0, stamp_ns=stamp)}, [obs(7, x + 100.0, y, stamp)])
    assert checks[-1][0][7] == (0.0, 0.0) and checks[-1][0][5][0][3] == 0.0


@pytest.mark.parametrize('method', ['sbmpc', 'vo'])
def test_the_avoiders_see_the_targets_in_the_water_s_frame(method):
    g, x, y, stamp = _drifting(GuidanceParams(drift_window_s=60.0), method)
    calls = watch(g.avoider, 'command')
    for k in range(4):  # a buoy ahead, still over ground: it comes down on the USV at -0.5 m/s
        s = stamp + k * 100_000_000
        g.step({1: UsvState(x, y, 0.0, 3.0, stamp_ns=s)}, [obs(7, x + 150.0, y, s)])
    (target,) = calls[-1][0][4]
    assert (target.vx, target.vy) == pytest.approx((0.0, -0.5), abs=0.05)
    g, x, y, stamp = _drifting(GuidanceParams(), method)
    calls = watch(g.avoider, 'command')
    for k in range(4):
        s = stamp + k * 100_000_000
        g.step({1: UsvState(x, y, 0.0, 3.0, stamp_ns=s)}, [obs(7, x + 150.0, y, s)])
    (target,) = calls[-1][0][4]
    assert (target.vx, target.vy) == pytest.approx((0.0, 0.0), abs=0.05)


def test_the_rule_layer_sees_the_targets_in_the_water_s_frame():
    g, x, y, stamp = _drifting(GuidanceParams(drift_window_s=60.0, colregs=True))
    calls = watch(g.rules, 'decide')
    for k in range(4):
        s = stamp + k * 100_000_000
        g.step({1: UsvState(x, y, 0.0, 3.0, stamp_ns=s)}, [obs(7, x + 150.0, y, s)])
    (target,) = calls[-1][0][5]
    assert (target.vx, target.vy) == pytest.approx((0.0, -0.5), abs=0.05)


def test_the_window_is_a_guidance_parameter_of_its_own_range():
    assert GuidanceParams().drift_window_s == 0.0
    assert GuidanceParams(drift_window_s=0.0).drift_window_s == 0.0
    with pytest.raises(ValueError, match='drift_window_s must be >= 0'):
        GuidanceParams(drift_window_s=-1e-9)


def test_an_empty_track_stays_none_in_the_water_s_frame():
    g, _, _, _ = _drifting(GuidanceParams(drift_window_s=60.0, colregs=True))

    class Empty:
        def motion(self):
            return None
    g._tracks[5] = Empty()
    assert g._water_motions((0.1, 0.2))[5] is None
    assert g._water_motions((0.0, 0.0))[5] is None


def test_the_drift_counts_past_the_horizon_and_a_drift_of_one_east_too():
    # Stopped, drifting south at 8 m/s beside a vessel running south at 8 m/s 5 m east and
    # 120 m north: the two never close, over the horizon or past it.
    g = SafetyGuard(GuardParams(radius_m=20.0), LIMITS, 1.0)
    me = UsvState(0.0, 0.0, math.pi / 2, 0.0, 0.0, 0)
    target = [Motion(5.0, 120.0, 0.0, -8.0, 0.0)]
    stop = Command(speed=0.0, yaw_rate=0.0)
    assert g.check(me, stop, 0.0, target).predicted_min_m == pytest.approx(5.0)
    assert g.check(me, stop, 0.0, target, drift=(0.0, -8.0)).predicted_min_m == \
        pytest.approx(math.hypot(5.0, 120.0))
    east = g.rollout(me, [0.0], [0.0], (1.0, 0.0))
    assert np.allclose(east[0, :, 0], g.times) and np.allclose(east[0, :, 1], 0.0)
