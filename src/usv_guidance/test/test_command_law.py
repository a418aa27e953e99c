"""The force-to-command laws of Section 3.2.3: heading along F, ||F|| as control, limits."""

import math

from hypothesis import given, settings, strategies as st
import pytest
from usv_guidance.guidance import UsvGuidance
from usv_guidance.params import COMMAND_LAWS, GuidanceParams
from usv_msgs_py.domain import UsvLimits, UsvState, WaypointPath
from usv_msgs_py.geometry import wrap_to_pi

PATH = WaypointPath.from_points([(0.0, 0.0), (0.0, 1000.0)])
LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
NORTH = math.pi / 2


def guidance(law='paper', **kw):
    return UsvGuidance(2, 1, LIMITS, 'aw', GuidanceParams(command_law=law, **kw), PATH, 0.1)


def me(yaw=NORTH, speed=4.0):
    return UsvState(0.0, 0.0, yaw, speed, 0.0, 0)


def test_paper_law_steers_toward_a_strong_force_and_applies_its_along_component():
    g = guidance()
    k = g.params.k_heading
    # A strong force 30 degrees to port of the heading: full authority.
    f = 2.0
    ang = NORTH + math.radians(30.0)
    cmd, error = g._command(me(), (f * math.cos(ang), f * math.sin(ang)))
    assert error == pytest.approx(math.radians(30.0))
    assert cmd.yaw_rate == pytest.approx(min(k * math.radians(30.0), LIMITS.w_max))
    accel = min(f * math.cos(math.radians(30.0)), LIMITS.a_max)
    assert cmd.speed == pytest.approx(4.0 + accel * 0.1)


def test_paper_law_turns_away_from_a_strong_backward_force_and_brakes():
    g = guidance()
    # Head-on repulsion, slightly from starboard: F points astern and a little to port.
    ang = NORTH + math.pi - 0.2
    cmd, error = g._command(me(), (3.0 * math.cos(ang), 3.0 * math.sin(ang)))
    assert error == pytest.approx(wrap_to_pi(math.pi - 0.2))
    assert cmd.yaw_rate == pytest.approx(LIMITS.w_max)  # hard to port, toward F
    assert cmd.speed == pytest.approx(4.0 - min(3.0 * math.cos(0.2), LIMITS.a_max) * 0.1)


def test_paper_law_weak_force_turns_only_its_share_of_the_way():
    g = guidance(heading_authority_mps2=0.4)
    f = 0.1  # a quarter of the authority
    ang = NORTH - 1.0
    _, error = g._command(me(), (f * math.cos(ang), f * math.sin(ang)))
    assert error == pytest.approx(-1.0 * f / 0.4)


def test_paper_law_holds_heading_when_the_field_vanishes_and_flips():
    g = guidance()
    # Rounding noise at equilibrium flips F from side to side: the yaw rate stays tiny.
    rates = []
    for sign in (1.0, -1.0, 1.0, -1.0):
        cmd, _ = g._command(me(), (sign * 1e-9, -sign * 1e-9))
        rates.append(cmd.yaw_rate)
        assert cmd.speed == pytest.approx(4.0, abs=1e-9)
    assert max(abs(r) for r in rates) < 1e-7
    cmd, error = g._command(me(), (0.0, 0.0))
    assert cmd.yaw_rate == 0.0 and error == 0.0 and cmd.speed == 4.0


def test_velocity_law_only_brakes_on_a_backward_force():
    g = guidance('velocity')
    cmd, _ = g._command(me(), (0.0, -1.0))  # straight astern
    assert cmd.yaw_rate == 0.0 and cmd.speed == pytest.approx(4.0 - 0.1)
    # The paper law, given the same force, turns.
    cmd_paper, _ = guidance()._command(me(), (0.01, -1.0))
    assert abs(cmd_paper.yaw_rate) == pytest.approx(LIMITS.w_max)


def test_unknown_law_is_refused_by_name():
    with pytest.raises(ValueError, match='command_law'):
        GuidanceParams(command_law='magic')
    with pytest.raises(ValueError, match='heading_authority_mps2'):
        GuidanceParams(heading_authority_mps2=0.0)


finite = st.floats(-1e12, 1e12, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(fx=finite, fy=finite, yaw=st.floats(-10.0, 10.0), speed=st.floats(-5.0, 20.0),
       law=st.sampled_from(COMMAND_LAWS), leader=st.booleans())
def test_every_command_respects_the_limits(fx, fy, yaw, speed, law, leader):
    g = UsvGuidance(1 if leader else 2, 1, LIMITS, 'aw', GuidanceParams(command_law=law),
                    PATH, 0.1)
    cmd, error = g._command(me(yaw, speed), (fx, fy))
    assert math.isfinite(cmd.speed) and math.isfinite(cmd.yaw_rate) and math.isfinite(error)
    assert abs(cmd.yaw_rate) <= LIMITS.w_max
    cap = LIMITS.v_max_mps * (g.params.leader_speed_ratio if leader else 1.0)
    assert 0.0 <= cmd.speed <= cap
    now = min(max(speed, 0.0), cap)
    assert abs(cmd.speed - now) <= LIMITS.a_max * 0.1 + 1e-9
