"""
The simulated world of one run: the team, the moving obstacles, sensing and the clock.

:class:`World` is what both the in-process batch runner and ``sim_node`` drive, tick by tick:
``observe()`` gives what every USV sees at tick k, ``step(commands)`` advances to tick k + 1.
The team's states reach observers with :func:`usv_msgs_py.geometry.wire_yaw` applied, the
very value a ROS subscriber reads back from the Odometry quaternion, so the two agree exactly.

With navigation noise (``scenario.navigation``) the guidance sees each USV where its GNSS and
compass put it (:class:`usv_sim.sim.sensing.NavigationErrors`, a stream of its own), and its
radar's detections relative to that; metrics, traces and the viewer keep the truth. With a
detection latency the detections within d of tick k are delivered at tick k + n (n the
latency in ticks), stamped at tick k. ``observe()`` is the same within a tick, however often
it is called.
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Dict, List, Mapping, Optional, Tuple

import numpy as np
from usv_guidance.waypoints import WaypointTracker
from usv_msgs_py.domain import Command, ObstacleObservation, UsvState, WaypointPath
from usv_msgs_py.geometry import wire_yaw
from usv_sim.sim import dynamics
from usv_sim.sim.obstacle import MovingObstacle, ObstacleConfig
from usv_sim.sim.scenario import Family, Region, Scenario
from usv_sim.sim.sensing import detect, detect_sources, NavigationErrors
from usv_sim.sim.vessels import vessel as vessels

FAILSAFE = Command(speed=0.0, yaw_rate=0.0)
"""The failsafe command of a USV whose guidance is silent: stop (speed 0) and hold course."""


@dataclass(frozen=True)
class Observation:
    """
    What the world shows at one tick.

    :ivar stamp_ns: the tick's stamp [ns since the epoch] (start_time + tick dt).
    :ivar team: every USV's state as the guidance reads it (wire yaw), by id: its
        navigation's estimate (the truth without navigation noise).
    :ivar truth: every USV's true state, by id.
    :ivar detections: each USV's detections (inside its FOV), by id.
    :ivar obstacles: ground truth of every moving obstacle, (id, state).
    :ivar estimates: what each USV's navigation reports, by id: what a publisher puts in its
        Odometry (whose subscribers then read exactly ``team``); ``truth`` itself without
        navigation noise.
    :ivar true_team: the true states with the wire yaw (what metrics and traces use, and a
        subscriber of the ground-truth topic reads); ``team`` itself without navigation noise.
    """

    stamp_ns: int
    team: Dict[int, UsvState]
    truth: Dict[int, UsvState]
    detections: Dict[int, List[ObstacleObservation]]
    obstacles: Tuple[Tuple[int, UsvState], ...]
    time_s: float = 0.0
    """Simulation time since tick 0 [s] (what metrics and figures use)."""
    estimates: Optional[Dict[int, UsvState]] = None
    true_team: Optional[Dict[int, UsvState]] = None

    @property
    def noisy_navigation(self) -> bool:
        """Return True when the guidance's states are estimates, not the truth."""
        return self.estimates is not None and self.estimates is not self.truth


def sample_region(region: Region, rng: np.random.Generator) -> Tuple[float, float]:
    """Draw a point uniformly from the ellipse ``region``."""
    radius = math.sqrt(rng.random())
    angle = 2.0 * math.pi * rng.random()
    a, b = region.semi_axes_m
    u, v = a * radius * math.cos(angle), b * radius * math.sin(angle)
    c, s = math.cos(region.angle_rad), math.sin(region.angle_rad)
    return (region.center[0] + c * u - s * v, region.center[1] + s * u + c * v)


def family_config(config: ObstacleConfig, family: Family,
                  rng: np.random.Generator) -> ObstacleConfig:
    """
    Draw one member of an obstacle's erratic family.

    Behaviour, trigger range, turn magnitude, direction and hold time are drawn uniformly from
    the family's ranges; the lane offset shifts the start and goal alike, to port (+) of the
    nominal course. Speed and turn-rate limit stay the nominal ones.
    """
    behavior = family.behaviors[int(rng.integers(len(family.behaviors)))]
    trigger = float(rng.uniform(*family.trigger_range_m))
    turn = float(rng.uniform(*family.turn_rad))
    side = {'port': 1.0, 'starboard': -1.0}.get(family.turn_direction)
    if side is None:
        side = 1.0 if rng.random() < 0.5 else -1.0
    hold = float(rng.uniform(*family.hold_s))
    offset = float(rng.uniform(*family.lane_offset_m))
    (x0, y0), (x1, y1) = config.start, config.goal
    course = math.atan2(y1 - y0, x1 - x0)
    ox, oy = -math.sin(course) * offset, math.cos(course) * offset
    return ObstacleConfig(config.obstacle_id, (x0 + ox, y0 + oy), (x1 + ox, y1 + oy),
                          config.speed_mps, config.max_turn_rate_radps, behavior, side * turn,
                          hold, trigger)


def obstacle_configs(scenario: Scenario, trial: int, seed: int,
                     family: bool = False) -> List[ObstacleConfig]:
    """
    Return the obstacles of a trial.

    Trial 0 is nominal. Trials >= 1 draw from ``numpy.random.default_rng(seed + trial)``: by
    default each start from its region lambda, run straight to G (Section 4.3); with
    ``family``, each obstacle that has a family a member of it (:func:`family_config`).
    Obstacles without a region (or family) keep their nominal configuration.
    """
    if trial == 0:
        return [o.config for o in scenario.obstacles]
    rng = np.random.default_rng(seed + trial)
    out = []
    for o in scenario.obstacles:
        c = o.config
        if family:
            out.append(family_config(c, o.family, rng) if o.family is not None else c)
            continue
        if o.region is not None:
            c = ObstacleConfig(c.obstacle_id, sample_region(o.region, rng), c.goal,
                               c.speed_mps, c.max_turn_rate_radps, 'straight', c.turn_rad,
                               c.hold_s, c.trigger_range_m)
        out.append(c)
    return out


def start_states(scenario: Scenario, path: WaypointPath) -> Dict[int, UsvState]:
    """Return every USV's start state: the formation about ``start``, facing the path."""
    (x0, y0), (x1, y1) = path.points[0], path.points[1]
    course = math.atan2(y1 - y0, x1 - x0)
    c, s = math.cos(course), math.sin(course)
    out = {}
    for u in scenario.usvs:
        along, across = u.offset_m
        out[u.usv_id] = UsvState(x=x0 + c * along - s * across, y=y0 + s * along + c * across,
                                 yaw=course, speed=0.0, yaw_rate=0.0,
                                 stamp_ns=scenario.start_ns)
    return out


class World:
    """One run's world state; see the module docstring."""

    def __init__(self, scenario: Scenario, path: WaypointPath, trial: int = 0,
                 seed: Optional[int] = None, family: bool = False) -> None:
        """
        Place the team and the obstacles of ``trial`` (seed defaults to the scenario's).

        :param family: trials >= 1 draw from the obstacles' erratic families.
        """
        self.scenario = scenario
        self.path = path
        self.seed = scenario.seed if seed is None else int(seed)
        self.dt_s = scenario.dt_s
        self.dt_ns = dynamics.dt_ns(scenario.dt_s)
        self.states = start_states(scenario, path)
        # Each USV's vessel model (the paper's unicycle unless the scenario names a hull).
        self.vessels = {u.usv_id: vessels.make(u.vessel) for u in scenario.usvs}
        self.start_ns = scenario.start_ns
        self.obstacles = [MovingObstacle(c, self.start_ns)
                          for c in obstacle_configs(scenario, trial, self.seed, family)]
        # Sensing noise draws from its own stream, so turning it on leaves the obstacle
        # starts of a trial unchanged.
        self._sense_rng = np.random.default_rng([self.seed, trial, 1])
        self._nav: Optional[NavigationErrors] = None
        if scenario.navigation.enabled:
            self._nav = NavigationErrors(scenario.navigation, scenario.usv_ids, self.dt_s,
                                         np.random.default_rng([self.seed, trial, 2]))
        # Detections within d, kept until their latency has passed (oldest first).
        self._nav_tick = 0
        self._latency_ticks = int(round(scenario.sensing.latency_s / scenario.dt_s))
        self._delayed: deque = deque()
        self._observed: Optional[Observation] = None
        self._goal = WaypointTracker(path, scenario.guidance.acceptance_radius_m)
        self.tick = 0
        self.goal_time_s: Optional[float] = None

    @property
    def stamp_ns(self) -> int:
        """Return the stamp of the current tick [ns since the epoch]: start_time + tick dt."""
        return self.start_ns + self.tick * self.dt_ns

    @property
    def time_s(self) -> float:
        """Return the simulation time of the current tick [s] since tick 0."""
        return self.tick * self.dt_ns * 1e-9

    @property
    def goal_reached(self) -> bool:
        """Return True once the leader is inside the acceptance radius of the goal."""
        return self.goal_time_s is not None

    @property
    def timed_out(self) -> bool:
        """Return True once the scenario's duration has passed."""
        return self.time_s >= self.scenario.duration_s - 1e-9

    @property
    def done(self) -> bool:
        """Return True when the run ends: leader at goal, or duration over."""
        return self.goal_reached or self.timed_out

    def observe(self) -> Observation:
        """Return what every USV sees at the current tick (the same object within a tick)."""
        if self._observed is not None and self._observed.stamp_ns == self.stamp_ns:
            return self._observed
        truth = dict(self.states)
        true_team = {i: UsvState(s.x, s.y, wire_yaw(s.yaw), s.speed, s.yaw_rate, s.stamp_ns)
                     for i, s in truth.items()}
        estimates, team, errors = truth, true_team, {}
        if self._nav is not None:
            while self._nav_tick < self.tick:  # one step per tick, observed or not
                self._nav.advance()
                self._nav_tick += 1
            errors = self._nav.errors
            estimates = {i: self._nav.estimate(i, s) for i, s in truth.items()}
            team = {i: UsvState(s.x, s.y, wire_yaw(s.yaw), s.speed, s.yaw_rate, s.stamp_ns)
                    for i, s in estimates.items()}
        ob_states = [o.state for o in self.obstacles]
        ob_ids = [o.obstacle_id for o in self.obstacles]
        # The radar's range: the field's d unless the sensing sets one of its own.
        fov = self.scenario.sensing.radar_range_m or self.scenario.guidance.fov_radius_m
        if self._latency_ticks > 0:
            detections = self._delayed_detections(truth, ob_states, ob_ids, fov, errors)
        else:
            detections = {i: detect(s, ob_states, ob_ids, fov, self.scenario.sensing,
                                    self._sense_rng, errors.get(i)) for i, s in truth.items()}
        self._observed = Observation(self.stamp_ns, team, truth, detections,
                                     tuple(zip(ob_ids, ob_states)), self.time_s, estimates,
                                     true_team)
        return self._observed

    def _delayed_detections(self, truth: Dict[int, UsvState], ob_states: List[UsvState],
                            ob_ids: List[int], fov: float,
                            errors: Mapping[int, tuple]) -> Dict[int, List[ObstacleObservation]]:
        """Detect now; deliver the radar's detections of ``latency`` ticks ago, AIS's now."""
        now, radar = {}, {}
        for i, s in truth.items():
            got = detect_sources(s, ob_states, ob_ids, fov, self.scenario.sensing,
                                 self._sense_rng, errors.get(i))
            radar[i] = [d for is_radar, d in got if is_radar]
            now[i] = [d for is_radar, d in got if not is_radar]
        self._delayed.append(radar)
        if len(self._delayed) > self._latency_ticks:
            for i, ds in self._delayed.popleft().items():
                now[i] = ds + now[i]
        return now

    def step(self, commands: Mapping[int, Command]) -> None:
        """Advance one tick; a USV without a command gets :data:`FAILSAFE`."""
        usvs = list(self.states.values())
        for o in self.obstacles:
            o.step(usvs, self.dt_s, self.dt_ns)
        current, wind = self.scenario.current_at(self.time_s), self.scenario.wind_mps
        self.states = {
            i: self.vessels[i].step(s, commands.get(i, FAILSAFE), self.scenario.limits(i),
                                    self.dt_s, current, wind)
            for i, s in self.states.items()}
        self.tick += 1
        leader = self.states[self.scenario.leader_id]
        if self.goal_time_s is None and self._goal.reached_goal(leader.x, leader.y):
            self.goal_time_s = self.time_s
