"""Angle wrapping, yaw and quaternions (REP 103, tf2's z-y-x convention)."""

import math

import pytest
from usv_msgs_py.geometry import quaternion_to_yaw, wire_yaw, wrap_to_pi, yaw_to_quaternion

WRAPS = [(0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi), (3 * math.pi / 2, -math.pi / 2),
         (7.0, 7.0 - 2 * math.pi), (-7.0, -7.0 + 2 * math.pi)]


@pytest.mark.parametrize('angle, wrapped', WRAPS)
def test_wrap_to_pi_is_in_minus_pi_to_pi(angle, wrapped):
    assert wrap_to_pi(angle) == pytest.approx(wrapped, abs=1e-12)
    assert -math.pi <= wrap_to_pi(angle) < math.pi


def test_yaw_quaternion_is_the_unit_rotation_about_z():
    for yaw in (0.0, 0.3, -2.0, math.pi / 2):
        x, y, z, w = yaw_to_quaternion(yaw)
        assert (x, y) == (0.0, 0.0)
        assert (z, w) == (math.sin(yaw / 2), math.cos(yaw / 2))
        assert quaternion_to_yaw(x, y, z, w) == pytest.approx(yaw, abs=1e-12)
        assert wire_yaw(yaw) == pytest.approx(yaw, abs=1e-12)


def test_yaw_of_a_quaternion_with_roll_and_pitch_is_tf2s():
    # roll 0.2, pitch -0.1, yaw 1.0 (z-y-x): tf2's getRPY gives the yaw back.
    r, p, yaw = 0.2, -0.1, 1.0
    cr, sr, cp, sp = math.cos(r / 2), math.sin(r / 2), math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    w = cr * cp * cy + sr * sp * sy
    assert quaternion_to_yaw(x, y, z, w) == pytest.approx(yaw, abs=1e-12)
    # Not unit: the same heading (it was not, before it was normalized: 1.82 rad here).
    assert quaternion_to_yaw(2 * x, 2 * y, 2 * z, 2 * w) == pytest.approx(yaw, abs=1e-12)
    assert quaternion_to_yaw(0.0, 0.0, 0.0, 0.0) == 0.0


def test_a_unit_quaternion_is_not_normalized_so_its_yaw_is_the_same_float():
    # The simulator's wire yaw must stay bit for bit what it was: no normalization of a
    # quaternion whose norm is 1 to rounding (normalizing changes the last bits of some).
    for k in range(2000):
        x, y, z, w = yaw_to_quaternion(-math.pi + k * 2 * math.pi / 2000)
        plain = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        assert quaternion_to_yaw(x, y, z, w) == plain


@pytest.mark.parametrize('scale', [0.5, 1.2, 3.0])
def test_a_quaternion_of_any_norm_gives_its_heading(scale):
    x, y, z, w = (scale * c for c in yaw_to_quaternion(2.5))
    assert quaternion_to_yaw(x, y, z, w) == pytest.approx(2.5, abs=1e-12)


def test_the_hull_clearances_read_back_bit_for_bit():
    from usv_msgs_py.domain import format_clearance, parse_clearance

    clearance = {5: 0.1 + 0.2, 4: 35.236, 7: 0.0}
    text = format_clearance(clearance)
    assert text == '4:35.236 5:0.30000000000000004 7:0.0'
    assert parse_clearance(text) == clearance and parse_clearance('') == {}
    assert format_clearance({}) == ''
    for bad in ('4', '4:x', 'x:1.0', '-1:2.0', '4:-1.0', '4:nan', '4:1.0 4:2.0', '4;1.0'):
        with pytest.raises(ValueError, match='clearances'):
            parse_clearance(bad)
