"""
What the simulator node decides (ROS-free): graph readiness, start, resend, pause, status.

``sim_node`` converts and publishes; this module holds the run's state machine (``startup`` ->
``running`` -> ``done``) and every rule of the node's module docstring that is not a message:
when the graph is complete enough to start, when a waiting lockstep tick's inputs are sent
again (every ``resend_period_s`` of wall time it has waited), what pause mode warns and when
(every :data:`PAUSE_WARN_EVERY_S`), the progress line every :data:`PROGRESS_EVERY_TICKS` ticks,
the run-over line and the ``sim/status`` document. What the node should log comes back as
(level, text) pairs in :attr:`Supervisor.logs`, which the node drains after every call. All
times are wall-clock seconds from one monotonic clock, passed in: the rules are unit-tested
with plain numbers.
"""

from typing import Callable, Dict, List, Optional, Sequence, Tuple

from usv_msgs_py import names
from usv_msgs_py.domain import Command
from usv_sim.sim.lockstep import Lockstep
from usv_sim.sim.scenario import format_start_time, Scenario
from usv_sim.sim.world import Observation, World

PAUSE_WARN_EVERY_S = 5.0
"""Pause mode: the warning every this many wall seconds."""
PROGRESS_EVERY_TICKS = 100
"""A progress line in the log every this many ticks (10 s of sim time at dt = 0.1 s)."""
GUIDANCE_NODE = 'guidance_node'
RECORDER_NODE = 'recorder_node'
"""Node names the start of a run waits for (every USV's guidance; the recorder if asked)."""
LINGER_S = 0.5
"""Wall time after the run's end the simulator stays for readers other than a recorder [s]."""
RECORDER_WAIT_S = 30.0
"""
Longest wall time after the run's end the simulator waits for a recorder on the graph [s].

A reliable writer repairs what its reader lost only while it lives: the simulator stays until
every reader acknowledged every sample it sent, or no recorder is on the graph, or this long
(a recorder stopped or killed; it is above the recorder's own wait for the run's last answers,
:data:`usv_sim.record.recording.DONE_WAIT_S`, plus the time to close a bag on a loaded machine).
"""
RECORDED_PER_USV = (names.TOPIC_ODOM, names.TOPIC_DETECTIONS, names.TOPIC_DIAGNOSTICS,
                    names.TOPIC_CMD_VEL, names.TOPIC_CMD_APPLIED, names.TOPIC_SAFETY)
"""Per-USV topics a recorder must subscribe before the run starts (``wait_for_recorder``)."""


def graph_ready(ids: Sequence[int], publishers: Callable[[str], int],
                subscribers: Callable[[str, str], int], wait_for_recorder: bool) -> bool:
    """
    Return whether every guidance node (and, if asked, the recorder) is on the graph.

    Each USV's ``cmd_vel`` has a publisher, every guidance node subscribes each team member's
    odometry and its own detections, and with ``wait_for_recorder`` a recorder subscribes every
    recorded per-USV topic and ``/clock``. Subscribers are counted by node name: a live bridge
    (or any other listener) on the same topics must not stand in for a guidance node or the
    recorder.

    :param publishers: absolute topic -> number of publishers.
    :param subscribers: (absolute topic, node name) -> number of that node's subscriptions.
    """
    for i in ids:
        if publishers('/' + names.usv_topic(i, names.TOPIC_CMD_VEL)) < 1:
            return False
        odom = '/' + names.usv_topic(i, names.TOPIC_ODOM)
        det = '/' + names.usv_topic(i, names.TOPIC_DETECTIONS)
        if subscribers(odom, GUIDANCE_NODE) < len(ids) or subscribers(det, GUIDANCE_NODE) < 1:
            return False
        if wait_for_recorder and any(
                subscribers('/' + names.usv_topic(i, t), RECORDER_NODE) < 1
                for t in RECORDED_PER_USV):
            return False
    return not wait_for_recorder or subscribers(names.TOPIC_CLOCK, RECORDER_NODE) >= 1


def may_leave(waited_s: float, acked: Callable[[], bool],
              recorder_on_graph: Callable[[], bool]) -> Tuple[bool, Optional[str]]:
    """
    Return whether the simulator may leave ``waited_s`` [s] after the run's end, and a warning.

    At once if ``acked()`` (every reader has every sample: nothing is left to repair), after
    :data:`LINGER_S` if no recorder is on the graph (a reader that died never acknowledges), and
    at the latest :data:`RECORDER_WAIT_S` after the end, with a warning. A fresh-clone CI run
    lost the last ticks of the demo's bag when the simulator left 0.5 s after the end, before
    its writers had repaired what the recorder's full socket had dropped.
    """
    if acked():
        return True, None
    if waited_s >= RECORDER_WAIT_S:
        return True, (f'a reader still lacks samples {RECORDER_WAIT_S:.0f} s after the run: '
                      'leaving (a recorder that fell behind may lack the last ticks of the run)')
    return waited_s >= LINGER_S and not recorder_on_graph(), None


class Supervisor:
    """
    One run's state on the graph: the world, its lockstep, resends, pause, progress, status.

    :ivar state: ``startup`` (waiting for the graph), ``running`` or ``done``.
    :ivar resends: how many times a waiting tick's inputs were published again.
    :ivar loop_wall_s: wall time from tick 0 to the last tick [s] (0 until done).
    :ivar logs: (level, text) for the node to log: ``info`` or ``warning``.
    """

    def __init__(self, world: World, steps: Lockstep, lockstep: bool, startup_timeout_s: float,
                 resend_period_s: float, now: float) -> None:
        """Wait for the graph from ``now`` [s]; ``lockstep`` False: paced mode."""
        self.world, self.steps, self.lockstep = world, steps, lockstep
        self.startup_timeout_s, self.resend_period_s = startup_timeout_s, resend_period_s
        self.state = 'startup'
        self.resends = 0
        self.loop_wall_s = 0.0
        self.logs: List[Tuple[str, str]] = []
        self._t_start = now
        self._t_first_tick: Optional[float] = None
        self._resent_this_tick = 0
        self._pause_since: Optional[float] = None
        self._paused_warned = 0.0
        self._warned: set = set()

    def start(self, now: float, ready: Callable[[], bool]) -> bool:
        """Return True once the run starts (publish tick 0): the graph ready, or timed out."""
        if self.state != 'startup':
            return False
        if not ready():
            if now - self._t_start <= self.startup_timeout_s:
                return False
            self.logs.append(('warning', 'graph incomplete after startup_timeout_s: starting '
                                         'anyway'))
        self.state = 'running'
        self.logs.append(('info', f'graph complete: run started at tick 0 '
                                  f'({len(self.steps.ids)} USVs, lockstep {self.lockstep})'))
        return True

    def offer(self, usv_id: int, cmd: Command, now: float) -> Optional[Dict[int, Command]]:
        """Take a finite command; return the tick's applied commands if it can now advance."""
        if self.steps.offer(usv_id, cmd, now):
            self.logs.append(('info', f'usv_{usv_id} answers again: rejoined'))
        return self.advance(now)

    def advance(self, now: Optional[float] = None) -> Optional[Dict[int, Command]]:
        """Lockstep: the commands once every live USV answered (and the tick is due), else None."""
        if self.state != 'running' or not self.lockstep or not self.steps.ready() or \
                not self.steps.due(now):
            return None
        return self.steps.take()

    def paced(self, now: float) -> Optional[Dict[int, Command]]:
        """Paced mode's timer: the latest commands (held or failsafe) while running."""
        return self.steps.take_paced(now) if self.state == 'running' else None

    def watchdog(self, now: float) -> Tuple[bool, Optional[Dict[int, Command]]]:
        """
        Run the lockstep watchdog: return (resend the inputs?, the commands to step with).

        Sends again every ``resend_period_s`` the tick has waited, warns once per USV newly
        failsafed (or, pausing, every :data:`PAUSE_WARN_EVERY_S`), then tries to advance.
        """
        if self.state != 'running' or not self.lockstep:
            return False, None
        resend = False
        if not self.steps.ready() and self.steps.waited_s(now) >= \
                (self._resent_this_tick + 1) * self.resend_period_s:
            self._resent_this_tick += 1
            self.resends += 1
            resend = True
        silent = self.steps.silence(now)
        if self.steps.on_missing == 'pause':
            self._pause(silent, now)
        else:
            for i in silent:
                if i not in self._warned:
                    self.logs.append(('warning', (
                        f'usv_{i} silent for {self.steps.timeout_s():.2f} s at tick '
                        f'{self.world.tick}: failsafe command (stop, hold course) until it '
                        'answers')))
                    self._warned.add(i)
        return resend, self.advance(now)

    def _pause(self, silent: List[int], now: float) -> None:
        if not silent:
            if self._pause_since is not None:
                self.logs.append(('info', f'every node answered: run resumed after '
                                          f'{now - self._pause_since:.1f} s of pause'))
                self._pause_since = None
            return
        waited = self.steps.waited_s(now)
        if self._pause_since is None:
            self._pause_since, self._paused_warned = now - waited, -PAUSE_WARN_EVERY_S
        if waited - self._paused_warned < PAUSE_WARN_EVERY_S:
            return
        self._paused_warned = waited
        who = ', '.join(f'usv_{i}' for i in silent)
        self.logs.append(('warning', (
            f'paused at tick {self.world.tick} (t = {self.world.time_s:.1f} s): waiting '
            f'{waited:.1f} s for {who} (on_missing_node: pause); inputs sent again every '
            f'{self.resend_period_s:g} s')))

    def step(self, applied: Dict[int, Command]) -> Observation:
        """Step the world with the applied commands; return what it observes."""
        self.world.step(applied)
        return self.world.observe()

    def published(self, obs: Observation, now: float) -> None:
        """Note that a tick's messages went out at ``now``: start its wait, log, maybe end."""
        tick = self.world.tick
        self._resent_this_tick = 0
        self.steps.start_tick(tick, obs.stamp_ns, now)
        if tick == 0:
            self._t_first_tick = now
        elif tick % PROGRESS_EVERY_TICKS == 0:
            self.logs.append(('info', f'tick {tick} (t = {self.world.time_s:.1f} s) after '
                                      f'{now - self._t_first_tick:.2f} s of wall time'))
        if not self.world.done:
            return
        self.state = 'done'
        self.loop_wall_s = now - self._t_first_tick
        rtf = self.world.time_s / self.loop_wall_s if self.loop_wall_s > 0 else 0.0
        self.logs.append(('info', (
            f'run over at t = {self.world.time_s:.1f} s ({tick + 1} ticks, goal '
            f'{"reached" if self.world.goal_reached else "not reached"}) after '
            f'{self.loop_wall_s:.2f} s of wall time (real-time factor {rtf:.2f}); failsafe '
            f'ticks: {self.steps.failsafe_ticks}; inputs sent again {self.resends} times')))

    def status(self, scenario: Scenario, method: str, trial: int, family: bool) -> dict:
        """Return the ``sim/status`` document (JSON-ready) of the run so far."""
        w, s = self.world, self.steps
        return {
            'state': self.state, 'scenario': scenario.name, 'method': method,
            'ticks': w.tick + 1, 'stamp_ns': w.stamp_ns, 'start_ns': w.start_ns,
            'start_time': format_start_time(w.start_ns), 'dt_s': scenario.dt_s,
            'goal_reached': w.goal_reached, 'usv_ids': list(scenario.usv_ids),
            'obstacle_ids': [o.obstacle_id for o in w.obstacles],
            'trial': trial, 'seed': w.seed, 'family': family,
            'collision_distance_m': scenario.guidance.collision_distance_m,
            'clearance_m': scenario.clearance_matrix(),
            'hull_radius_m': [u.hull_radius_m for u in scenario.usvs],
            'map_yaml': scenario.map_yaml,
            'loop_wall_s': self.loop_wall_s, 'lockstep': self.lockstep,
            'on_missing_node': s.on_missing,
            'failsafe_ticks': {str(k): v for k, v in s.failsafe_ticks.items()},
            'held_ticks': {str(k): v for k, v in s.held_ticks.items()},
            'answered_ns': {str(k): v for k, v in s.answered_ns.items()},
            'resends': self.resends}
