"""
Tunables of layer 2, one frozen dataclass per group, with units in the names.

Where the paper gives a value it is the default (K_w = 0.2, d_repel = 0.8 d, collision at
10 m). The paper leaves the scaling constants eta, the FOV radius d, Z, the path distance
Delta s, d_ij, d_io and the controller gains unnamed. eta_2, eta_3, los_lookahead_m,
delta_s_m, prediction_reach and heading_authority_mps2 are the best of a seeded three-stage
search on training trials only (``usv-calibrate``; stages and trials in docs/RESULTS.md,
"Calibration"); the others were set by hand in the first version. All hold for every shipped
scenario together and are not tuned per scenario or trial.
"""

from dataclasses import dataclass, fields
import math

from usv_guidance.prediction import PREDICTION_MODELS
from usv_guidance.tracking import TRACKERS

PAPER_METHODS = ('unweighted', 'aw', 'eaw')
"""The paper's methods: the default set of every tool."""
METHODS = PAPER_METHODS + ('sbmpc', 'vo')
"""Every method: the paper's, and the field's standard two (usv_guidance.methods)."""
COMMAND_LAWS = ('paper', 'velocity')
_CHOICES = {'command_law': COMMAND_LAWS, 'prediction_model': PREDICTION_MODELS + TRACKERS}


@dataclass(frozen=True)
class GuidanceParams:
    """
    Parameters of the weighted potential field, Eqs. (2)-(10), and of the force-to-command map.

    :ivar k_w: K_w of Eq. (2) [1/s] (w_s = exp(-K_w d_m / t_r)); paper 0.2.
    :ivar fov_radius_m: d, radius of the circular field of view [m].
    :ivar repel_ratio: d_repel / d; paper 0.8.
    :ivar z_points: Z, number of predicted points on the obstacle's path (>= 2).
    :ivar delta_s_m: Delta s, path distance of the prediction [m].
    :ivar eta_11: eta_11 of Eq. (5), logarithmic inter-USV term.
    :ivar eta_12: eta_12 of Eq. (5), quadratic inter-USV term [1/s^2].
    :ivar eta_2: eta_2 of Eq. (6), waypoint attraction [1/s^2].
    :ivar eta_3: eta_3 of Eq. (7), moving-obstacle repulsion [1/s^2].
    :ivar eta_4: eta_4 of Eq. (8), static-obstacle repulsion [m^3/s^2].
    :ivar d_ij_m: d_ij, inter-USV equilibrium distance of Eq. (5) [m].
    :ivar d_io_m: d_io, influence distance of land in Eq. (8) [m].
    :ivar k_v: velocity-consensus gain of the followers, the Laplacian damping of Eq. (13),
        on the mean velocity difference to the team mates [1/s].
    :ivar spacing_lookahead_tr: beyond the paper, for slow hulls (0, the default: the
        paper's Eq. (5) on the present distance): a follower weighs each team mate at the
        pair's closest approach within this many t_r ahead, both at constant velocity
        (``usv_guidance.potentials.closest_offset``), so a pair closing in is held apart
        before the hulls, which need about t_r / 10 to turn one radian at omega_max = 10 / t_r,
        could answer the present distance. ``usv-sea`` sets 0.1 on a hull.
    :ivar drift_window_s: beyond the paper, for a current (0, the default: none, the
        paper's still water): the own drift, velocity over ground less heading times log
        speed, is estimated over this window of the own track [s]
        (``usv_guidance.drift``), and the predictions against tracked obstacles (the guard's,
        the rule layer's, the avoiders') account for it: the guard rolls the own maneuvers
        and the team mates out over ground, the rule layer and the avoiders weigh the targets
        in the water's frame (their velocity less the drift). ``usv-sea`` sets 60 s wherever
        there is a current or a hull.
    :ivar command_law: force to command (Section 3.2.3): ``paper`` (default), the target
        orientation is the direction of F and ||F|| the acceleration, its component along the
        heading applied (see usv_guidance.guidance); ``velocity``, the target orientation is
        that of v + T_f F (the law of the first version).
    :ivar heading_authority_mps2: ``paper`` law: below this ||F|| [m/s^2] the heading is
        turned only the share ||F|| / this of the way to F's direction, so a small or
        vanishing field trims speed and heading gently instead of swinging the heading.
    :ivar k_heading: heading gain [1/s]: commanded yaw rate = k_heading * heading error.
    :ivar force_horizon_s: ``velocity`` law: T_f, the horizon over which F changes the
        velocity; the target orientation is that of v + T_f F [s].
    :ivar los_lookahead_m: Delta, lookahead distance of the leader's LOS guidance [m]: Eq. (6)
        attracts the leader to the point Delta ahead of its projection on the current path
        segment (Fossen's lookahead LOS).
    :ivar prediction_model: EAW's path prediction: ``cubic`` (the paper's cubic fit,
        extrapolated) or ``ctr`` (constant speed and turn rate, both taken from the cubic fit
        at the newest detection); or a tracker (usv_guidance.tracking, beyond the paper):
        ``kf`` (a constant-velocity Kalman filter) or ``imm`` (constant velocity and
        coordinated turn); the guard and the rule layer then read its estimate too.
    :ivar track_meas_std_m: a tracker's detection noise [m] (its R).
    :ivar track_accel_std: a tracker's white-noise acceleration, sqrt(q) [m/s^1.5].
    :ivar prediction_reach: the predicted path is cut to this share of how far the USV lies
        ahead of the obstacle along its course, so no predicted point falls past the USV
        (where its repulsion would push the USV toward the obstacle).
    :ivar leader_speed_ratio: the leader cruises at most at this fraction of its v_max, so the
        followers (of the same v_max) can close up to the formation.
    :ivar acceptance_radius_m: the leader's next waypoint advances inside this radius [m].
    :ivar track_window: detections of one obstacle used for the cubic fit (>= 4).
    :ivar track_timeout_s: a track not refreshed for this long is dropped [s].
    :ivar collision_distance_m: d_m below which a run counts a collision [m]; paper 10 m.
    :ivar colregs: the rule-aware mode (beyond the paper, off by default): the leader gives
        way early, readably and to starboard, stands on when the rules say so, and returns to
        its path (usv_guidance.rules.supervisor); the field's repulsion of moving obstacles
        acts only at close quarters (usv_guidance.rules.mode). Any method.
    """

    k_w: float = 0.2
    fov_radius_m: float = 150.0
    repel_ratio: float = 0.8
    z_points: int = 5
    delta_s_m: float = 98.74
    eta_11: float = 2.0
    eta_12: float = 0.002
    eta_2: float = 0.05844
    eta_3: float = 0.06682
    eta_4: float = 2000.0
    d_ij_m: float = 50.0
    d_io_m: float = 60.0
    k_v: float = 0.3
    spacing_lookahead_tr: float = 0.0
    drift_window_s: float = 0.0
    command_law: str = 'paper'
    heading_authority_mps2: float = 0.1616
    k_heading: float = 1.0
    force_horizon_s: float = 2.0
    los_lookahead_m: float = 47.27
    prediction_model: str = 'cubic'
    prediction_reach: float = 0.8279
    leader_speed_ratio: float = 0.8
    acceptance_radius_m: float = 40.0
    track_window: int = 20
    track_timeout_s: float = 2.0
    track_meas_std_m: float = 1.0
    track_accel_std: float = 0.5
    collision_distance_m: float = 10.0
    colregs: bool = False

    def __post_init__(self) -> None:
        """Refuse values out of range, naming the field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in ('bool', bool):
                if not isinstance(value, bool):
                    raise ValueError(f'{f.name} must be true or false, got {value!r}')
                continue
            if f.name in _CHOICES:
                if value not in _CHOICES[f.name]:
                    raise ValueError(f'{f.name} must be one of {", ".join(_CHOICES[f.name])}, '
                                     f'got {value!r}')
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f'{f.name} must be a number, got {value!r}')
            if not math.isfinite(value):
                raise ValueError(f'{f.name} must be finite, got {value}')
        positive = ('k_w', 'fov_radius_m', 'delta_s_m', 'd_ij_m', 'd_io_m', 'k_heading',
                    'force_horizon_s', 'acceptance_radius_m', 'track_timeout_s',
                    'heading_authority_mps2', 'los_lookahead_m', 'track_meas_std_m',
                    'track_accel_std')
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for name in ('eta_11', 'eta_12', 'eta_2', 'eta_3', 'eta_4', 'k_v',
                     'spacing_lookahead_tr', 'drift_window_s', 'collision_distance_m'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        if not 0.0 < self.repel_ratio < 1.0:
            raise ValueError(f'repel_ratio must be in (0, 1) (d_repel < d), got '
                             f'{self.repel_ratio}')
        if int(self.z_points) != self.z_points or self.z_points < 2:
            raise ValueError(f'z_points must be an integer >= 2, got {self.z_points}')
        if int(self.track_window) != self.track_window or self.track_window < 4:
            raise ValueError(f'track_window must be an integer >= 4, got {self.track_window}')
        if not 0.0 < self.prediction_reach <= 1.0:
            raise ValueError(f'prediction_reach must be in (0, 1], got {self.prediction_reach}')
        if not 0.0 < self.leader_speed_ratio <= 1.0:
            raise ValueError(f'leader_speed_ratio must be in (0, 1], got '
                             f'{self.leader_speed_ratio}')

    @property
    def repel_radius_m(self) -> float:
        """d_repel = repel_ratio * d [m]."""
        return self.repel_ratio * self.fov_radius_m
