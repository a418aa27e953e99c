"""Each conversion round-trips through real CDR bytes with its values preserved."""

import math

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry, Path
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import PointCloud2
from usv_msgs_py.domain import Command, ObstacleObservation, UsvState, WaypointPath
from usv_msgs_py.geometry import quaternion_to_yaw, wire_yaw, wrap_to_pi, yaw_to_quaternion
from usv_msgs_py.ros import convert

RNG = np.random.default_rng(11)


def cdr(msg):
    return deserialize_message(serialize_message(msg), type(msg))


def random_stamp():
    return int(RNG.integers(0, 2 ** 40)) * 1000 + int(RNG.integers(0, 1000))


@pytest.mark.parametrize('k', range(25))
def test_odometry_round_trip(k):
    s = UsvState(x=float(RNG.normal(0, 3000)), y=float(RNG.normal(0, 3000)),
                 yaw=float(RNG.uniform(-math.pi, math.pi)), speed=float(RNG.uniform(0, 9)),
                 yaw_rate=float(RNG.normal()), stamp_ns=random_stamp())
    msg = cdr(convert.state_to_odometry(s, 3))
    assert isinstance(msg, Odometry)
    assert msg.header.frame_id == 'map' and msg.child_frame_id == 'usv_3/base_link'
    back = convert.odometry_to_state(msg)
    assert (back.x, back.y, back.speed, back.yaw_rate, back.stamp_ns) == \
        (s.x, s.y, s.speed, s.yaw_rate, s.stamp_ns)
    # Yaw travels as a quaternion: back exactly as wire_yaw gives it, within 4 ulp of input.
    assert back.yaw == wire_yaw(s.yaw)
    assert abs(wrap_to_pi(back.yaw - s.yaw)) <= 4 * math.ulp(math.pi)


@pytest.mark.parametrize('k', range(10))
def test_twist_round_trip(k):
    c = Command(speed=float(RNG.uniform(0, 9)), yaw_rate=float(RNG.normal()),
                stamp_ns=random_stamp())
    msg = cdr(convert.command_to_twist(c, 2))
    assert isinstance(msg, TwistStamped) and msg.header.frame_id == 'usv_2/base_link'
    assert convert.twist_to_command(msg) == c


def test_path_round_trip():
    pts = [(float(x), float(y)) for x, y in RNG.normal(0, 2000, (17, 2))]
    path = WaypointPath.from_points(pts, stamp_ns=random_stamp())
    msg = cdr(convert.waypoints_to_path(path))
    assert isinstance(msg, Path) and len(msg.poses) == 17
    assert all(p.header.frame_id == 'map' for p in msg.poses)
    assert convert.path_to_waypoints(msg) == path


def test_path_with_too_few_poses_is_refused():
    msg = convert.waypoints_to_path(WaypointPath.from_points([(0, 0), (1, 1)]))
    msg.poses = msg.poses[:1]
    with pytest.raises(ValueError, match='at least 2'):
        convert.path_to_waypoints(cdr(msg))
    msg = convert.waypoints_to_path(WaypointPath.from_points([(0, 0), (1, 1)]))
    msg.poses[0].pose.position.x = math.nan
    with pytest.raises(ValueError, match='finite'):
        convert.path_to_waypoints(cdr(msg))


@pytest.mark.parametrize('n', [0, 1, 4])
def test_detections_round_trip(n):
    stamp = random_stamp()
    dets = [ObstacleObservation(obstacle_id=int(RNG.integers(0, 2 ** 32)),
                                x=float(RNG.normal(0, 3000)), y=float(RNG.normal(0, 3000)),
                                stamp_ns=stamp - int(RNG.integers(0, 10 ** 9)))
            for _ in range(n)]
    msg = cdr(convert.detections_to_cloud(dets, stamp))
    assert isinstance(msg, PointCloud2)
    assert convert.time_to_ns(msg.header.stamp) == stamp  # the tick, even with no point
    assert convert.cloud_to_detections(msg) == dets


def test_foreign_cloud_is_refused():
    msg = convert.detections_to_cloud([], 0)
    msg.fields = msg.fields[:3]
    with pytest.raises(ValueError, match='detection layout'):
        convert.cloud_to_detections(msg)


def test_stamps_and_quaternions():
    assert convert.time_to_ns(convert.ns_to_time(123_456_789_012)) == 123_456_789_012
    with pytest.raises(ValueError):
        convert.ns_to_time(-1)
    for yaw in np.linspace(-3 * math.pi, 3 * math.pi, 97):
        back = quaternion_to_yaw(*yaw_to_quaternion(yaw))
        assert abs(wrap_to_pi(back - yaw)) < 1e-12
        assert -math.pi <= wrap_to_pi(yaw) < math.pi


@pytest.mark.parametrize('k', range(25))
def test_fast_odometry_reader_matches_rclpy(k):
    from usv_msgs_py.cdr import odometry_frames, odometry_state

    s = UsvState(x=float(RNG.normal(0, 3000)), y=float(RNG.normal(0, 3000)),
                 yaw=float(RNG.uniform(-math.pi, math.pi)), speed=float(RNG.uniform(0, 9)),
                 yaw_rate=float(RNG.normal()), stamp_ns=random_stamp())
    msg = convert.state_to_odometry(s, int(RNG.integers(1, 1000)))
    msg.child_frame_id += 'x' * int(RNG.integers(0, 7))  # every string alignment
    data = serialize_message(msg)
    assert odometry_state(data) == convert.odometry_to_state(deserialize_message(data, Odometry))
    assert odometry_frames(data) == ('map', msg.child_frame_id)
    with pytest.raises(ValueError):
        odometry_state(data[:40])
