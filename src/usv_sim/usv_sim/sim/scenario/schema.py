"""
A scenario's schema: the validated dataclasses, their constants and ScenarioError.

A scenario names the map, the start and goal the planner joins (or a path file), the team,
the moving obstacles, every guidance parameter that differs from the defaults, the time step,
the duration and the seed. Unknown keys, wrong types and out-of-range values are refused with
:class:`ScenarioError`, whose message names the file and the key (``team.t_r_s``).

Schema (defaults in brackets)::

    name: str                      description: str ['']
    map: str      nav2 map YAML; relative to the scenario's folder, else a shipped map name;
                  null: open water, no land (then ``path_file`` is required: nothing to plan
                  on, and the ROS graph, whose planner and guidance nodes load the map, does
                  not run it: usv-batch and usv-encounters do)
    start: [x, y]  goal: [x, y]    map frame [m]; the leader starts at ``start``
    path_file: str [none]          JSON or YAML with ``waypoints: [[x, y], ...]`` (usv-plan
                                   --json output) used instead of planning
    planner: {safety_distance_m [72], max_spacing_m [100]}
    method: unweighted | aw | eaw [eaw]     the method a single run (the demo) uses
    dt_s [0.1]  duration_s [600]  seed [0]
    start_time: ISO 8601 date-time [2025-01-01T12:00:00Z]   the wall-clock date of tick 0: every
                                   stamp is start_time + tick dt (naive times are UTC)
    team:
      n: int >= 1   leader: id [1]   t_r_s > 0   v_max_mps > 0   (defaults for every USV)
      d_ij_m: > 0 [guidance.d_ij_m]  equilibrium distance, also the formation spacing
      formation: wedge | line | column [wedge]   followers placed around the leader's start
      hull_radius_m: >= 0 [0]        the circle around each hull (0: a point, as in the paper)
      vessel: unicycle | otter | cybership2 | cybership2_25m [unicycle]   the model sailed
                                   (usv_sim.sim.vessels; the unicycle is the paper's Eq. 1)
      t_r_s may be ``measured``: the t_r of the vessel's maneuvers (usv-characterize)
      usvs: [{id, t_r_s, v_max_mps, offset_m: [along, across], hull_radius_m, vessel}]
    obstacles:
      - id, start [x, y], goal [x, y], speed_mps [8], max_turn_rate_radps [1.4],
        behavior: erratic | straight [erratic], turn_rad [0.8], hold_s [8],
        trigger_range_m [guidance.fov_radius_m], hull_radius_m [0] (the circle around its
        hull: repulsion, guard and collision count between hulls), name [''],
        region: {center: [x, y], semi_axes_m: [a, b], angle_rad [0]}  lambda, for trials >= 1
        family:                      the erratic family, for trials >= 1 of ``--family`` runs
          behaviors: [erratic, swerve, zigzag]   drawn uniformly from this list
          trigger_range_m: [lo, hi]  turn_rad: [lo, hi] (magnitude, >= 0)  hold_s: [lo, hi]
          turn_direction: port | starboard | either [either]
          lane_offset_m: [lo, hi] [0, 0]   start and goal shifted to port (+) of the course
    guidance: {any field of usv_guidance.params.GuidanceParams}   ``tracker: cubic | kf | imm``
                                   is another name of ``prediction_model`` (EAW's prediction
                                   and the guard's: the paper's cubic fit or a tracker)
    params: str [none]             a parameter file (below, e.g. usv-tune's) applied over
                                   ``guidance`` and ``guard_params``; relative to the folder
    guard: bool [false]              the safety guard (usv_guidance.guard), beyond the paper
    guard_params: {any field of usv_guidance.guard.GuardParams}
    sbmpc_params: {any field of usv_guidance.methods.sbmpc.SbmpcParams}   method sbmpc's
    vo_params: {any field of usv_guidance.methods.vo.VoParams}            method vo's
    colregs_params: {any field of usv_guidance.rules.mode.ModeParams}   the rule-aware
                                   mode's (guidance.colregs: the rule layer's domain,
                                   horizon, offsets, ... and close_quarters_m)
    sensing: {noise_std_m [0], drop_probability [0],     the radar-like detection within d
              ais_range_m [0: off], ais_noise_std_m [0], ais_drop_probability [0],
              ais_latency_s [0], latency_s [0],
              radar_range_m [0: d]}   AIS reports beyond d; latency_s delays
                                   the detections within d; radar_range_m detects
                                   farther than the field's d (usv_sim.sim.sensing)
    navigation: {position_noise_std_m [0], heading_noise_std_rad [0],
                 correlation_time_s [0: white]}   own GNSS and compass errors, a
                                   Gauss-Markov process per USV (usv_sim.sim.sensing)
    environment:
      current: {speed_mps [0], direction_deg [0]}   a uniform current, flowing toward
                                   direction_deg (clockwise from north): it carries every
                                   vessel (the hulls through their relative velocity);
               {swing_mps [0], veer_deg [0], period_s [600]}   slowly varying: its speed
                                   and direction swing by these amplitudes, sinusoidally
                                   over period_s (CurrentVariation)
      wind: {speed_mps [0], direction_deg [0]}   a uniform wind, blowing from direction_deg
                                   (clockwise from north): on the hulls by their wind
                                   coefficients (usv_sim.sim.vessels.wind); the unicycle,
                                   which has no hull, does not feel it
    encounter: {...}               metadata of a scenario imported by usv-encounters (the
                                   situation file, encounter types, planned CPAs): not read
                                   here, read by its scorecard

A parameter file is a ROS 2 parameter file for every node (``/**``), so the guidance nodes
read it with ``--ros-args --params-file FILE`` as well as ``usv-batch --params FILE``,
``usv-params --params FILE`` and a scenario's ``params`` key::

    /**:
      ros__parameters:
        eta_2: 0.031            # any field of GuidanceParams
        guard.radius_m: 25.0    # any field of GuardParams, as guard.<field>
        sbmpc.period_s: 2.0     # any field of SbmpcParams (sbmpc.) or VoParams (vo.)
        colregs.domain_m: 60.0  # any field of ModeParams, the rule-aware mode's (colregs.)

It changes the guidance (and the sensing radius, ``fov_radius_m``, that the simulator shares
with it), never the world: starts, formation offsets and the obstacles' trigger ranges keep
the values the scenario file gave them.

Ids are 1..n. USV ids are positive integers; ``offset_m`` is relative to the leader's start in
the frame of the path's first segment (along = forward, across = to port).
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Tuple

from usv_guidance.guard import GuardParams
from usv_guidance.methods.sbmpc import SbmpcParams
from usv_guidance.methods.vo import VoParams
from usv_guidance.params import GuidanceParams
from usv_guidance.rules.mode import ModeParams
from usv_msgs_py.domain import UsvLimits
from usv_sim.sim.obstacle import ObstacleConfig
from usv_sim.sim.sensing import NavigationConfig, SensingConfig
import yaml

FORMATIONS = ('wedge', 'line', 'column')
DEFAULT_START_TIME = '2025-01-01T12:00:00Z'
"""Tick 0's date when a scenario names none: a fixed real date (so a viewer's time bar reads
sensibly, not 1970-01-01) on a whole hour (the guidance core's time origin, see
:class:`usv_guidance.guidance.Guidance`, is then tick 0 exactly)."""
TURN_DIRECTIONS = ('port', 'starboard', 'either')


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Region:
    """The region lambda: an ellipse of centre (x, y) [m], semi-axes (a, b) [m], angle [rad]."""

    center: Tuple[float, float]
    semi_axes_m: Tuple[float, float]
    angle_rad: float = 0.0


@dataclass(frozen=True)
class UsvSpec:
    """
    One USV of the team.

    Its id, limits, start offset (along, across) [m] from the leader, the radius of the
    circle around its hull [m] (0: a point, the paper) and its vessel model's name.
    """

    usv_id: int
    limits: UsvLimits
    offset_m: Tuple[float, float]
    hull_radius_m: float = 0.0
    vessel: str = 'unicycle'


@dataclass(frozen=True)
class Family:
    """
    The erratic family of one obstacle: ranges each family trial draws from (uniformly).

    :ivar behaviors: the behaviours drawn from (``erratic``, ``swerve``, ``zigzag``).
    :ivar trigger_range_m: (lo, hi) of the trigger range [m].
    :ivar turn_rad: (lo, hi) of the turn's magnitude [rad].
    :ivar turn_direction: ``port`` (counter-clockwise), ``starboard`` or ``either``.
    :ivar hold_s: (lo, hi) of the hold time [s].
    :ivar lane_offset_m: (lo, hi) of the lateral lane offset [m], positive to port of the
        obstacle's course (start and goal shifted alike).
    """

    behaviors: Tuple[str, ...]
    trigger_range_m: Tuple[float, float]
    turn_rad: Tuple[float, float]
    turn_direction: str
    hold_s: Tuple[float, float]
    lane_offset_m: Tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class ObstacleSpec:
    """
    One moving obstacle.

    Its nominal configuration, region lambda and family (or None), and the radius of the
    circle around its hull [m] (0: a point, the paper).
    """

    config: ObstacleConfig
    region: Optional[Region]
    family: Optional[Family] = None
    hull_radius_m: float = 0.0


@dataclass(frozen=True)
class CurrentVariation:
    """
    A slowly varying current (environment.current; beyond a constant one).

    About a mean current of speed U toward direction D (the scenario's ``current_mps``), at
    time t the current flows at speed ``U + swing_mps sin(2 pi t / period_s)`` toward
    ``D + veer_rad sin(2 pi t / period_s)`` (clockwise from north): a tidal stream or an
    eddy, deterministic so that runs repeat. A speed that swings below zero reverses the
    stream (ebb after flood). The hulls take it, as the constant current, through their
    velocity relative to the water (Fossen 2021, Section 10.3, whose irrotational-current
    model assumes the current changes slowly: keep period_s many times the hull's time
    constants).

    :ivar swing_mps: amplitude of the speed [m/s] (0: constant).
    :ivar veer_rad: amplitude of the direction [rad] (0: constant).
    :ivar period_s: period of both [s].
    :ivar direction_rad: D where the mean current is zero (its direction_deg) [rad].
    """

    swing_mps: float = 0.0
    veer_rad: float = 0.0
    period_s: float = 600.0
    direction_rad: float = 0.0

    def at(self, t_s: float, mean_mps: Tuple[float, float]) -> Tuple[float, float]:
        """Return the current's velocity (east, north) at ``t_s`` about ``mean_mps`` [m/s]."""
        speed = math.hypot(mean_mps[0], mean_mps[1])
        direction = math.atan2(mean_mps[0], mean_mps[1]) if speed > 0.0 else self.direction_rad
        phase = math.sin(2.0 * math.pi * t_s / self.period_s)
        speed += self.swing_mps * phase
        direction += self.veer_rad * phase
        return (speed * math.sin(direction), speed * math.cos(direction))


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the module docstring for the meaning of each field)."""

    name: str
    description: str
    map_yaml: Optional[str]
    start: Tuple[float, float]
    goal: Tuple[float, float]
    path_file: Optional[str]
    safety_distance_m: float
    max_spacing_m: float
    method: str
    dt_s: float
    duration_s: float
    seed: int
    leader_id: int
    usvs: Tuple[UsvSpec, ...]
    obstacles: Tuple[ObstacleSpec, ...]
    guidance: GuidanceParams
    sensing: SensingConfig
    source: str = ''
    guard: bool = False
    guard_params: GuardParams = GuardParams()
    sbmpc_params: SbmpcParams = SbmpcParams()
    vo_params: VoParams = VoParams()
    colregs_params: ModeParams = ModeParams()
    start_ns: int = 0
    current_mps: Tuple[float, float] = (0.0, 0.0)
    """The water's velocity (east, north) [m/s] (environment.current), its mean if varying."""
    current_variation: Optional[CurrentVariation] = None
    """The current's slow variation (None: constant, ``current_mps``)."""
    wind_mps: Tuple[float, float] = (0.0, 0.0)
    """The air's velocity (east, north) [m/s] (environment.wind: it blows *from* its
    direction_deg, so the air moves the other way)."""
    navigation: NavigationConfig = NavigationConfig()

    @property
    def usv_ids(self) -> Tuple[int, ...]:
        """Return the team's ids, in order."""
        return tuple(u.usv_id for u in self.usvs)

    def current_at(self, t_s: float) -> Tuple[float, float]:
        """Return the water's velocity (east, north) at sim time ``t_s`` [m/s]."""
        if self.current_variation is None:
            return self.current_mps
        return self.current_variation.at(t_s, self.current_mps)

    def limits(self, usv_id: int) -> UsvLimits:
        """Return the limits of USV ``usv_id``."""
        return next(u.limits for u in self.usvs if u.usv_id == usv_id)

    def clearance(self, usv_id: int) -> Dict[int, float]:
        """Return, per obstacle id, USV ``usv_id``'s and the obstacle's hull radii summed [m]."""
        own = next(u.hull_radius_m for u in self.usvs if u.usv_id == usv_id)
        return {o.config.obstacle_id: own + o.hull_radius_m for o in self.obstacles}

    def team_clearance(self, usv_id: int) -> Dict[int, float]:
        """Return, per team mate's id, USV ``usv_id``'s and the mate's hull radii summed [m]."""
        own = next(u.hull_radius_m for u in self.usvs if u.usv_id == usv_id)
        return {u.usv_id: own + u.hull_radius_m for u in self.usvs if u.usv_id != usv_id}

    def clearance_matrix(self) -> Optional[List[List[float]]]:
        """Return the (n, m) hull clearances, team x obstacles in order; None if all points."""
        rows = [[u.hull_radius_m + o.hull_radius_m for o in self.obstacles] for u in self.usvs]
        return rows if any(v for r in rows for v in r) else None


def read_yaml(path: str) -> Any:
    """Return a YAML file's document; :class:`ScenarioError` naming the file if unreadable."""
    try:
        with open(path, 'r', encoding='utf-8') as f:
            return yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ScenarioError(f'{path}: not a readable YAML file ({exc.__class__.__name__})') \
            from None
