"""
``sim_node``: the simulator on the ROS graph; it owns time.

It loads a scenario, plans its path with the layer-1 core (the same call the batch runner
makes) and drives :class:`usv_sim.sim.world.World`. Per tick it publishes ``/clock``,
``/usv_<i>/odom`` (nav_msgs/Odometry, frame ``map``, child ``usv_<i>/base_link``),
``/usv_<i>/pose`` (PoseStamped, for Foxglove), ``/usv_<i>/trail`` (every
:data:`TRAIL_EVERY_TICKS` ticks, the whole track so far as one LINE_STRIP that replaces itself,
so the latest message alone draws it), ``/usv_<i>/detections`` (PointCloud2 of the obstacles
inside that USV's FOV, with ids and stamps), ``/usv_<i>/safety`` (JointState of
:data:`usv_msgs_py.ros.convert.SAFETY_NAMES`: true distance to the nearest obstacle and team
mate, and the collision distance, for a plot that means something over the whole run),
``/obstacles/odom`` (ground truth, one Odometry per obstacle, child ``obstacle_<k>``),
with navigation noise (scenario key ``navigation``) ``/usv_<i>/ground_truth`` (the true state,
child ``usv_<i>/ground_truth``: ``odom`` then carries what the USV's navigation reports, as a
vessel's odometry does; pose, trail and safety stay the truth) and ``/usv_<i>/nav_error``
(JointState of :data:`usv_msgs_py.ros.convert.NAV_ERROR_NAMES`: the estimate less the truth,
for the sea layout's plot),
``/obstacles/markers`` and, after stepping, ``/usv_<i>/cmd_applied`` (the command it actually
applied, failsafe included). It subscribes ``/usv_<i>/cmd_vel`` (TwistStamped).

Stamps are ns since the epoch: tick k is ``start_time`` + k dt (parameter ``start_time``, an
ISO 8601 date-time; empty: the scenario's, by default 2025-01-01T12:00:00Z), so a viewer's time
bar shows a real date; ``sim/status`` carries it and the recorder writes it into the bag's
metadata.

Lockstep (default): tick k + 1 is computed only once the command stamped t_k has come from every
live guidance node. A node silent for ``command_timeout_s`` of wall time (the first tick allows
``startup_timeout_s``) is marked dead, warned about once, and gets the failsafe command (speed 0,
yaw rate 0: stop and hold course) until it answers again, when it rejoins; with ``on_missing_node:
pause`` the run waits for it instead (a warning every
:data:`usv_sim.sim.supervisor.PAUSE_WARN_EVERY_S`) and goes on as if it had answered at once. While
a lockstep tick waits, its inputs (odometry, detections) are published again every
``resend_period_s`` of wall time: a guidance node that never got them (its reader matched the
simulator's writer after they were sent, as happens across hosts and on lossy links, or it
restarted) answers then, and one that had answered sends its answer again (its first answer may be
what was lost); stamps make both idempotent, so a re-send never changes the run. The count is in
``sim/status`` (``resends``). Paced mode (``lockstep: false``) steps every dt /
``real_time_factor`` of wall time with the latest commands. ``max_real_time_factor`` (0: none)
caps lockstep: a tick comes at least dt / it of wall time after the one before (a live viewer
can follow; the fault tests bound how many ticks a restart takes), and the run is unchanged.
Before tick 0 it waits until every guidance node (and, with ``wait_for_recorder``, the
recorder) is subscribed, so nothing of the run is missed. It logs a progress line every
:data:`usv_sim.sim.supervisor.PROGRESS_EVERY_TICKS` ticks.
When the scenario ends (leader at goal, or duration) it publishes ``sim/status`` (std_msgs/String,
JSON, latched) with state ``done``, the tick count, per USV the newest tick its commands
answered (``answered_ns``), and how many messages it published on each topic (``sent``): the
recorder closes the bag only once it holds them all. (Every status also names the child frames
of a tick's odometry, ``odometry_frames``: the recorder writes a tick's /tf once it has them.)
Then it stays until every reader has acknowledged every sample (a reliable writer repairs what
a reader lost only while it lives), or, after
:data:`usv_sim.sim.supervisor.LINGER_S`, no recorder is on the graph, at most
:data:`usv_sim.sim.supervisor.RECORDER_WAIT_S`, and exits 0.

Every decision above is :class:`usv_sim.sim.supervisor.Supervisor`'s (ROS-free, unit-tested);
this node declares the parameters, converts and publishes (:class:`TickPublisher`).
"""

from dataclasses import replace
import json
import sys
import time
from typing import Dict, List, Optional

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from usv_guidance.metrics import nearest_distances
from usv_msgs_py import display, names
from usv_msgs_py.domain import Command
from usv_msgs_py.ros import convert, qos
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare, ParameterError
from usv_planner.map_io import MapError
from usv_planner.planner import PlanningError
from usv_sim.sim.lockstep import Lockstep, ON_MISSING
from usv_sim.sim.runner import check_scenario
from usv_sim.sim.scenario import (apply_params, load_params_file, load_scenario,
                                  parse_start_time, Scenario, ScenarioError)
from usv_sim.sim.supervisor import graph_ready, may_leave, RECORDER_NODE, Supervisor
from usv_sim.sim.world import Observation, World
from visualization_msgs.msg import MarkerArray

_WALL = Clock(clock_type=ClockType.STEADY_TIME)
_NO_WAIT = Duration(seconds=0)
TRAIL_EVERY_TICKS = 10
"""A trail point every this many ticks (the trail message is sent as often)."""


class _Counted:
    """A publisher that counts what it publishes into ``counts`` (by its absolute topic)."""

    def __init__(self, publisher, counts: Dict[str, int]) -> None:
        self.publisher, self.counts = publisher, counts
        counts.setdefault(publisher.topic_name, 0)

    def publish(self, msg) -> None:
        self.publisher.publish(msg)
        self.counts[self.publisher.topic_name] += 1


class TickPublisher:
    """Every per-tick topic of the simulator, and how an observation becomes its messages."""

    def __init__(self, node: Node, scenario: Scenario) -> None:
        """Create the publishers of ``scenario``'s team on ``node``."""
        self.ids, self.scenario = list(scenario.usv_ids), scenario
        self.sent: Dict[str, int] = {}
        """Messages published so far, by absolute topic (the recorder's count to reach)."""

        def pub(kind, topic, profile):
            return _Counted(node.create_publisher(kind, topic, profile), self.sent)
        self.clock = pub(ClockMsg, names.TOPIC_CLOCK, qos.CLOCK)
        self.status = node.create_publisher(String, names.TOPIC_SIM_STATUS, qos.LATCHED)
        self.obstacles = pub(Odometry, names.TOPIC_OBSTACLES, qos.TICK)
        self.obstacle_markers = pub(MarkerArray, names.TOPIC_OBSTACLE_MARKERS, qos.TICK)
        self.trail: Dict[int, List[tuple]] = {i: [] for i in self.ids}

        def per_usv(kind, topic):
            return {i: pub(kind, names.usv_topic(i, topic), qos.TICK) for i in self.ids}
        self.odom = per_usv(Odometry, names.TOPIC_ODOM)
        self.pose = per_usv(PoseStamped, names.TOPIC_POSE)
        self.detections = per_usv(PointCloud2, names.TOPIC_DETECTIONS)
        self.applied = per_usv(TwistStamped, names.TOPIC_CMD_APPLIED)
        self.trails = per_usv(MarkerArray, names.TOPIC_TRAIL)
        self.safety = per_usv(JointState, names.TOPIC_SAFETY)
        self.truth = (per_usv(Odometry, names.TOPIC_GROUND_TRUTH)
                      if scenario.navigation.enabled else {})
        self.nav_error = (per_usv(JointState, names.TOPIC_NAV_ERROR)
                          if scenario.navigation.enabled else {})

    def odometry_frames(self, obstacle_ids: List[int]) -> List[str]:
        """Return the child frame of every odometry a tick publishes (a tick's /tf frames)."""
        return ([names.base_link_frame(i) for i in self.ids]
                + [names.ground_truth_frame(i) for i in self.truth]
                + [names.obstacle_frame(k) for k in obstacle_ids])

    def applied_commands(self, applied: Dict[int, Command]) -> None:
        """Publish the commands about to be applied (failsafe included)."""
        for i in self.ids:
            self.applied[i].publish(convert.command_to_twist(applied[i], i))

    def inputs(self, obs: Observation) -> None:
        """Publish what the guidance nodes take: every USV's odometry and its detections."""
        states = obs.estimates if obs.estimates is not None else obs.truth
        for i in self.ids:
            # What its navigation reports: its subscribers read back exactly obs.team.
            self.odom[i].publish(convert.state_to_odometry(states[i], i))
            self.detections[i].publish(convert.detections_to_cloud(obs.detections[i],
                                                                   obs.stamp_ns))
            if self.truth:
                msg = convert.state_to_odometry(obs.truth[i], i)
                msg.child_frame_id = names.ground_truth_frame(i)
                self.truth[i].publish(msg)
                self.nav_error[i].publish(convert.nav_error_message(states[i], obs.truth[i], i))

    def tick(self, obs: Observation, tick: int, last: bool) -> None:
        """Publish a tick: clock, inputs, poses, safety, trails (now and then), obstacles."""
        stamp = obs.stamp_ns
        self.clock.publish(ClockMsg(clock=convert.ns_to_time(stamp)))
        self.inputs(obs)
        for i in self.ids:
            self.pose[i].publish(convert.state_to_pose_stamped(obs.truth[i]))
        positions = [(obs.truth[i].x, obs.truth[i].y) for i in self.ids]
        d_obstacle, d_team = nearest_distances(positions, [(s.x, s.y) for _, s in obs.obstacles])
        limit = self.scenario.guidance.collision_distance_m
        for k, i in enumerate(self.ids):
            self.safety[i].publish(convert.safety_message((d_obstacle[k], d_team[k], limit),
                                                          stamp, i))
        if tick % TRAIL_EVERY_TICKS == 0 or last:
            for k, i in enumerate(self.ids):
                self.trail[i].append((obs.truth[i].x, obs.truth[i].y))
                marker = convert.trail_marker(i, self.trail[i], stamp, display.trail_color(k))
                self.trails[i].publish(convert.marker_array([marker]))
        markers = []
        for oid, state in obs.obstacles:
            msg = convert.state_to_odometry(state, 0)
            msg.child_frame_id = names.obstacle_frame(oid)
            self.obstacles.publish(msg)
            markers.append(convert.obstacle_marker(oid, state, stamp))
        self.obstacle_markers.publish(convert.marker_array(markers))


class SimNode(Node):
    """Thin adapter around one :class:`Supervisor` and its :class:`World`; see the docstring."""

    def __init__(self) -> None:
        """Declare parameters, load the scenario; raise on bad input (main exits 2)."""
        super().__init__('sim_node')
        scenario = declare(self, 'scenario', 's1_n3', 'shipped scenario name or YAML file')
        self.method = declare(self, 'method', '', 'method of the run (for the record only)')
        self.trial = declare(self, 'trial', 0, 'trial (0 = nominal; >= 1 draws from lambda)',
                             0, 100000)
        seed = declare(self, 'seed', -1, "batch seed S (-1: the scenario's)", -1, 2 ** 31 - 1)
        self.family = bool(declare(self, 'family', False,
                                   'trials >= 1 draw from the erratic family'))
        lockstep = declare(self, 'lockstep', True, 'wait for every command each tick')
        rtf = declare(self, 'real_time_factor', 1.0, 'paced mode: sim s per wall s', 0.001,
                      1000.0)
        max_rtf = declare(self, 'max_real_time_factor', 0.0,
                          'lockstep: at most this many sim s per wall s (0: as fast as the '
                          'nodes answer)', 0.0, 1e6)
        command_timeout_s = declare(self, 'command_timeout_s', 1.0,
                                    'wall time before a silent node is failsafed [s]', 0.001,
                                    3600.0)
        startup_timeout_s = declare(self, 'startup_timeout_s', 60.0,
                                    'wall time to wait for the graph and tick 0 [s]', 0.0,
                                    3600.0)
        self.wait_for_recorder = declare(self, 'wait_for_recorder', False,
                                         'wait until a recorder subscribes to every topic')
        resend_period_s = declare(self, 'resend_period_s', 0.5,
                                  "lockstep: publish a waiting tick's inputs again every this "
                                  'many wall seconds [s]', 0.01, 3600.0)
        on_missing = declare(self, 'on_missing_node', 'failsafe',
                             'lockstep, a node silent for command_timeout_s: failsafe its USV '
                             'and go on, or pause the run until it answers')
        if on_missing not in ON_MISSING:
            raise ParameterError(f"parameter 'on_missing_node': must be one of "
                                 f"{', '.join(ON_MISSING)}, got {on_missing!r}")
        start_time = declare(self, 'start_time', '',
                             "date of tick 0, ISO 8601 (empty: the scenario's start_time)")
        params_file = declare(self, 'params_file', '',
                              'parameter file applied over the guidance parameters (usv-tune '
                              "writes one; empty: the scenario's own)")
        self.scenario = load_scenario(scenario)
        if params_file:
            self.scenario = apply_params(self.scenario, load_params_file(params_file))
        if start_time:
            self.scenario = replace(self.scenario, start_ns=parse_start_time(start_time))
        world = World(self.scenario, check_scenario(self.scenario), self.trial,
                      None if seed < 0 else seed, self.family)
        self.ids = list(self.scenario.usv_ids)
        period = self.scenario.dt_s / max_rtf if max_rtf > 0.0 else 0.0
        steps = Lockstep(self.ids, command_timeout_s,
                         max(startup_timeout_s, command_timeout_s), on_missing, period)
        self.run = Supervisor(world, steps, lockstep, startup_timeout_s, resend_period_s,
                              time.monotonic())
        self.out = TickPublisher(self, self.scenario)
        for i in self.ids:
            self.create_subscription(TwistStamped, names.usv_topic(i, names.TOPIC_CMD_VEL),
                                     lambda msg, i=i: self._on_cmd_vel(i, msg), qos.LOCKSTEP)
        self._last_obs: Optional[Observation] = None
        self.finished, self._done_wall = False, 0.0
        # The watchdog also steps a tick its cap held (max_real_time_factor): often enough.
        self.create_timer(min(0.02, period / 2) if period else 0.02, self._watchdog,
                          clock=_WALL)
        if not lockstep:
            self.create_timer(self.scenario.dt_s / rtf, self._paced_step, clock=_WALL)
        self._publish_status()

    def _log(self) -> None:
        # One call site per severity: rclpy refuses a site whose severity changes.
        for level, text in self.run.logs:
            if level == 'warning':
                self.get_logger().warning(text)
            else:
                self.get_logger().info(text)
        self.run.logs.clear()

    def _on_cmd_vel(self, usv_id: int, msg: TwistStamped) -> None:
        cmd = convert.twist_to_command(msg)
        if not cmd.is_finite():
            self.get_logger().warning(f'non-finite command from usv_{usv_id} dropped',
                                      throttle_duration_sec=5.0)
            return
        applied = self.run.offer(usv_id, cmd, time.monotonic())
        self._log()
        if applied is not None:
            self._step_world(applied)

    def _subscribers(self, topic: str, node_name: str) -> int:
        return sum(1 for s in self.get_subscriptions_info_by_topic(topic)
                   if s.node_name == node_name)

    def _watchdog(self) -> None:
        now = time.monotonic()
        if self.run.state == 'startup':
            ready = self.run.start(now, lambda: graph_ready(
                self.ids, self.count_publishers, self._subscribers, self.wait_for_recorder))
            self._log()
            if ready:
                self._publish_tick(self.run.world.observe())
            return
        resend, applied = self.run.watchdog(now)
        self._log()
        if resend:
            self.out.inputs(self._last_obs)
        if applied is not None:
            self._step_world(applied)

    def _paced_step(self) -> None:
        applied = self.run.paced(time.monotonic())
        if applied is not None:
            self._step_world(applied)

    def _step_world(self, applied: Dict[int, Command]) -> None:
        self.out.applied_commands(applied)
        self._publish_tick(self.run.step(applied))

    def _publish_tick(self, obs: Observation) -> None:
        self._last_obs = obs
        world = self.run.world
        self.out.tick(obs, world.tick, world.done)
        self.run.published(obs, time.monotonic())
        self._log()
        if self.run.state == 'done':
            self._publish_status()
            self.finished, self._done_wall = True, time.monotonic()

    def _acked(self) -> bool:
        """Return whether every reader has acknowledged every sample of the node's writers."""
        return all(p.wait_for_all_acked(_NO_WAIT) for p in self.publishers)

    def may_exit(self) -> bool:
        """Return whether the run is over and its last samples reached the readers."""
        if not self.finished:
            return False
        ok, warning = may_leave(time.monotonic() - self._done_wall, self._acked,
                                lambda: self._subscribers(names.TOPIC_CLOCK, RECORDER_NODE) > 0)
        if warning:
            self.get_logger().warning(warning)
        return ok

    def _publish_status(self) -> None:
        doc = self.run.status(self.scenario, self.method, self.trial, self.family)
        doc['sent'] = dict(self.out.sent)
        doc['odometry_frames'] = self.out.odometry_frames(doc['obstacle_ids'])
        self.out.status.publish(String(data=json.dumps(doc)))


def main(args: Optional[List[str]] = None) -> int:
    """Run the simulator until the scenario ends; exit 2 on bad input, 130 if interrupted."""
    return run_node('sim_node', SimNode, args, errors=(ScenarioError, MapError, PlanningError),
                    done=lambda node: node.may_exit(),
                    interrupted=lambda node: 0 if node is not None and node.finished else 130)


if __name__ == '__main__':
    sys.exit(main())
