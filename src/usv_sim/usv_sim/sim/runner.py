"""
In-process run of one scenario, method and trial: the same core objects as the ROS graph.

Per tick k: the world's observation at t_k goes to one :class:`UsvGuidance` per USV, their
commands step the world to t_(k+1). ``sim_node`` and ``guidance_node`` do exactly this over
DDS, so the trace of a batch run and that of a recorded bag agree tick by tick.
"""

from dataclasses import dataclass, field
from functools import lru_cache
import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from usv_guidance.guard import GUARD_STATES
from usv_guidance.guidance import GuidanceOutput, UsvGuidance
from usv_guidance.land import LandField
from usv_guidance.metrics import open_water, run_metrics
from usv_msgs_py.domain import WaypointPath
from usv_planner.map_io import HarborMap, load_map, MapError
from usv_planner.planner import plan_path, PlannerConfig, PlanningError
from usv_sim.sim.scenario import load_path_file, Scenario, ScenarioError
from usv_sim.sim.world import Observation, start_states, World


@lru_cache(maxsize=8)
def cached_map(map_yaml: Optional[str]) -> Tuple[Optional[HarborMap], Optional[LandField]]:
    """Load a map and its land field once per process; (None, None) for open water."""
    if map_yaml is None:
        return None, None
    harbor = load_map(map_yaml)
    return harbor, LandField(harbor)


@lru_cache(maxsize=32)
def _cached_path(map_yaml: str, start: Tuple[float, float], goal: Tuple[float, float],
                 safety_distance_m: float, max_spacing_m: float,
                 path_file: Optional[str]) -> WaypointPath:
    if path_file is not None:
        return WaypointPath.from_points(load_path_file(path_file))
    harbor, _ = cached_map(map_yaml)
    plan = plan_path(harbor, start, goal, PlannerConfig(safety_distance_m, max_spacing_m))
    return WaypointPath.from_points(plan.waypoints)


def scenario_path(scenario: Scenario) -> WaypointPath:
    """
    Return the scenario's planned path (layer 1), planned once per process.

    :raises ScenarioError: the map cannot be loaded, or the plan cannot be made (the message
        names the scenario file and the key at fault, ``start`` or ``goal``).
    """
    try:
        return _cached_path(scenario.map_yaml, scenario.start, scenario.goal,
                            scenario.safety_distance_m, scenario.max_spacing_m,
                            scenario.path_file)
    except MapError as exc:
        raise ScenarioError(f"{scenario.source}: key 'map': {exc}") from None
    except PlanningError as exc:
        key = 'goal' if str(exc).startswith('goal') else 'start'
        raise ScenarioError(f"{scenario.source}: key '{key}': {exc}") from None


def check_scenario(scenario: Scenario) -> WaypointPath:
    """
    Check a scenario against its map before anything runs; return its path.

    Every USV's start (the formation about ``start``) and every obstacle's start must be on
    water; the path must plan.

    :raises ScenarioError: naming the file and the key (``team``, ``obstacles[k].start``, ...).
    """
    path = scenario_path(scenario)
    harbor, _ = cached_map(scenario.map_yaml)

    def on_water(x: float, y: float) -> bool:
        if harbor is None:  # open water
            return True
        cell = harbor.world_to_cell(x, y)
        return cell is not None and bool(harbor.water[cell])

    for uid, s in start_states(scenario, path).items():
        if not on_water(s.x, s.y):
            raise ScenarioError(
                f"{scenario.source}: key 'team': usv_{uid} would start on land or off the map "
                f'at ({s.x:.1f}, {s.y:.1f}) m (formation about start)')
    for k, o in enumerate(scenario.obstacles):
        if not on_water(*o.config.start):
            raise ScenarioError(f"{scenario.source}: key 'obstacles[{k}].start': "
                                f'{o.config.start} is on land or off the map')
    return path


def make_guidance(scenario: Scenario, method: str, path: WaypointPath,
                  land: Optional[LandField],
                  guard: Optional[bool] = None) -> Dict[int, UsvGuidance]:
    """
    Return one guidance object per USV of the scenario.

    :param guard: the safety guard on or off (None: the scenario's ``guard`` key).
    """
    use_guard = scenario.guard if guard is None else guard
    guard_params = scenario.guard_params if use_guard else None
    return {u.usv_id: UsvGuidance(u.usv_id, scenario.leader_id, u.limits, method,
                                  scenario.guidance, path, scenario.dt_s, land, guard_params,
                                  scenario.clearance(u.usv_id) or None,
                                  mode=scenario.colregs_params, sbmpc=scenario.sbmpc_params,
                                  vo=scenario.vo_params,
                                  team_clearance=scenario.team_clearance(u.usv_id) or None)
            for u in scenario.usvs}


@dataclass
class RunTrace:
    """
    Time series of a run, one sample per tick.

    The last sample, the final state, carries no guidance output: its diagnostics are NaN.

    Arrays: ``times_s`` (T,), ``positions`` (T, n, 2), ``yaws``/``speeds`` (T, n),
    ``obstacles`` (T, m, 2), ``obstacle_yaws``/``obstacle_speeds`` (T, m), and per USV
    ``w_s``, ``cross_track_m``, ``force_inter``, ``force_moving`` (|F| [m/s^2]),
    ``cmd_speed``, ``cmd_yaw_rate``, ``guard`` (the index of the guard's state in
    :data:`usv_guidance.guard.GUARD_STATES`) (T, n).
    """

    usv_ids: Tuple[int, ...]
    obstacle_ids: Tuple[int, ...]
    path: np.ndarray
    times_s: List[float] = field(default_factory=list)
    positions: List[list] = field(default_factory=list)
    yaws: List[list] = field(default_factory=list)
    speeds: List[list] = field(default_factory=list)
    obstacles: List[list] = field(default_factory=list)
    obstacle_motion: List[list] = field(default_factory=list)
    diag: Dict[str, list] = field(default_factory=dict)
    predictions: List[Tuple[float, int, np.ndarray, np.ndarray]] = field(default_factory=list)
    goal_time_s: Optional[float] = None

    DIAG = ('w_s', 'cross_track_m', 'force_inter', 'force_moving', 'cmd_speed',
            'cmd_yaw_rate', 'guard')

    def add(self, obs: Observation, outputs: Optional[Dict[int, GuidanceOutput]]) -> None:
        """Append the sample of one tick (plain tuples; arrays are built in :meth:`arrays`)."""
        ids = self.usv_ids
        self.times_s.append(obs.time_s)
        team = obs.true_team if obs.true_team is not None else obs.team  # the truth
        self.positions.append([(team[i].x, team[i].y) for i in ids])
        self.yaws.append([team[i].yaw for i in ids])
        self.speeds.append([team[i].speed for i in ids])
        self.obstacles.append([(s.x, s.y) for _, s in obs.obstacles])
        self.obstacle_motion.append([(s.yaw, s.speed) for _, s in obs.obstacles])
        rows = self.diag.setdefault('rows', [])
        if outputs is None:
            rows.append(None)
        else:
            rows.append([(o.w_s, o.cross_track_m, math.hypot(*o.force_inter),
                          math.hypot(*o.force_moving), o.command.speed, o.command.yaw_rate,
                          GUARD_STATES.index(o.guard_state))
                         for o in (outputs[i] for i in ids)])

    def arrays(self) -> Dict[str, np.ndarray]:
        """Return every series as a numpy array."""
        n, m = len(self.usv_ids), len(self.obstacle_ids)
        out = {'times_s': np.array(self.times_s),
               'positions': np.array(self.positions, dtype=float).reshape(-1, n, 2),
               'yaws': np.array(self.yaws, dtype=float).reshape(-1, n),
               'speeds': np.array(self.speeds, dtype=float).reshape(-1, n),
               'obstacles': np.array(self.obstacles, dtype=float).reshape(-1, m, 2)}
        motion = np.array(self.obstacle_motion, dtype=float).reshape(-1, m, 2)
        out['obstacle_yaws'], out['obstacle_speeds'] = motion[:, :, 0], motion[:, :, 1]
        nan = [(math.nan,) * len(self.DIAG)] * n
        diag = np.array([r if r is not None else nan for r in self.diag.get('rows', [])],
                        dtype=float).reshape(-1, n, len(self.DIAG))
        for k, name in enumerate(self.DIAG):
            out[name] = diag[:, :, k]
        return out

    def metrics(self, collision_distance_m: float,
                clearance: Optional[List[List[float]]] = None,
                land: Optional[Callable[[np.ndarray], np.ndarray]] = None,
                hull_radii: Optional[Sequence[float]] = None) -> Dict[str, object]:
        """
        Return the metrics of the shared metrics module (between hulls with ``clearance``).

        With ``land`` (points' signed distance from land: ``LandField.clearance``, or
        :func:`usv_guidance.metrics.open_water`) the land fields too, for hull circles of
        ``hull_radii`` [m].
        """
        a = self.arrays()
        return run_metrics(a['times_s'], a['positions'], a['yaws'], a['obstacles'], self.path,
                           self.goal_time_s, collision_distance_m, a['guard'],
                           None if clearance is None else np.asarray(clearance, dtype=float),
                           land, hull_radii)


@dataclass(frozen=True)
class RunResult:
    """A finished run: its trace and its metrics."""

    scenario: str
    method: str
    trial: int
    seed: int
    trace: RunTrace
    metrics: Dict[str, object]


def run(scenario: Scenario, method: str, trial: int = 0, seed: Optional[int] = None,
        keep_predictions: bool = False,
        on_tick: Optional[Callable[[World], None]] = None, family: bool = False,
        guard: Optional[bool] = None, path: Optional[WaypointPath] = None,
        land: Optional[LandField] = None) -> RunResult:
    """
    Run one scenario with one method and trial in-process.

    The run ends when the leader reaches the goal or the duration is over.

    :param seed: the batch seed S (trial t draws from S + t); defaults to the scenario's.
    :param keep_predictions: keep each tick's EAW points of the leader (for figures).
    :param family: trials >= 1 draw from the obstacles' erratic families.
    :param guard: the safety guard on or off (None: the scenario's ``guard`` key).
    :param path: the scenario's planned path, and ``land`` its map's land field, when the
        caller has them (a cluster worker is sent them, it may not have the files); by default
        both are made from the scenario's files once per process.
    """
    if path is None:
        path = scenario_path(scenario)
    if land is None:
        _, land = cached_map(scenario.map_yaml)
    world = World(scenario, path, trial, seed, family)
    guidance = make_guidance(scenario, method, path, land, guard)
    trace = RunTrace(scenario.usv_ids, tuple(o.obstacle_id for o in world.obstacles),
                     np.asarray(path.points, dtype=float))
    while True:
        obs = world.observe()
        if world.done:
            trace.add(obs, None)
            break
        outputs = {i: g.step(obs.team, obs.detections[i]) for i, g in guidance.items()}
        trace.add(obs, outputs)
        if keep_predictions:
            for i, out in outputs.items():
                for term in out.obstacles:
                    trace.predictions.append((obs.time_s, i, term.points,
                                              term.weights))
        world.step({i: o.command for i, o in outputs.items()})
        if on_tick is not None:
            on_tick(world)
    trace.goal_time_s = world.goal_time_s
    metrics = trace.metrics(scenario.guidance.collision_distance_m,
                            scenario.clearance_matrix(),
                            open_water if land is None else land.clearance,
                            [u.hull_radius_m for u in scenario.usvs])
    return RunResult(scenario.name, method, trial, world.seed, trace, metrics)
