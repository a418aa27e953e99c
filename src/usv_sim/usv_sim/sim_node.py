"""
``sim_node``: the simulator on the ROS graph; it owns time.

It loads a scenario, plans its path with the layer-1 core (the same call the batch runner
makes) and drives :class:`usv_sim.world.World`. Per tick it publishes ``/clock``,
``/usv_<i>/odom`` (nav_msgs/Odometry, frame ``map``, child ``usv_<i>/base_link``),
``/usv_<i>/pose`` (PoseStamped, for Foxglove), ``/usv_<i>/trail`` (every
:data:`TRAIL_EVERY_TICKS` ticks, the whole track so far as one LINE_STRIP that replaces itself,
so the latest message alone draws it), ``/usv_<i>/detections`` (PointCloud2 of the obstacles
inside that USV's FOV, with ids and stamps), ``/usv_<i>/safety`` (JointState of
:data:`usv_msgs_py.ros.convert.SAFETY_NAMES`: true distance to the nearest obstacle and team
mate, and the collision distance, for a plot that means something over the whole run),
``/obstacles/odom`` (ground truth, one Odometry per obstacle, child ``obstacle_<k>``),
``/obstacles/markers`` and, after stepping, ``/usv_<i>/cmd_applied`` (the command it actually
applied, failsafe included). It subscribes ``/usv_<i>/cmd_vel`` (TwistStamped).

Stamps are ns since the epoch: tick k is ``start_time`` + k dt (parameter ``start_time``, an
ISO 8601 date-time; empty: the scenario's, by default 2025-01-01T12:00:00Z), so a viewer's time
bar shows a real date; ``sim/status`` carries it and the recorder writes it into the bag's
metadata.

Lockstep (default): tick k + 1 is computed only once the command stamped t_k has come from
every live guidance node. A node silent for ``command_timeout_s`` of wall time (the first tick
allows ``startup_timeout_s``) is marked dead, warned about once, and gets the failsafe command
(speed 0, yaw rate 0: stop and hold course) until it answers again, when it rejoins; with
``on_missing_node: pause`` the run waits for it instead (a warning every
:data:`PAUSE_WARN_EVERY_S`) and goes on as if it had answered at once. While a lockstep tick
waits, its inputs (odometry, detections) are published again every ``resend_period_s`` of wall
time: a guidance node that never got them (its reader matched the simulator's writer after they
were sent, as happens across hosts and on lossy links, or it restarted) answers then, and one
that had answered sends its answer again (its first answer may be what was lost); stamps make
both idempotent, so a re-send never changes the run. The count is in ``sim/status``
(``resends``). Paced mode
(``lockstep: false``) steps every dt / ``real_time_factor`` of wall time with the latest
commands. Before tick 0 it waits until every guidance node (and, with ``wait_for_recorder``,
the recorder) is subscribed, so nothing of the run is missed. It logs a progress line every
:data:`PROGRESS_EVERY_TICKS` ticks. When the scenario ends (leader at goal, or duration) it
publishes ``sim/status`` (std_msgs/String, JSON, latched) with state
``done``, the tick count and, per USV, the newest tick its commands answered (``answered_ns``:
the recorder closes the bag only once it holds them), and exits 0.
"""

from dataclasses import replace
import json
import sys
import time
from typing import Dict, List, Optional

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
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
from usv_sim.lockstep import Lockstep, ON_MISSING
from usv_sim.runner import check_scenario
from usv_sim.scenario import (apply_params, format_start_time, load_params_file, load_scenario,
                              parse_start_time, ScenarioError)
from usv_sim.world import Observation, World
from visualization_msgs.msg import MarkerArray

_WALL = Clock(clock_type=ClockType.STEADY_TIME)
TRAIL_EVERY_TICKS = 10
"""A trail point every this many ticks (the trail message is sent as often)."""
GUIDANCE_NODE = 'guidance_node'
RECORDER_NODE = 'recorder_node'
"""Node names the start of a run waits for (every USV's guidance; the recorder if asked)."""
PAUSE_WARN_EVERY_S = 5.0
"""Pause mode: the warning every this many wall seconds."""
PROGRESS_EVERY_TICKS = 100
"""A progress line in the log every this many ticks (10 s of sim time at dt = 0.1 s)."""


class SimNode(Node):
    """Thin adapter around one :class:`World`; see the module docstring."""

    def __init__(self) -> None:
        """Declare parameters, load the scenario; raise on bad input (main exits 2)."""
        super().__init__('sim_node')
        scenario = declare(self, 'scenario', 's1_n3', 'shipped scenario name or YAML file')
        self.method = declare(self, 'method', '', 'method of the run (for the record only)')
        trial = declare(self, 'trial', 0, 'trial (0 = nominal; >= 1 draws from lambda)', 0,
                        100000)
        seed = declare(self, 'seed', -1, "batch seed S (-1: the scenario's)", -1, 2 ** 31 - 1)
        family = declare(self, 'family', False, 'trials >= 1 draw from the erratic family')
        self.lockstep = declare(self, 'lockstep', True, 'wait for every command each tick')
        self.rtf = declare(self, 'real_time_factor', 1.0, 'paced mode: sim s per wall s',
                           0.001, 1000.0)
        self.command_timeout_s = declare(self, 'command_timeout_s', 1.0,
                                         'wall time before a silent node is failsafed [s]',
                                         0.001, 3600.0)
        self.startup_timeout_s = declare(self, 'startup_timeout_s', 60.0,
                                         'wall time to wait for the graph and tick 0 [s]',
                                         0.0, 3600.0)
        self.wait_for_recorder = declare(self, 'wait_for_recorder', False,
                                         'wait until a recorder subscribes to every topic')
        self.resend_period_s = declare(self, 'resend_period_s', 0.5,
                                       "lockstep: publish a waiting tick's inputs again every "
                                       'this many wall seconds [s]', 0.01, 3600.0)
        self.on_missing = declare(self, 'on_missing_node', 'failsafe',
                                  'lockstep, a node silent for command_timeout_s: failsafe its '
                                  'USV and go on, or pause the run until it answers')
        if self.on_missing not in ON_MISSING:
            raise ParameterError(f"parameter 'on_missing_node': must be one of "
                                 f"{', '.join(ON_MISSING)}, got {self.on_missing!r}")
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
        self.path = check_scenario(self.scenario)
        self.world = World(self.scenario, self.path, trial, None if seed < 0 else seed, family)
        self.world_trial = trial
        self.family = bool(family)
        self.ids = list(self.scenario.usv_ids)

        self.clock_pub = self.create_publisher(ClockMsg, names.TOPIC_CLOCK, qos.CLOCK)
        self.status_pub = self.create_publisher(String, names.TOPIC_SIM_STATUS, qos.LATCHED)
        self.obstacle_pub = self.create_publisher(Odometry, names.TOPIC_OBSTACLES, qos.TICK)
        self.obstacle_marker_pub = self.create_publisher(MarkerArray,
                                                         names.TOPIC_OBSTACLE_MARKERS,
                                                         qos.TICK)
        self.odom_pub, self.pose_pub, self.det_pub, self.applied_pub = {}, {}, {}, {}
        self.trail_pub: Dict[int, object] = {}
        self.safety_pub: Dict[int, object] = {}
        self._trail: Dict[int, List[tuple]] = {i: [] for i in self.ids}
        for i in self.ids:
            self.odom_pub[i] = self.create_publisher(
                Odometry, names.usv_topic(i, names.TOPIC_ODOM), qos.TICK)
            self.pose_pub[i] = self.create_publisher(
                PoseStamped, names.usv_topic(i, names.TOPIC_POSE), qos.TICK)
            self.det_pub[i] = self.create_publisher(
                PointCloud2, names.usv_topic(i, names.TOPIC_DETECTIONS), qos.TICK)
            self.applied_pub[i] = self.create_publisher(
                TwistStamped, names.usv_topic(i, names.TOPIC_CMD_APPLIED), qos.TICK)
            self.trail_pub[i] = self.create_publisher(
                MarkerArray, names.usv_topic(i, names.TOPIC_TRAIL), qos.TICK)
            self.safety_pub[i] = self.create_publisher(
                JointState, names.usv_topic(i, names.TOPIC_SAFETY), qos.TICK)
            self.create_subscription(TwistStamped, names.usv_topic(i, names.TOPIC_CMD_VEL),
                                     lambda msg, i=i: self._on_cmd_vel(i, msg), qos.LOCKSTEP)

        self.steps = Lockstep(self.ids, self.command_timeout_s,
                              max(self.startup_timeout_s, self.command_timeout_s),
                              self.on_missing)
        self._last_obs: Optional[Observation] = None
        self._pause_since: Optional[float] = None
        self._resent_this_tick = 0
        self.resends = 0
        self._paused_warned = 0.0
        self._warned = set()
        self.state = 'startup'
        self._t_start = time.monotonic()
        self._t_tick = None
        self._t_first_tick = None
        self.loop_wall_s = 0.0
        self.finished = False
        self.create_timer(0.02, self._watchdog, clock=_WALL)
        if not self.lockstep:
            self.create_timer(self.scenario.dt_s / self.rtf, self._paced_step, clock=_WALL)
        self._publish_status()

    # -- callbacks store, then hand over to the step ----------------------------------------
    def _on_cmd_vel(self, usv_id: int, msg: TwistStamped) -> None:
        cmd = convert.twist_to_command(msg)
        if not cmd.is_finite():
            self.get_logger().warning(f'non-finite command from usv_{usv_id} dropped',
                                      throttle_duration_sec=5.0)
            return
        if self.steps.offer(usv_id, cmd, time.monotonic()):
            self.get_logger().info(f'usv_{usv_id} answers again: rejoined')
        self._try_advance()

    # -- the step -------------------------------------------------------------------------
    def _subscribers(self, topic: str, node_name: str) -> int:
        """Return how many nodes called ``node_name`` subscribe to ``topic`` (absolute)."""
        return sum(1 for s in self.get_subscriptions_info_by_topic(topic)
                   if s.node_name == node_name)

    def _graph_ready(self) -> bool:
        # Counted by node name: a live bridge (or any other listener) subscribing to the same
        # topics must not stand in for a guidance node or the recorder.
        for i in self.ids:
            if self.count_publishers(f'/usv_{i}/{names.TOPIC_CMD_VEL}') < 1:
                return False
            odom = '/' + names.usv_topic(i, names.TOPIC_ODOM)
            det = '/' + names.usv_topic(i, names.TOPIC_DETECTIONS)
            if (self._subscribers(odom, GUIDANCE_NODE) < len(self.ids)
                    or self._subscribers(det, GUIDANCE_NODE) < 1):
                return False
            if self.wait_for_recorder and any(
                    self._subscribers('/' + names.usv_topic(i, t), RECORDER_NODE) < 1
                    for t in (names.TOPIC_ODOM, names.TOPIC_DETECTIONS, names.TOPIC_DIAGNOSTICS,
                              names.TOPIC_CMD_VEL, names.TOPIC_CMD_APPLIED, names.TOPIC_SAFETY)):
                return False
        return (not self.wait_for_recorder
                or self._subscribers(names.TOPIC_CLOCK, RECORDER_NODE) >= 1)

    def _watchdog(self) -> None:
        now = time.monotonic()
        if self.state == 'startup':
            if self._graph_ready() or now - self._t_start > self.startup_timeout_s:
                if not self._graph_ready():
                    self.get_logger().warning('graph incomplete after startup_timeout_s: '
                                              'starting anyway')
                self.state = 'running'
                self.get_logger().info(f'graph complete: run started at tick 0 '
                                       f'({len(self.ids)} USVs, lockstep {self.lockstep})')
                self._publish_tick(self.world.observe())
            return
        if self.state != 'running' or not self.lockstep:
            return
        self._resend(now)
        silent = self.steps.silence(now)
        if self.on_missing == 'pause':
            self._pause(silent, now)
            self._try_advance()
            return
        for i in silent:
            if i not in self._warned:
                self.get_logger().warning(
                    f'usv_{i} silent for {self.steps.timeout_s():.2f} s at tick '
                    f'{self.world.tick}: failsafe command (stop, hold course) until it answers')
                self._warned.add(i)
        self._try_advance()

    def _resend(self, now: float) -> None:
        """Publish the waiting tick's inputs again every resend_period_s (module docstring)."""
        if self._last_obs is None or self.steps.ready():
            return
        if self.steps.waited_s(now) >= (self._resent_this_tick + 1) * self.resend_period_s:
            self._resent_this_tick += 1
            self.resends += 1
            self._publish_inputs(self._last_obs)

    def _pause(self, silent: List[int], now: float) -> None:
        """Pause mode: warn every PAUSE_WARN_EVERY_S."""
        if not silent:
            if self._pause_since is not None:
                self.get_logger().info(f'every node answered: run resumed after '
                                       f'{now - self._pause_since:.1f} s of pause')
                self._pause_since = None
            return
        waited = self.steps.waited_s(now)
        if self._pause_since is None:
            self._pause_since, self._paused_warned = now - waited, -PAUSE_WARN_EVERY_S
        if waited - self._paused_warned < PAUSE_WARN_EVERY_S:
            return
        self._paused_warned = waited
        who = ', '.join(f'usv_{i}' for i in silent)
        self.get_logger().warning(
            f'paused at tick {self.world.tick} (t = {self.world.time_s:.1f} s): waiting '
            f'{waited:.1f} s for {who} (on_missing_node: pause); inputs sent again every '
            f'{self.resend_period_s:g} s')

    def _try_advance(self) -> None:
        if self.state != 'running' or not self.lockstep:
            return
        if self.steps.ready():
            self._step_world(self.steps.take())

    def _paced_step(self) -> None:
        if self.state != 'running':
            return
        self._step_world(self.steps.take_paced(time.monotonic()))

    def _step_world(self, applied: Dict[int, Command]) -> None:
        for i in self.ids:
            self.applied_pub[i].publish(convert.command_to_twist(applied[i], i))
        self.world.step(applied)
        self._publish_tick(self.world.observe())

    def _publish_inputs(self, obs: Observation) -> None:
        """Publish what the guidance nodes take: every USV's odometry and its detections."""
        for i in self.ids:
            # The true state: its subscribers read back exactly obs.team (the wire yaw).
            self.odom_pub[i].publish(convert.state_to_odometry(obs.truth[i], i))
            self.det_pub[i].publish(convert.detections_to_cloud(obs.detections[i],
                                                                obs.stamp_ns))

    def _publish_tick(self, obs: Observation) -> None:
        stamp = obs.stamp_ns
        self._last_obs = obs
        self.clock_pub.publish(ClockMsg(clock=convert.ns_to_time(stamp)))
        self._publish_inputs(obs)
        for i in self.ids:
            self.pose_pub[i].publish(convert.state_to_pose_stamped(obs.truth[i]))
        self._publish_safety(obs)
        if self.world.tick % TRAIL_EVERY_TICKS == 0 or self.world.done:
            self._publish_trails(obs)
        markers = []
        for oid, state in obs.obstacles:
            msg = convert.state_to_odometry(state, 0)
            msg.child_frame_id = names.obstacle_frame(oid)
            self.obstacle_pub.publish(msg)
            markers.append(convert.obstacle_marker(oid, state, stamp))
        self.obstacle_marker_pub.publish(convert.marker_array(markers))
        self._t_tick = time.monotonic()
        self._resent_this_tick = 0
        self.steps.start_tick(self.world.tick, stamp, self._t_tick)
        if self.world.tick == 0:
            self._t_first_tick = self._t_tick
        elif self.world.tick % PROGRESS_EVERY_TICKS == 0:
            self.get_logger().info(
                f'tick {self.world.tick} (t = {self.world.time_s:.1f} s) after '
                f'{self._t_tick - self._t_first_tick:.2f} s of wall time')
        if self.world.done:
            self.state = 'done'
            self.loop_wall_s = self._t_tick - self._t_first_tick
            self._publish_status()
            rtf = self.world.time_s / self.loop_wall_s if self.loop_wall_s > 0 else 0.0
            self.get_logger().info(
                f'run over at t = {self.world.time_s:.1f} s ({self.world.tick + 1} ticks, '
                f'goal {"reached" if self.world.goal_reached else "not reached"}) after '
                f'{self.loop_wall_s:.2f} s of wall time (real-time factor {rtf:.2f}); '
                f'failsafe ticks: {self.steps.failsafe_ticks}; inputs sent again '
                f'{self.resends} times')
            self.finished = True

    def _publish_trails(self, obs: Observation) -> None:
        for k, i in enumerate(self.ids):
            track = self._trail[i]
            track.append((obs.truth[i].x, obs.truth[i].y))
            marker = convert.trail_marker(i, track, obs.stamp_ns, display.trail_color(k))
            self.trail_pub[i].publish(convert.marker_array([marker]))

    def _publish_safety(self, obs: Observation) -> None:
        positions = [(obs.truth[i].x, obs.truth[i].y) for i in self.ids]
        obstacles = [(s.x, s.y) for _, s in obs.obstacles]
        d_obstacle, d_team = nearest_distances(positions, obstacles)
        limit = self.scenario.guidance.collision_distance_m
        for k, i in enumerate(self.ids):
            self.safety_pub[i].publish(convert.safety_message(
                (d_obstacle[k], d_team[k], limit), obs.stamp_ns, i))

    def _publish_status(self) -> None:
        self.status_pub.publish(String(data=json.dumps({
            'state': self.state, 'scenario': self.scenario.name, 'method': self.method,
            'ticks': self.world.tick + 1, 'stamp_ns': self.world.stamp_ns,
            'start_ns': self.world.start_ns,
            'start_time': format_start_time(self.world.start_ns), 'dt_s': self.scenario.dt_s,
            'goal_reached': self.world.goal_reached, 'usv_ids': self.ids,
            'obstacle_ids': [o.obstacle_id for o in self.world.obstacles],
            'trial': self.world_trial, 'seed': self.world.seed, 'family': self.family,
            'collision_distance_m': self.scenario.guidance.collision_distance_m,
            'loop_wall_s': self.loop_wall_s, 'lockstep': self.lockstep,
            'on_missing_node': self.on_missing,
            'failsafe_ticks': {str(k): v for k, v in self.steps.failsafe_ticks.items()},
            'held_ticks': {str(k): v for k, v in self.steps.held_ticks.items()},
            'answered_ns': {str(k): v for k, v in self.steps.answered_ns.items()},
            'resends': self.resends})))


def main(args: Optional[List[str]] = None) -> int:
    """Run the simulator until the scenario ends; exit 2 on bad input, 130 if interrupted."""
    # The linger lets the last messages and the status reach the recorder.
    return run_node('sim_node', SimNode, args, errors=(ScenarioError, MapError, PlanningError),
                    done=lambda node: node.finished, linger_s=0.5,
                    interrupted=lambda node: 0 if node is not None and node.finished else 130)


if __name__ == '__main__':
    sys.exit(main())
