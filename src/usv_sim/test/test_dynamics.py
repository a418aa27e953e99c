"""Unicycle dynamics of Eq. (1): exact limits, closed-form straight runs and constant turns."""

import math

from hypothesis import given, settings, strategies as st
import pytest
from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_sim.sim import dynamics
from usv_sim.sim.dynamics import step

LIM = UsvLimits(t_r_s=6.0, v_max_mps=7.0)  # a_max = 3.33 m/s^2, w_max = 1.67 rad/s


def test_straight_run_matches_closed_form():
    s = UsvState(0.0, 0.0, 0.3, 2.0, 0.0, 0)
    dt = 0.1
    for _ in range(10):  # accelerate at a_max toward 7 m/s for 1 s
        s = step(s, Command(7.0, 0.0), LIM, dt)
    a = LIM.a_max
    dist = 2.0 * 1.0 + 0.5 * a * 1.0 ** 2
    assert s.speed == pytest.approx(2.0 + a * 1.0, abs=1e-12)
    assert s.x == pytest.approx(dist * math.cos(0.3), abs=1e-9)
    assert s.y == pytest.approx(dist * math.sin(0.3), abs=1e-9)
    assert s.stamp_ns == 1_000_000_000


def test_constant_turn_matches_circle():
    v, w = 5.0, 0.5
    s = UsvState(0.0, 0.0, 0.0, v, 0.0, 0)
    for _ in range(31):
        s = step(s, Command(v, w), LIM, 0.1)
    t = 3.1
    radius = v / w
    assert s.x == pytest.approx(radius * math.sin(w * t), abs=1e-9)
    assert s.y == pytest.approx(radius * (1 - math.cos(w * t)), abs=1e-9)
    assert s.yaw == pytest.approx(w * t, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(v0=st.floats(0.0, 7.0), yaw=st.floats(-3.14, 3.14),
       v_cmd=st.floats(-100.0, 100.0), w_cmd=st.floats(-100.0, 100.0),
       t_r=st.floats(0.5, 20.0), dt=st.floats(0.01, 1.0))
def test_limits_hold_exactly(v0, yaw, v_cmd, w_cmd, t_r, dt):
    lim = UsvLimits(t_r, 7.0)
    v0 = min(v0, lim.v_max_mps)
    s0 = UsvState(10.0, -5.0, yaw, v0, 0.0, 0)
    s1 = step(s0, Command(v_cmd, w_cmd), lim, dt)
    assert 0.0 <= s1.speed <= lim.v_max_mps
    assert abs(s1.speed - v0) <= lim.a_max * dt * (1 + 1e-12)
    assert abs(s1.yaw_rate) <= lim.w_max
    assert s1.yaw_rate == max(-lim.w_max, min(lim.w_max, w_cmd))
    assert -math.pi <= s1.yaw < math.pi
    # The step never travels farther than the fastest it could go.
    assert math.hypot(s1.x - s0.x, s1.y - s0.y) <= max(v0, s1.speed) * dt + 1e-9
    assert s0 == UsvState(10.0, -5.0, yaw, v0, 0.0, 0)  # inputs untouched


def test_limits_follow_t_r():
    assert UsvLimits(10.0, 5.0).a_max == 2.0 and UsvLimits(10.0, 5.0).w_max == 1.0
    with pytest.raises(ValueError):
        UsvLimits(0.0, 5.0)
    with pytest.raises(ValueError):
        UsvLimits(5.0, -1.0)


def test_non_finite_command_holds():
    s = UsvState(0.0, 0.0, 0.0, 3.0, 0.0, 0)
    s1 = step(s, Command(math.nan, math.inf), LIM, 0.1)
    assert s1.speed == 3.0 and s1.yaw_rate == 0.0


def test_stamps_advance_by_dt_in_exact_nanoseconds():
    assert dynamics.dt_ns(0.1) == 100_000_000
    assert dynamics.dt_ns(3.0) == 3_000_000_000
    assert dynamics.dt_ns(0.05) == 50_000_000


def test_a_slow_speed_command_is_followed_not_raised():
    limits = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
    s = dynamics.step(UsvState(0.0, 0.0, 0.0, 0.5), Command(0.5, 0.0), limits, 0.1)
    assert s.speed == 0.5 and s.x == pytest.approx(0.05)


def test_a_turn_too_small_for_the_arc_formula_uses_the_mid_step_heading():
    # |omega dt| = 5e-7 < 1e-6: straight line at the mid-step heading th0 + omega dt / 2.
    limits = UsvLimits(t_r_s=6.0, v_max_mps=20.0)
    s = dynamics.step(UsvState(0.0, 0.0, 0.3, 10.0), Command(10.0, 1e-6), limits, 0.5)
    mid = 0.3 + 0.5 * 1e-6 * 0.5
    assert s.x == pytest.approx(5.0 * math.cos(mid), rel=0, abs=1e-13)
    assert s.y == pytest.approx(5.0 * math.sin(mid), rel=0, abs=1e-13)
    assert s.yaw == pytest.approx(0.3 + 5e-7, rel=0, abs=1e-15)
