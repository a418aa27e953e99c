"""
Planar geometry helpers shared by every package: the one angle-wrapping helper and yaw/quaternion.

Conventions follow REP 103: x east, y north, metres; yaw counter-clockwise from east, radians.
The naming follows Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control* (2021),
whose ``ssa`` (smallest signed angle) is :func:`wrap_to_pi` here.
"""

import math
from typing import Tuple


def wrap_to_pi(angle_rad: float) -> float:
    """
    Return the angle wrapped to [-pi, pi) (Fossen's smallest signed angle, ``ssa``).

    :param angle_rad: any finite angle [rad].
    :returns: the equivalent angle in [-pi, pi) [rad].
    """
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def yaw_to_quaternion(yaw_rad: float) -> Tuple[float, float, float, float]:
    """
    Return the unit quaternion (x, y, z, w) of a rotation by ``yaw_rad`` about +z.

    :param yaw_rad: yaw [rad].
    """
    half = 0.5 * yaw_rad
    return (0.0, 0.0, math.sin(half), math.cos(half))


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """
    Return the yaw [rad] in [-pi, pi] of a quaternion (x, y, z, w), which need not be unit.

    Uses the z-y-x Euler convention of tf2, so a quaternion with roll or pitch still gives the
    heading a vessel would show. The formula is that of a unit quaternion; one whose squared
    norm is off 1 by more than 1e-9 is normalized first (a unit one is used as it is, so the
    yaw of every message the simulator sends stays the same float).
    """
    n = x * x + y * y + z * z + w * w
    if abs(n - 1.0) > 1e-9 and n > 0.0:
        k = 1.0 / math.sqrt(n)
        x, y, z, w = x * k, y * k, z * k, w * k
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wire_yaw(yaw_rad: float) -> float:
    """
    Return yaw as it reads after a trip through a message quaternion.

    The simulator hands every observer (in-process guidance or a ROS node) the yaw through this
    function, so a batch run and a ROS run see the very same float (the round trip differs from
    the input by at most a few ulp).
    """
    return quaternion_to_yaw(*yaw_to_quaternion(yaw_rad))
