"""
Conversions between the domain dataclasses and common_interfaces messages.

Every conversion is exact (float64 to float64, integer nanoseconds to ``sec``/``nanosec``)
except yaw, which travels as a quaternion and comes back within a few ulp; the simulator feeds
its in-process observers :func:`usv_msgs_py.geometry.wire_yaw` so both paths see the same value.

Detections travel as ``sensor_msgs/PointCloud2`` (the choice among common_interfaces types):
the header stamp marks the tick even when the cloud is empty, which lockstep needs (an empty
``MarkerArray`` would carry no stamp), Foxglove draws it as points, and each point carries the
obstacle id and its own stamp in the fields ``id`` (uint32), ``sec`` (int32) and ``nanosec``
(uint32) beside ``x``, ``y``, ``z`` (float64, exact).
"""

import math
import struct
from typing import List, Sequence

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
import numpy as np
from sensor_msgs.msg import JointState, PointCloud2, PointField
from std_msgs.msg import ColorRGBA, Header
from usv_msgs_py import display
from usv_msgs_py.domain import (Command, ObstacleObservation, STOP_STAMP_NS, UsvState,
                                WaypointPath)
from usv_msgs_py.geometry import quaternion_to_yaw, wrap_to_pi, yaw_to_quaternion
from usv_msgs_py.names import base_link_frame, FRAME_MAP, obstacle_frame
from visualization_msgs.msg import Marker, MarkerArray

_NS = 1_000_000_000

DETECTION_FIELDS = (
    PointField(name='x', offset=0, datatype=PointField.FLOAT64, count=1),
    PointField(name='y', offset=8, datatype=PointField.FLOAT64, count=1),
    PointField(name='z', offset=16, datatype=PointField.FLOAT64, count=1),
    PointField(name='id', offset=24, datatype=PointField.UINT32, count=1),
    PointField(name='sec', offset=28, datatype=PointField.INT32, count=1),
    PointField(name='nanosec', offset=32, datatype=PointField.UINT32, count=1),
)
_DETECTION_STRUCT = struct.Struct('<dddIiI')


def ns_to_time(stamp_ns: int) -> Time:
    """
    Return ``builtin_interfaces/Time`` of a non-negative stamp [ns], exactly.

    The one negative stamp allowed is :data:`usv_msgs_py.domain.STOP_STAMP_NS` (-1 s: a command
    that answers no tick).
    """
    stamp_ns = int(stamp_ns)
    if stamp_ns < 0 and stamp_ns != STOP_STAMP_NS:
        raise ValueError(f'negative stamp {stamp_ns} ns')
    return Time(sec=stamp_ns // _NS, nanosec=stamp_ns % _NS)


def time_to_ns(stamp: Time) -> int:
    """Return the stamp [ns] of a ``builtin_interfaces/Time``."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def header(stamp_ns: int, frame_id: str = FRAME_MAP) -> Header:
    """Return a header stamped ``stamp_ns`` [ns] in ``frame_id``."""
    return Header(stamp=ns_to_time(stamp_ns), frame_id=frame_id)


def state_to_odometry(state: UsvState, usv_id: int) -> Odometry:
    """Return ``nav_msgs/Odometry`` of a USV state: pose in ``map``, twist in the body frame."""
    msg = Odometry()
    msg.header = header(state.stamp_ns)
    msg.child_frame_id = base_link_frame(usv_id)
    msg.pose.pose.position.x = float(state.x)
    msg.pose.pose.position.y = float(state.y)
    qx, qy, qz, qw = yaw_to_quaternion(state.yaw)
    msg.pose.pose.orientation.x = qx
    msg.pose.pose.orientation.y = qy
    msg.pose.pose.orientation.z = qz
    msg.pose.pose.orientation.w = qw
    msg.twist.twist.linear.x = float(state.speed)
    msg.twist.twist.angular.z = float(state.yaw_rate)
    return msg


def odometry_to_state(msg: Odometry) -> UsvState:
    """Return the USV state of a ``nav_msgs/Odometry`` (planar part only)."""
    q = msg.pose.pose.orientation
    return UsvState(
        x=msg.pose.pose.position.x, y=msg.pose.pose.position.y,
        yaw=quaternion_to_yaw(q.x, q.y, q.z, q.w),
        speed=msg.twist.twist.linear.x, yaw_rate=msg.twist.twist.angular.z,
        stamp_ns=time_to_ns(msg.header.stamp))


def state_to_pose_stamped(state: UsvState) -> PoseStamped:
    """Return a ``geometry_msgs/PoseStamped`` in ``map`` (what Foxglove's 3D panel draws)."""
    odom = state_to_odometry(state, 0)
    return PoseStamped(header=odom.header, pose=odom.pose.pose)


def command_to_twist(command: Command, usv_id: int) -> TwistStamped:
    """Return ``geometry_msgs/TwistStamped`` of a command, in the USV's body frame."""
    msg = TwistStamped()
    msg.header = header(command.stamp_ns, base_link_frame(usv_id))
    msg.twist.linear.x = float(command.speed)
    msg.twist.angular.z = float(command.yaw_rate)
    return msg


def twist_to_command(msg: TwistStamped) -> Command:
    """Return the command of a ``geometry_msgs/TwistStamped`` (surge and yaw rate)."""
    return Command(speed=msg.twist.linear.x, yaw_rate=msg.twist.angular.z,
                   stamp_ns=time_to_ns(msg.header.stamp))


def waypoints_to_path(path: WaypointPath, frame_id: str = FRAME_MAP) -> Path:
    """Return ``nav_msgs/Path`` of waypoints; each pose faces the next waypoint."""
    msg = Path()
    msg.header = header(path.stamp_ns, frame_id)
    pts = path.points
    for i, (x, y) in enumerate(pts):
        (ax, ay), (bx, by) = (pts[i], pts[i + 1]) if i + 1 < len(pts) else (pts[i - 1], pts[i])
        yaw = math.atan2(by - ay, bx - ax)
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose.position.x = float(x)
        pose.pose.position.y = float(y)
        qx, qy, qz, qw = yaw_to_quaternion(yaw)
        pose.pose.orientation.z = qz
        pose.pose.orientation.w = qw
        msg.poses.append(pose)
    return msg


def path_to_waypoints(msg: Path) -> WaypointPath:
    """
    Return the waypoints of a ``nav_msgs/Path``.

    :raises ValueError: fewer than two poses, or a pose that is not finite.
    """
    return WaypointPath.from_points(
        [(p.pose.position.x, p.pose.position.y) for p in msg.poses],
        time_to_ns(msg.header.stamp))


def detections_to_cloud(detections: Sequence[ObstacleObservation], stamp_ns: int,
                        frame_id: str = FRAME_MAP) -> PointCloud2:
    """Return the ``sensor_msgs/PointCloud2`` of one tick's detections (possibly none)."""
    data = bytearray()
    for d in detections:
        t = ns_to_time(d.stamp_ns)
        data += _DETECTION_STRUCT.pack(float(d.x), float(d.y), 0.0, int(d.obstacle_id),
                                       t.sec, t.nanosec)
    msg = PointCloud2()
    msg.header = header(stamp_ns, frame_id)
    msg.height = 1
    msg.width = len(detections)
    msg.fields = list(DETECTION_FIELDS)
    msg.is_bigendian = False
    msg.point_step = _DETECTION_STRUCT.size
    msg.row_step = msg.point_step * msg.width
    msg.data = bytes(data)
    msg.is_dense = True
    return msg


def cloud_to_detections(msg: PointCloud2) -> List[ObstacleObservation]:
    """
    Return the detections of a ``sensor_msgs/PointCloud2`` written by :func:`detections_to_cloud`.

    :raises ValueError: the cloud's layout is not the detection layout.
    """
    layout = [(f.name, f.offset, f.datatype) for f in msg.fields]
    expected = [(f.name, f.offset, f.datatype) for f in DETECTION_FIELDS]
    if layout != expected or msg.point_step != _DETECTION_STRUCT.size or msg.is_bigendian:
        raise ValueError('point cloud is not in the detection layout (x, y, z, id, sec, nanosec)')
    data = bytes(msg.data)
    count = msg.width * msg.height
    if len(data) < count * msg.point_step:
        raise ValueError(f'point cloud holds {len(data)} bytes for {count} points')
    out = []
    for i in range(count):
        x, y, _, oid, sec, nsec = _DETECTION_STRUCT.unpack_from(data, i * msg.point_step)
        out.append(ObstacleObservation(obstacle_id=oid, x=x, y=y, stamp_ns=sec * _NS + nsec))
    return out


MAP_Z_M = -1.0
"""Height of the occupancy grid's plane [m]: below everything else drawn (at z = 0)."""


def occupancy_grid(occupancy: np.ndarray, resolution: float, origin: Sequence[float],
                   stamp_ns: int, frame_id: str = FRAME_MAP) -> OccupancyGrid:
    """
    Return ``nav_msgs/OccupancyGrid`` of a grid (int8, row 0 = bottom, as nav2 stores it).

    (``MapMetaData.resolution`` is float32: a 3.6 m map reads back as 3.5999999 m, which is
    why the guidance nodes load the map file itself and /map serves viewers.) The grid lies
    :data:`MAP_Z_M` below the water plane, so a viewer draws the path, trails and circles at
    z = 0 over it, never washed out by it.
    """
    msg = OccupancyGrid()
    msg.header = header(stamp_ns, frame_id)
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution = float(resolution)
    msg.info.height, msg.info.width = (int(v) for v in occupancy.shape)
    msg.info.origin.position.x = float(origin[0])
    msg.info.origin.position.y = float(origin[1])
    msg.info.origin.position.z = MAP_Z_M
    qx, qy, qz, qw = yaw_to_quaternion(float(origin[2]))
    msg.info.origin.orientation.z = qz
    msg.info.origin.orientation.w = qw
    msg.data = np.ascontiguousarray(occupancy, dtype=np.int8).ravel().tolist()
    return msg


DIAGNOSTIC_NAMES = (
    'w_s', 'cross_track_m', 'waypoint_index', 'nearest_obstacle_m',
    'force_inter_x', 'force_inter_y', 'force_waypoint_x', 'force_waypoint_y',
    'force_moving_x', 'force_moving_y', 'force_static_x', 'force_static_y',
    'force_consensus_x', 'force_consensus_y', 'force_total_x', 'force_total_y',
    'cmd_speed', 'cmd_yaw_rate', 'guard')
"""Names of the guidance diagnostics, in the order of ``JointState.position``. ``guard`` is
the index of the guard's state in :data:`usv_guidance.guard.GUARD_STATES` (0 off, 1 pass,
2 safe, 3 emergency: >= 2 means the guard replaced the command)."""


def diagnostics_message(values: Sequence[float], stamp_ns: int, usv_id: int) -> JointState:
    """
    Return the guidance diagnostics of one tick as ``sensor_msgs/JointState``.

    JointState is common_interfaces' stamped list of named float64 values: ``name`` holds
    :data:`DIAGNOSTIC_NAMES`, ``position`` the values (Foxglove plots ``.position[0]``).
    """
    if len(values) != len(DIAGNOSTIC_NAMES):
        raise ValueError(f'expected {len(DIAGNOSTIC_NAMES)} diagnostics, got {len(values)}')
    return JointState(header=header(stamp_ns, base_link_frame(usv_id)),
                      name=list(DIAGNOSTIC_NAMES), position=[float(v) for v in values])


SAFETY_NAMES = ('nearest_obstacle_m', 'nearest_usv_m', 'collision_distance_m')
"""Names of the simulator's per-tick safety values of one USV (``/usv_<i>/safety``): the true
centre distance to the nearest moving obstacle and to the nearest team mate [m] (inf when there
is none) and the scenario's collision distance [m] (the line a plot compares them with)."""


def safety_message(values: Sequence[float], stamp_ns: int, usv_id: int) -> JointState:
    """Return one tick's safety values of a USV (:data:`SAFETY_NAMES`) as JointState."""
    if len(values) != len(SAFETY_NAMES):
        raise ValueError(f'expected {len(SAFETY_NAMES)} safety values, got {len(values)}')
    return JointState(header=header(stamp_ns, base_link_frame(usv_id)),
                      name=list(SAFETY_NAMES), position=[float(v) for v in values])


NAV_ERROR_NAMES = ('position_error_m', 'east_error_m', 'north_error_m', 'heading_error_rad')
"""Names of a USV's per-tick navigation error (``/usv_<i>/nav_error``, with navigation noise):
the estimate less the truth, as distance, east and north [m] and heading wrapped to
[-pi, pi) [rad] (REP 103: positive is the estimate counter-clockwise of the truth)."""


def nav_error_message(estimate: UsvState, truth: UsvState, usv_id: int) -> JointState:
    """Return a tick's navigation error of a USV (:data:`NAV_ERROR_NAMES`), the truth's stamp."""
    dx, dy = estimate.x - truth.x, estimate.y - truth.y
    values = (math.hypot(dx, dy), dx, dy, wrap_to_pi(estimate.yaw - truth.yaw))
    return JointState(header=header(truth.stamp_ns, base_link_frame(usv_id)),
                      name=list(NAV_ERROR_NAMES), position=[float(v) for v in values])


def diagnostics_values(msg: JointState) -> dict:
    """Return {name: value} of a diagnostics message."""
    return dict(zip(msg.name, msg.position))


def _color(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))


def circle_marker(ns: str, marker_id: int, centre: Sequence[float], radius: float,
                  stamp_ns: int, color: Sequence[float],
                  width: float = display.CIRCLE_WIDTH_M) -> Marker:
    """Return a LINE_STRIP circle of ``radius`` [m] about ``centre`` in ``map``."""
    m = Marker(header=header(stamp_ns), ns=ns, id=int(marker_id), type=Marker.LINE_STRIP,
               action=Marker.ADD)
    m.pose.orientation.w = 1.0
    m.scale.x = float(width)
    m.color = _color(*color)
    m.lifetime = Duration(sec=1)
    for a in np.linspace(0.0, 2.0 * math.pi, 49):
        m.points.append(Point(x=float(centre[0] + radius * math.cos(a)),
                              y=float(centre[1] + radius * math.sin(a)), z=0.0))
    return m


def points_markers(ns: str, marker_id: int, points: np.ndarray, weights: np.ndarray,
                   stamp_ns: int) -> List[Marker]:
    """
    Return one flat SPHERE (a disc) per weighted point, its diameter growing with its weight.

    Used for the EAW repulsion points m_{k,0..Z} with their weights a p^(z-1) (Eq. 8): the
    largest sphere is the detected position, the series shrinks along the predicted path
    (:func:`usv_msgs_py.display.eaw_diameter`; size, not opacity: viewers drop a SPHERE_LIST's
    per-point alpha). Ids are
    ``marker_id * 1000 + z``; the markers message starts with a DELETEALL (see
    :func:`delete_all_marker`), so a shorter series leaves no stale spheres behind.
    """
    top = float(np.max(weights)) if len(weights) else 1.0
    out = []
    for z, ((x, y), w) in enumerate(zip(points, weights)):
        m = Marker(header=header(stamp_ns), ns=ns, id=int(marker_id) * 1000 + z,
                   type=Marker.SPHERE, action=Marker.ADD)
        m.pose.position.x, m.pose.position.y = float(x), float(y)
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = display.eaw_diameter(float(w) / (top or 1.0))
        m.scale.z = display.EAW_POINT_HEIGHT_M  # a disc: the obstacle's arrow shows above it
        m.color = _color(*display.EAW_COLOR)
        m.lifetime = Duration(sec=1)
        out.append(m)
    return out


def delete_all_marker(stamp_ns: int) -> Marker:
    """Return a DELETEALL marker: a viewer drops every marker of the topic seen before it."""
    return Marker(header=header(stamp_ns), action=Marker.DELETEALL)


def obstacle_marker(obstacle_id: int, state: UsvState, stamp_ns: int) -> Marker:
    """Return a red arrow at a moving obstacle's true pose (Foxglove draws no Odometry)."""
    m = Marker(header=header(stamp_ns), ns='obstacles', id=int(obstacle_id),
               type=Marker.ARROW, action=Marker.ADD)
    m.pose.position.x, m.pose.position.y = float(state.x), float(state.y)
    qx, qy, qz, qw = yaw_to_quaternion(state.yaw)
    m.pose.orientation.z, m.pose.orientation.w = qz, qw
    m.scale.x, m.scale.y, m.scale.z = 40.0, 14.0, 8.0
    m.color = _color(*display.OBSTACLE_COLOR)
    m.lifetime = Duration(sec=1)
    m.text = obstacle_frame(obstacle_id)
    return m


def marker_array(markers: List[Marker]) -> MarkerArray:
    """Wrap markers in a ``visualization_msgs/MarkerArray``."""
    return MarkerArray(markers=list(markers))


def trail_marker(usv_id: int, points: Sequence[Sequence[float]], stamp_ns: int,
                 color: Sequence[float], width: float = display.TRAIL_WIDTH_M) -> Marker:
    """
    Return a USV's whole track so far as one LINE_STRIP that replaces itself.

    The id is fixed (0 in namespace ``usv_<i>/trail``) and the marker never expires, so the
    latest message alone draws the full trail: a viewer that restores only the latest message
    per topic after a seek still shows it. ``width`` [m]; the line lies at
    :data:`usv_msgs_py.display.TRAIL_Z_M`, over the planned path. A track of one point is drawn
    as a line of two equal points (a viewer refuses a one-point LINE_STRIP).
    """
    m = Marker(header=header(stamp_ns), ns=f'usv_{int(usv_id)}/trail', id=0,
               type=Marker.LINE_STRIP, action=Marker.ADD)
    m.pose.orientation.w = 1.0
    m.scale.x = float(width)
    m.color = _color(*color)
    m.points = [Point(x=float(x), y=float(y), z=display.TRAIL_Z_M) for x, y in points]
    if len(m.points) == 1:
        m.points.append(m.points[0])
    return m
