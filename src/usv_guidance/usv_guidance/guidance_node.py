"""
``guidance_node``: one USV's layer 2 on the ROS graph (one process per USV, namespace usv_<i>).

Subscribes the planned path (``/planner/path``, latched), the odometry of every team member
(``/usv_<j>/odom``) and its own detections (``detections``, sensor_msgs/PointCloud2). Once it
holds, for one tick, every team member's odometry and its detections, it runs the very
:class:`usv_guidance.guidance.UsvGuidance` the batch runner runs and publishes ``cmd_vel``
(geometry_msgs/TwistStamped, stamped with the tick) and diagnostics: ``guidance/diagnostics``
(sensor_msgs/JointState: w_s, cross-track error, every force term, the command) and
``markers`` (visualization_msgs/MarkerArray, every ``marker_every_n_ticks`` ticks: a DELETEALL,
then the FOV circle d, the repulsion circle d_repel and the EAW points, one sphere each, sized
by weight), all in frame ``map``; colours and sizes from :mod:`usv_msgs_py.display`.

The static obstacles come from the map file itself (parameter ``map_yaml``), not from /map:
OccupancyGrid stores the resolution as float32, and the node must see the map the batch
runner sees, bit for bit.

Inputs stamped with the tick it last answered are the simulator sending a waiting tick again
(its answer may have been lost, or not reached a reader that matched late): it publishes the
same answer again, not a new one, so the run cannot change. If its inputs stop (the simulator
died) for ``input_timeout_s`` of wall time after it has answered a tick, it publishes a zero
command (speed 0, yaw rate 0) once, stamped :data:`usv_msgs_py.domain.STOP_STAMP_NS` (it answers
no tick: lockstep never takes it for one), and warns; it resumes when inputs come back.
Parameters: ``usv_id``, ``leader_id``, ``team`` (ids), ``method`` (unweighted, aw, eaw),
``t_r_s``, ``v_max_mps``, ``dt_s``, ``map_yaml``, ``input_timeout_s``,
``marker_every_n_ticks``, every field of :class:`usv_guidance.params.GuidanceParams` under
its own name (a set-parameter that GuidanceParams refuses is rejected and the old value kept),
``guard`` (the safety guard, beyond the paper; default false) and every field of
:class:`usv_guidance.guard.GuardParams` as ``guard.<field>``, every field of
:class:`usv_guidance.methods.sbmpc.SbmpcParams` as ``sbmpc.<field>`` and of
:class:`usv_guidance.methods.vo.VoParams` as ``vo.<field>`` (the methods sbmpc and vo), every
field of :class:`usv_guidance.rules.mode.ModeParams` as ``colregs.<field>`` (the rule-aware
mode's, on with ``colregs``), and
``clearance_m``, the hull clearance per obstacle (:func:`usv_msgs_py.domain.format_clearance`:
``'id:metres ...'``, the sums of this USV's and each obstacle's hull radii; ``''``: points, as
in the paper) and ``team_clearance_m``, the same per team mate (for the guard's team check),
all read at start-up.
"""

from dataclasses import fields
import math
import sys
import time
from typing import Dict, List, Optional

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState, PointCloud2
from usv_guidance.guard import GUARD_STATES, GuardParams
from usv_guidance.guidance import GuidanceOutput, UsvGuidance
from usv_guidance.land import LandField
from usv_guidance.methods.sbmpc import SbmpcParams
from usv_guidance.methods.vo import VoParams
from usv_guidance.params import GuidanceParams, METHODS
from usv_guidance.rules.mode import ModeParams
from usv_msgs_py import display, names
from usv_msgs_py.cdr import odometry_state
from usv_msgs_py.domain import Command, parse_clearance, STOP_STAMP_NS, UsvLimits, UsvState
from usv_msgs_py.ros import convert, qos
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import (declare, declare_dataclass, ivar_docs, ParameterError,
                                    read_dataclass, validating_callback)
from usv_planner.map_io import load_map, MapError
from usv_planner.maps import DEFAULT_MAP
from visualization_msgs.msg import MarkerArray


_PENDING_TICKS = 50


def _prune(store: Dict[int, object]) -> None:
    """Keep the newest ticks only: a tick whose inputs never complete must not pile up."""
    while len(store) > _PENDING_TICKS:
        del store[min(store)]


class GuidanceNode(Node):
    """Thin adapter around one :class:`UsvGuidance`; see the module docstring."""

    def __init__(self) -> None:
        """Declare and read the parameters; raise ParameterError on a bad one."""
        super().__init__('guidance_node')
        self.usv_id = declare(self, 'usv_id', 1, 'this USV id i (namespace usv_<i>)', 0, 10000)
        self.leader_id = declare(self, 'leader_id', 1, 'the leader id h', 0, 10000)
        self.team = [int(i) for i in declare(self, 'team', [1, 2, 3], 'ids of the whole team')]
        self.method = declare(self, 'method', 'eaw', 'unweighted, aw or eaw')
        t_r = declare(self, 't_r_s', 6.0, 'maneuvering response time t_r [s]', 0.0, 1e4)
        v_max = declare(self, 'v_max_mps', 7.0, 'top speed [m/s]', 0.0, 1e3)
        self.dt_s = declare(self, 'dt_s', 0.1, 'control period (the sim step) [s]', 0.0, 10.0)
        self.map_yaml = declare(self, 'map_yaml', DEFAULT_MAP, 'nav2 map YAML (static obstacles)')
        self.input_timeout_s = declare(self, 'input_timeout_s', 2.0,
                                       'wall time without inputs before a zero command [s]',
                                       0.0, 3600.0)
        self.marker_every = declare(self, 'marker_every_n_ticks', 5,
                                    'publish the markers every n ticks', 1, 100000)
        declare_dataclass(self, GuidanceParams(), '', ivar_docs(GuidanceParams),
                          {f.name: (0.0, None) for f in fields(GuidanceParams)})
        self.use_guard = declare(self, 'guard', False,
                                 'the safety guard between guidance and vessel (beyond the paper)')
        # The tunables of the guard, of the methods sbmpc and vo and of the rule-aware mode,
        # as <group>.<field>; UsvGuidance takes the last three by keyword (mode: colregs).
        tunables = {}
        for group, cls in (('guard', GuardParams), ('sbmpc', SbmpcParams), ('vo', VoParams),
                           ('colregs', ModeParams)):
            declare_dataclass(self, cls(), group + '.', ivar_docs(cls),
                              {f.name: (0.0, None) for f in fields(cls)})
            tunables[group] = read_dataclass(self, cls, group + '.')
        guard_params = tunables.pop('guard')
        tunables['mode'] = tunables.pop('colregs')
        self.methods = tunables
        text = declare(self, 'clearance_m', '',
                       "hull clearance per obstacle, 'id:metres ...' ('': points)")
        try:
            self.clearance = parse_clearance(text)
        except ValueError as exc:
            raise ParameterError(f"parameter 'clearance_m': {exc}") from None
        text = declare(self, 'team_clearance_m', '',
                       "hull clearance per team mate for the guard, 'id:metres ...' "
                       "('': points)")
        try:
            self.team_clearance = parse_clearance(text)
        except ValueError as exc:
            raise ParameterError(f"parameter 'team_clearance_m': {exc}") from None
        if self.method not in METHODS:
            raise ParameterError(f"parameter 'method': expected one of {', '.join(METHODS)}, "
                                 f'got {self.method!r}')
        if self.usv_id not in self.team or self.leader_id not in self.team:
            raise ParameterError(f"parameter 'team': {self.team} must hold usv_id "
                                 f'{self.usv_id} and leader_id {self.leader_id}')
        try:
            self.limits = UsvLimits(float(t_r), float(v_max))
        except ValueError as exc:
            raise ParameterError(f"parameter '{str(exc).split()[0]}': {exc}") from None
        if not self.dt_s > 0.0:
            raise ParameterError(f"parameter 'dt_s': must be > 0, got {self.dt_s}")
        self.params = read_dataclass(self, GuidanceParams, '')
        self.guard_params = guard_params if self.use_guard else None
        self.add_on_set_parameters_callback(
            validating_callback(lambda: self.params, '', self._apply_params))
        self.land = LandField(load_map(self.map_yaml))
        self.guidance: Optional[UsvGuidance] = None
        self._odom: Dict[int, Dict[int, object]] = {}
        self._detections: Dict[int, list] = {}
        self._last_tick = -1
        self._answer: Optional[TwistStamped] = None
        self._last_input_wall = None
        self._stopped = False
        self._ticks = 0

        self.cmd_pub = self.create_publisher(TwistStamped, names.TOPIC_CMD_VEL, qos.TICK)
        self.diag_pub = self.create_publisher(JointState, names.TOPIC_DIAGNOSTICS, qos.TICK)
        self.marker_pub = self.create_publisher(MarkerArray, names.TOPIC_MARKERS, qos.TICK)
        self.create_subscription(Path, '/' + names.TOPIC_PATH, self._on_path, qos.LATCHED)
        for j in self.team:
            # Raw CDR: the planar state is read straight from the bytes (usv_msgs_py.cdr),
            # an order of magnitude cheaper than building the Odometry object.
            self.create_subscription(Odometry, names.peer_odom_topic(j),
                                     lambda data, j=j: self._on_odom(j, data), qos.LOCKSTEP,
                                     raw=True)
        self.create_subscription(PointCloud2, names.TOPIC_DETECTIONS, self._on_detections,
                                 qos.LOCKSTEP)
        self.create_timer(0.2, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _apply_params(self, params: GuidanceParams) -> None:
        self.params = params
        if self.guidance is not None:
            self.guidance.params = params

    # Callbacks store, then hand over to _step, which computes.
    def _on_path(self, msg: Path) -> None:
        try:
            path = convert.path_to_waypoints(msg)
        except ValueError as exc:
            self.get_logger().warning(f'path refused: {exc}', throttle_duration_sec=5.0)
            return
        if self.guidance is None:
            self.guidance = UsvGuidance(self.usv_id, self.leader_id, self.limits, self.method,
                                        self.params, path, self.dt_s, self.land,
                                        self.guard_params, self.clearance or None,
                                        team_clearance=self.team_clearance or None,
                                        **self.methods)
        else:
            self.guidance.set_path(path)
        self._step()

    def _on_odom(self, usv_id: int, data: bytes) -> None:
        try:
            state = odometry_state(data)
        except ValueError:
            state = convert.odometry_to_state(deserialize_message(data, Odometry))
        if not state.is_finite():
            self.get_logger().warning(f'non-finite odometry of usv_{usv_id} dropped',
                                      throttle_duration_sec=5.0)
            return
        if state.stamp_ns == self._last_tick:
            self._last_input_wall = time.monotonic()
            return  # the tick sent again: the answer goes again with its detections
        if state.stamp_ns < self._last_tick:
            self.get_logger().warning(f'odometry of usv_{usv_id} older than the last tick '
                                      'answered dropped', throttle_duration_sec=5.0)
            return
        self._odom.setdefault(state.stamp_ns, {})[usv_id] = state
        _prune(self._odom)
        self._last_input_wall = time.monotonic()
        self._step()

    def _on_detections(self, msg: PointCloud2) -> None:
        try:
            dets = convert.cloud_to_detections(msg)
        except ValueError as exc:
            self.get_logger().warning(f'detections refused: {exc}', throttle_duration_sec=5.0)
            return
        kept = [d for d in dets if d.is_finite()]
        if len(kept) < len(dets):
            self.get_logger().warning('non-finite detections dropped', throttle_duration_sec=5.0)
        stamp = convert.time_to_ns(msg.header.stamp)
        if stamp == self._last_tick and self._answer is not None:
            # The simulator sent the tick it waits for again: send the same answer again.
            self._last_input_wall = time.monotonic()
            self.cmd_pub.publish(self._answer)
            return
        if stamp <= self._last_tick:
            self.get_logger().warning('detections older than the last tick answered dropped',
                                      throttle_duration_sec=5.0)
            return
        self._detections[stamp] = kept
        _prune(self._detections)
        self._last_input_wall = time.monotonic()
        self._step()

    def _ready_tick(self) -> Optional[int]:
        """Return the newest tick whose inputs are all in and that is not answered yet."""
        for stamp in sorted(self._odom, reverse=True):
            if stamp <= self._last_tick:
                break
            if stamp in self._detections and all(j in self._odom[stamp] for j in self.team):
                return stamp
        return None

    def _step(self) -> None:
        if self.guidance is None:
            return
        stamp = self._ready_tick()
        if stamp is None:
            return
        team = self._odom[stamp]
        out = self.guidance.step(team, self._detections[stamp])
        self._last_tick = stamp
        for store in (self._odom, self._detections):
            for old in [s for s in store if s <= stamp]:
                del store[old]
        self._answer = convert.command_to_twist(out.command, self.usv_id)
        self.cmd_pub.publish(self._answer)
        self._publish_diagnostics(out, stamp, team[self.usv_id])
        if self._stopped:
            self.get_logger().info('inputs are back: guidance resumed')
            self._stopped = False

    def _publish_diagnostics(self, out: GuidanceOutput, stamp: int, me: UsvState) -> None:
        nearest = min((t.distance_m for t in out.obstacles), default=math.inf)
        values = [out.w_s, out.cross_track_m, float(out.waypoint_index), nearest,
                  *out.force_inter, *out.force_waypoint, *out.force_moving, *out.force_static,
                  *out.force_consensus, *out.force_total, out.command.speed,
                  out.command.yaw_rate, float(GUARD_STATES.index(out.guard_state))]
        self.diag_pub.publish(convert.diagnostics_message(values, stamp, self.usv_id))
        self._ticks += 1
        if self._ticks % self.marker_every:
            return
        p, centre = self.params, (me.x, me.y)
        # DELETEALL first: the EAW series of an obstacle that shrank or left the FOV goes too.
        markers = [convert.delete_all_marker(stamp),
                   convert.circle_marker(f'usv_{self.usv_id}/fov', 0, centre, p.fov_radius_m,
                                         stamp, display.FOV_COLOR),
                   convert.circle_marker(f'usv_{self.usv_id}/repel', 1, centre,
                                         p.repel_radius_m, stamp, display.REPEL_COLOR)]
        for k, term in enumerate(out.obstacles):
            markers += convert.points_markers(f'usv_{self.usv_id}/prediction', 10 + k,
                                              term.points, term.weights, stamp)
        self.marker_pub.publish(convert.marker_array(markers))

    def _watchdog(self) -> None:
        # Armed from the first answer on: before it the USV has had no command to stop.
        if self._last_input_wall is None or self._stopped or self._answer is None:
            return
        if time.monotonic() - self._last_input_wall > self.input_timeout_s:
            self._stopped = True
            self.get_logger().warning(
                f'no inputs for {self.input_timeout_s:.1f} s: publishing a zero command')
            self.cmd_pub.publish(convert.command_to_twist(Command(0.0, 0.0, STOP_STAMP_NS),
                                                          self.usv_id))


def main(args: Optional[List[str]] = None) -> int:
    """Run one guidance node until shutdown; exit 2 on bad parameters."""
    return run_node('guidance_node', GuidanceNode, args, errors=(MapError,))


if __name__ == '__main__':
    sys.exit(main())
