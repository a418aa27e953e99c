"""
Fast reading of the few CDR messages the hot loop receives, without building message objects.

Deserializing a ``nav_msgs/Odometry`` with rclpy costs about 57 us (its two 36-float
covariances become arrays); a guidance node of a six-USV team takes six per tick. Reading the
planar state straight from the CDR bytes costs a few microseconds. The layout is XCDR1 as
Fast DDS writes it: a 4-byte encapsulation header, then fields aligned to their size relative
to the end of that header. Only little-endian payloads are read here (every platform ROS 2
Jazzy supports); anything else raises ValueError, and callers fall back to full
deserialization. Tests compare every field with rclpy's own deserializer.
"""

import struct

from usv_msgs_py.domain import UsvState
from usv_msgs_py.geometry import quaternion_to_yaw

_STAMP = struct.Struct('<iI')
_LEN = struct.Struct('<I')
_POSE = struct.Struct('<7d')
_TWIST = struct.Struct('<6d')
_NS = 1_000_000_000


def _skip_string(data: bytes, pos: int) -> int:
    pos += (-(pos - 4)) % 4
    (n,) = _LEN.unpack_from(data, pos)
    return pos + 4 + n


def odometry_state(data: bytes) -> UsvState:
    """
    Return the planar :class:`UsvState` of a CDR-serialized ``nav_msgs/Odometry``.

    :raises ValueError: not a little-endian CDR payload, or too short.
    """
    if len(data) < 4 or data[0] != 0 or data[1] != 1:
        raise ValueError('not a little-endian CDR payload')
    try:
        sec, nsec = _STAMP.unpack_from(data, 4)
        pos = _skip_string(data, 12)      # header.frame_id
        pos = _skip_string(data, pos)     # child_frame_id
        pos += (-(pos - 4)) % 8
        x, y, _, qx, qy, qz, qw = _POSE.unpack_from(data, pos)
        pos += _POSE.size + 36 * 8
        vx, _, _, _, _, wz = _TWIST.unpack_from(data, pos)
    except struct.error as exc:
        raise ValueError(f'truncated Odometry payload ({exc})') from None
    return UsvState(x=x, y=y, yaw=quaternion_to_yaw(qx, qy, qz, qw), speed=vx, yaw_rate=wz,
                    stamp_ns=sec * _NS + nsec)


def odometry_frames(data: bytes) -> tuple:
    """Return (frame_id, child_frame_id) of a CDR-serialized ``nav_msgs/Odometry``."""
    pos = 12
    out = []
    for _ in range(2):
        pos += (-(pos - 4)) % 4
        (n,) = _LEN.unpack_from(data, pos)
        out.append(data[pos + 4:pos + 4 + n - 1].decode('utf-8'))
        pos += 4 + n
    return tuple(out)
