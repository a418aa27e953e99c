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
    # The stop command's stamp answers no tick: -1 s, through the message and back.
    from usv_msgs_py.domain import STOP_STAMP_NS
    assert convert.ns_to_time(STOP_STAMP_NS).sec == -1
    assert convert.time_to_ns(convert.ns_to_time(STOP_STAMP_NS)) == STOP_STAMP_NS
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


def test_trail_is_one_line_strip_that_replaces_itself():
    from usv_msgs_py.display import TRAIL_WIDTH_M, TRAIL_Z_M
    from visualization_msgs.msg import Marker

    track = [(0.0, 0.0), (10.0, 5.0), (20.0, 5.5)]
    a = convert.trail_marker(2, track[:2], 1_000, (1.0, 0.5, 0.0, 1.0))
    b = convert.trail_marker(2, track, 2_000, (1.0, 0.5, 0.0, 1.0))
    # Same namespace and id: the second replaces the first; it holds the whole track.
    assert (a.ns, a.id, a.type, a.action) == (b.ns, b.id, Marker.LINE_STRIP, Marker.ADD)
    assert a.ns == 'usv_2/trail'
    assert [(p.x, p.y, p.z) for p in b.points] == [(x, y, TRAIL_Z_M) for x, y in track]
    assert TRAIL_Z_M > 0.0  # drawn over the planned path (z = 0)
    assert (b.lifetime.sec, b.lifetime.nanosec) == (0, 0)  # never expires
    assert b.scale.x == TRAIL_WIDTH_M and b.header.frame_id == 'map'


def test_eaw_points_are_spheres_sized_by_weight():
    from usv_msgs_py.display import EAW_POINT_DIAMETER_M, EAW_POINT_HEIGHT_M, eaw_share
    from visualization_msgs.msg import Marker

    points = np.array([[0.0, 0.0], [5.0, 1.0], [10.0, 2.0], [15.0, 3.0]])
    weights = np.array([0.4, 0.2, 0.1, 0.0])  # a p^(z-1) with p = 1/2, and a zero weight
    out = convert.points_markers('usv_1/prediction', 10, points, weights, 7)
    assert [m.type for m in out] == [Marker.SPHERE] * 4
    assert [m.id for m in out] == [10_000, 10_001, 10_002, 10_003]
    assert [(m.pose.position.x, m.pose.position.y) for m in out] == [tuple(p) for p in points]
    small, large = EAW_POINT_DIAMETER_M
    sizes = [m.scale.x for m in out]
    assert sizes == pytest.approx([large, (small + large) / 2, small + (large - small) / 4,
                                   small])
    assert [eaw_share(s) for s in sizes] == pytest.approx(list(weights / 0.4))
    assert all(m.color.a == 1.0 for m in out)  # opaque: viewers drop per-point alpha anyway
    assert all(m.scale.z == EAW_POINT_HEIGHT_M < EAW_POINT_DIAMETER_M[0] for m in out)  # discs
    assert convert.points_markers('p', 1, np.zeros((0, 2)), np.zeros(0), 7) == []
    assert convert.delete_all_marker(7).action == Marker.DELETEALL


def test_safety_message_and_the_map_below_the_water_plane():
    msg = convert.safety_message((12.5, math.inf, 10.0), 3_000_000_001, 2)
    assert list(msg.name) == list(convert.SAFETY_NAMES)
    assert list(msg.position) == [12.5, math.inf, 10.0]
    assert msg.header.frame_id == 'usv_2/base_link' and msg.header.stamp.nanosec == 1
    with pytest.raises(ValueError, match='expected 3 safety values'):
        convert.safety_message((1.0,), 0, 1)
    grid = convert.occupancy_grid(np.zeros((2, 3), dtype=np.int8), 3.6, (1.0, 2.0, 0.0), 0)
    assert grid.info.origin.position.z == convert.MAP_Z_M < 0.0
    assert (grid.info.width, grid.info.height) == (3, 2)
