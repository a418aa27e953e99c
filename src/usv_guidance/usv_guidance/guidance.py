"""
One USV's layer-2 guidance: the weighted potential field of Eqs. (9), (10) and its command.

Methods, selected by name:

* ``unweighted``: the traditional field, every term at weight 1 (one repulsive term at the
  obstacle's actual position);
* ``aw``: adaptive weighting, (1 - w_s) on the inter-USV and waypoint terms and a single
  repulsive term at the obstacle's actual position with weight w_s (Section 3.2.1);
* ``eaw``: extended AW, (1 - w_s) on the same terms and the diminishing series of Z + 1 terms
  (actual position and Z predicted points, weights summing to w_s) of Section 3.2.2; until the
  track holds four detections it acts as ``aw``.

Several obstacles: each detected obstacle k repels with its own w_s,k = exp(-K_w d_k / t_r);
the (1 - w_s) of the cooperative terms uses the largest w_s,k (the nearest obstacle).

Leader and followers (Section 3.3): the leader feels only the attraction of Eq. (6), the moving
obstacles and the land; the followers feel the leader and every other follower (Eq. (5)) and
match their velocity to the team's (the Laplacian damping of Eq. (13), gain k_v), and the
moving obstacles and the land. Beyond the paper, for slow hulls: with ``spacing_lookahead_tr``
> 0 a follower weighs each team mate in Eq. (5) at the pair's closest approach within that
many t_r (:meth:`UsvGuidance._spacing_points`), not at the present distance.

LOS (Section 3): the leader's Eq. (6) attracts it to the lookahead LOS point on the path
(:meth:`usv_guidance.waypoints.WaypointTracker.los_point`), not to the next waypoint, so the
pull depends on the cross-track error and the lookahead distance only, and stays comparable to
the repulsion that must be able to move the leader off its line.

EAW's predicted points (Section 3.2.2): the Z points span Delta s, cut to ``prediction_reach``
times the distance the USV lies ahead of the obstacle along the obstacle's course. A point past
the USV would push it toward the obstacle and cancel the push of the actual position; with the
cut every predicted point lies between the obstacle and the USV, and as the obstacle comes
abeam the series shrinks onto its actual position (EAW tends to AW).

Force to command (Section 3.2.3): "the target orientation of R_i in the next time step is set
consistent with the direction of F_i and the magnitude ||F_i|| is utilized as the control u_i".
Two laws, by ``command_law``:

* ``paper`` (default): the target orientation is the direction psi_F of F_i. The unicycle can
  only accelerate along its heading, so of the control ||F_i|| it applies the component along
  the heading, ||F_i|| cos(psi_F - theta): a vessel whose field points behind it slows down
  while it turns toward the field. Where ||F_i|| is small its direction means little (at
  equilibrium it is rounding noise, and flips from side to side), so the heading is turned only
  the share s = min(1, ||F_i|| / F_a) of the way (F_a = ``heading_authority_mps2``): the heading
  follows F's direction whenever the field is strong, and is held when it vanishes (no chatter):

      e = s ssa(psi_F - theta),  yaw_rate = sat(k_heading e, omega_max),
      a = sat(||F_i|| cos(psi_F - theta), a_max),  speed = sat(v + a dt, [0, v_cap]).

* ``velocity``: F read as an acceleration over the horizon T_f: the target orientation is that
  of v_i + T_f F_i, the acceleration F's component along the heading (the first version's law:
  a backward field only brakes).

Both respect a_max = 20 / t_r and omega_max = 10 / t_r (Section 4.1). The leader's cap is
leader_speed_ratio * v_max, so the followers can close up; the followers' cap is v_max.

Safety guard (beyond the paper, off unless asked): :class:`usv_guidance.guard.SafetyGuard`
checks the command against the tracked obstacles (and the team mates, ``team_radius_m``) and
replaces it only when it would bring the USV inside the guard's radius; the output says what
it did.

Rule-aware mode (beyond the paper, ``GuidanceParams.colregs``, off unless asked): the leader's
reference, the moving obstacles' repulsion radius and the largest heading swing change as
:mod:`usv_guidance.rules.mode` says; with it off every step is the paper's, bit for bit.

Drift (beyond the paper, ``GuidanceParams.drift_window_s``, off unless asked): the own drift
in a current (:mod:`usv_guidance.drift`) enters the guard's rollout, and the rule layer and
the avoiders see the targets in the water's frame; the field itself, which acts on positions,
is unchanged.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Mapping, Optional, Sequence, Set, Tuple, Union

import numpy as np
from usv_guidance import potentials
from usv_guidance.drift import DriftEstimator
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.land import LandField
from usv_guidance.methods.avoid import Avoider, AVOIDERS
from usv_guidance.methods.sbmpc import SbmpcParams
from usv_guidance.methods.vo import VoParams
from usv_guidance.params import GuidanceParams, METHODS
from usv_guidance.path_geometry import PolylineDistance
from usv_guidance.prediction import Motion, ObstacleTrack
from usv_guidance.rules.mode import ModeParams, RuleMode, targets_of
from usv_guidance.rules.supervisor import RuleDecision, Target
from usv_guidance.tracking import KalmanTrack, TRACKERS
from usv_guidance.waypoints import WaypointTracker
from usv_guidance.weights import adaptive_weight, series_weights
from usv_msgs_py.domain import Command, ObstacleObservation, UsvLimits, UsvState, WaypointPath
from usv_msgs_py.geometry import wrap_to_pi

_NS = 1e-9
TIME_ORIGIN_NS = 3_600_000_000_000
"""The core's clock counts seconds from the whole hour [ns since the epoch] before its first
step. Stamps are ns since the epoch (tick 0 is a real date, e.g. 2025-01-01T12:00:00Z), where a
float64 of seconds would keep only ~0.2 us; from the hour a float keeps < 1 ns for days. A node
restarted within the hour keeps the same origin, so its arithmetic is that of the first."""


@dataclass(frozen=True)
class ObstacleTerm:
    """
    The repulsive points of one obstacle as this step used them.

    :ivar obstacle_id: k.
    :ivar distance_m: d_k from the USV [m] (between the hulls for ship-sized obstacles).
    :ivar w_s: the obstacle's adaptive weight (Eq. (2)).
    :ivar points: (Z + 1, 2) for EAW with a prediction, else (1, 2) [m].
    :ivar weights: weight of each point (sums to w_s for AW and EAW; 1 unweighted).
    :ivar clearance_m: the sum of the two hull radii (0: point obstacles, the paper) [m].
    """

    obstacle_id: int
    distance_m: float
    w_s: float
    points: np.ndarray
    weights: np.ndarray
    clearance_m: float = 0.0


@dataclass(frozen=True)
class GuidanceOutput:
    """
    Everything one guidance step computed: the command and its diagnostics.

    Forces are accelerations [m/s^2] in the map frame, already weighted as in Eq. (10).
    ``command`` is what the USV is to apply; ``nominal_command`` the field's own command (they
    differ only where the guard acted); ``guard_state`` one of
    :data:`usv_guidance.guard.GUARD_STATES`.
    """

    command: Command
    w_s: float
    force_inter: Tuple[float, float]
    force_waypoint: Tuple[float, float]
    force_moving: Tuple[float, float]
    force_static: Tuple[float, float]
    force_consensus: Tuple[float, float]
    force_total: Tuple[float, float]
    obstacles: Tuple[ObstacleTerm, ...]
    cross_track_m: float
    waypoint_index: int
    nominal_command: Optional[Command] = None
    guard_state: str = 'off'
    rules: Optional[RuleDecision] = None


class UsvGuidance:
    """
    The stateful guidance of one USV: its obstacle tracks and (leader) its waypoint index.

    The batch runner and ``guidance_node`` both drive this class, one instance per USV.
    """

    def __init__(self, usv_id: int, leader_id: int, limits: UsvLimits, method: str,
                 params: GuidanceParams, path: WaypointPath, dt_s: float,
                 land: Optional[LandField] = None, guard: Optional[GuardParams] = None,
                 clearance: Optional[Mapping[int, float]] = None,
                 mode: Optional[ModeParams] = None, sbmpc: Optional[SbmpcParams] = None,
                 vo: Optional[VoParams] = None,
                 team_clearance: Optional[Mapping[int, float]] = None) -> None:
        """
        Set up the guidance of USV ``usv_id``.

        :param dt_s: the control period [s] over which the acceleration is applied.
        :param guard: the safety guard's parameters, or None for no guard (the paper).
        :param clearance: per obstacle id, the sum of this USV's and the obstacle's hull
            radii [m] (ship-sized obstacles, beyond the paper): d_m of Eq. (2) and rho of
            Eq. (7) become distances between the hulls, the centre distance less it. An
            obstacle not named (or None) is a point, as in the paper.
        :param mode: the rule-aware mode's tunables (used when ``params.colregs``; None: the
            defaults).
        :param sbmpc: SB-MPC's tunables (``method: sbmpc``; None: the defaults).
        :param vo: the velocity obstacle's tunables (``method: vo``; None: the defaults).
        :param team_clearance: per team mate's id, the sum of this USV's and the mate's hull
            radii [m], for the guard's team check (a mate not named, or None: points).
        :raises ValueError: unknown method or non-positive dt.
        """
        if method not in METHODS:
            raise ValueError(f'method must be one of {", ".join(METHODS)}, got {method!r}')
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f'dt_s must be > 0, got {dt_s}')
        self.usv_id = int(usv_id)
        self.leader_id = int(leader_id)
        self.limits = limits
        self.method = method
        self.params = params
        self.dt_s = float(dt_s)
        self.land = land
        self._clearance: Dict[int, float] = {int(k): float(v)
                                             for k, v in (clearance or {}).items()}
        self._team_clearance: Dict[int, float] = {int(k): float(v)
                                                  for k, v in (team_clearance or {}).items()}
        self._tracks: Dict[int, Union[ObstacleTrack, KalmanTrack]] = {}
        self._origin_ns: Optional[int] = None
        self._drift = DriftEstimator(params.drift_window_s) if params.drift_window_s > 0.0 \
            else None
        self.guard: Optional[SafetyGuard] = None
        # The guard's land check drifts with an estimate of its own (land_drift_window_s).
        self._land_drift = DriftEstimator(guard.land_drift_window_s) \
            if guard is not None and guard.land_horizon_s > 0.0 \
            and guard.land_drift_window_s > 0.0 else None
        if guard is not None:
            self.guard = SafetyGuard(guard, limits, params.k_heading,
                                     land.distance if land is not None else None,
                                     land.clearance if land is not None else None)
        self.rules: Optional[RuleMode] = None
        if params.colregs:
            # The cruise speed is the leader's: only the leader has a rule supervisor.
            cruise = limits.v_max_mps * params.leader_speed_ratio
            self.rules = RuleMode(mode or ModeParams(), limits.t_r_s, cruise, self.is_leader)
        self.avoider = Avoider(method, sbmpc or SbmpcParams(), vo or VoParams()) \
            if method in AVOIDERS else None
        self.set_path(path)

    @property
    def is_leader(self) -> bool:
        """Return True for the team's leader R_h."""
        return self.usv_id == self.leader_id

    def set_path(self, path: WaypointPath) -> None:
        """Adopt a (new) planned path; the leader starts again at its first segment."""
        self.path = path
        self._cross_track = PolylineDistance(np.asarray(path.points, dtype=float))
        self.waypoints = WaypointTracker(path, self.params.acceptance_radius_m)

    def _update_tracks(self, detections: Sequence[ObstacleObservation],
                       now_s: float) -> Dict[int, ObstacleObservation]:
        latest: Dict[int, ObstacleObservation] = {}
        for det in detections:
            if not det.is_finite():
                continue
            prev = latest.get(det.obstacle_id)
            if prev is None or det.stamp_ns > prev.stamp_ns:
                latest[det.obstacle_id] = det
        for oid, det in latest.items():
            track = self._tracks.get(oid)
            if track is None:
                p = self.params
                track = self._tracks[oid] = (
                    KalmanTrack(oid, p.prediction_model, p.track_meas_std_m, p.track_accel_std)
                    if p.prediction_model in TRACKERS else ObstacleTrack(oid, p.track_window))
            track.add(self._seconds(det.stamp_ns), det.x, det.y)
        timeout = self.params.track_timeout_s
        for oid in [k for k, tr in self._tracks.items() if now_s - tr.last_time_s > timeout]:
            del self._tracks[oid]
        return latest

    def _obstacle_terms(self, x: float, y: float,
                        latest: Mapping[int, ObstacleObservation]) -> Tuple[ObstacleTerm, ...]:
        p = self.params
        terms = []
        for oid in sorted(latest):
            det = latest[oid]
            m = np.array([det.x, det.y])
            d_k = math.hypot(x - det.x, y - det.y)
            if not d_k <= p.fov_radius_m:  # (NaN too: a position of its own not finite)
                continue
            c = self._clearance.get(oid, 0.0)
            if c:
                d_k = max(d_k - c, 0.0)  # between the hulls
            w_k = adaptive_weight(d_k, self.limits.t_r_s, p.k_w)
            points, weights = m[None, :], np.array([w_k])
            if self.method == 'unweighted' or self.avoider is not None:
                weights = np.ones(len(points))
            elif self.method == 'eaw':
                predicted = self._tracks[oid].predict(self._reach(x, y, oid, p.delta_s_m),
                                                      p.z_points, p.prediction_model)
                if predicted is not None:
                    points = np.vstack([m[None, :], predicted])
                    weights = series_weights(w_k, p.z_points)
            terms.append(ObstacleTerm(oid, d_k, w_k, points, weights, c))
        return tuple(terms)

    def _seconds(self, stamp_ns: int) -> float:
        """Return a stamp [ns since the epoch] as seconds from the core's time origin."""
        return (int(stamp_ns) - self._origin_ns) * _NS

    def _reach(self, x: float, y: float, oid: int, delta_s_m: float) -> float:
        """Return Delta s cut to ``prediction_reach`` x how far the USV lies ahead [m]."""
        m = self._tracks[oid].motion()
        speed = math.hypot(m.vx, m.vy)
        if speed < 1e-2:
            return delta_s_m
        ahead = ((x - m.x) * m.vx + (y - m.y) * m.vy) / speed
        if ahead <= 0.0:
            return delta_s_m
        return min(delta_s_m, self.params.prediction_reach * ahead)

    def step(self, team: Mapping[int, UsvState],
             detections: Sequence[ObstacleObservation]) -> GuidanceOutput:
        """
        Compute this USV's command for the tick of its own state in ``team``.

        :param team: the latest state of every team member, by id (this USV's included).
        :param detections: the moving obstacles this USV detects in its FOV this tick.
        :raises KeyError: this USV's own state is missing from ``team``.
        """
        p = self.params
        me = team[self.usv_id]
        x, y = me.x, me.y
        if self._origin_ns is None:
            self._origin_ns = int(me.stamp_ns) - int(me.stamp_ns) % TIME_ORIGIN_NS
        now_s = self._seconds(me.stamp_ns)
        drift = (0.0, 0.0) if self._drift is None else self._drift.update(
            now_s, me.x, me.y, me.yaw, me.speed)
        land_drift = None if self._land_drift is None else self._land_drift.update(
            now_s, me.x, me.y, me.yaw, me.speed)
        latest = self._update_tracks(detections, now_s)
        terms = self._obstacle_terms(x, y, latest)
        course = decision = None
        near = {t.obstacle_id for t in terms}
        if self.rules is not None and me.is_finite():
            targets = targets_of(self._water_motions(drift), self._clearance)
            course, decision = self._rules_decide(me, team, targets)
            near = self._close_quarters(me, terms, {t.target_id: t for t in targets})
        # (In the rule-aware mode only the terms at close quarters repel, from the paper's
        # d_repel, and weigh the others.)
        w_s = max((t.w_s for t in terms if t.obstacle_id in near), default=0.0)
        outer = 1.0 if self.method == 'unweighted' or self.avoider else 1.0 - w_s

        gi = gw = cons = (0.0, 0.0)
        if self.is_leader:
            self.waypoints.update(x, y)
            wx, wy = self.waypoints.los_point(x, y, p.los_lookahead_m)
            if course is not None:
                wx, wy = self.rules.reference(x, y, course, (wx, wy), p.los_lookahead_m)
            _, gwx, gwy = potentials.waypoint_terms(x, y, wx, wy, p.eta_2)
            gw = (gwx, gwy)
        else:
            # Sorted by id: a batch run and a ROS run sum the terms in the same order, so
            # they agree to the last bit.
            peers = [team[k] for k in sorted(team) if k != self.usv_id and team[k].is_finite()]
            if peers:
                _, gix, giy = potentials.inter_usv_terms(
                    x, y, self._spacing_points(me, peers), p.eta_11, p.eta_12, p.d_ij_m)
                gi = (gix, giy)
            if peers and math.isfinite(me.yaw + me.speed):
                # Eq. (13)'s Laplacian damping: match the team mates' mean velocity (not
                # with a heading or speed of its own that is not finite: no velocity to match;
                # the command law then stops gently).
                mvx = sum(s.speed * math.cos(s.yaw) for s in peers) / len(peers)
                mvy = sum(s.speed * math.sin(s.yaw) for s in peers) / len(peers)
                cons = (-p.k_v * (me.speed * math.cos(me.yaw) - mvx),
                        -p.k_v * (me.speed * math.sin(me.yaw) - mvy))
        gmx = gmy = 0.0
        for term in terms:
            if term.obstacle_id not in near:
                continue
            _, tx, ty = potentials.moving_terms(x, y, term.points.tolist(),
                                                term.weights.tolist(), p.eta_3,
                                                p.repel_radius_m, term.clearance_m)
            gmx += tx
            gmy += ty
        gs = (0.0, 0.0)
        if self.land is not None:
            o = self.land.static_point(x, y)  # (on land: toward the nearest water)
            if o is not None:
                _, gsx, gsy = potentials.static_terms(x, y, (o,), p.eta_4, p.d_io_m)
                gs = (gsx, gsy)
        f_inter = (-outer * gi[0], -outer * gi[1])
        f_wp = (-outer * gw[0], -outer * gw[1])
        f_cons = (outer * cons[0], outer * cons[1])
        f_moving = (-gmx, -gmy)
        f_static = (-gs[0], -gs[1])
        if self.avoider is not None:
            f_moving = (0.0, 0.0)  # the method avoids them (usv_guidance.methods.avoid)
        total = (f_inter[0] + f_wp[0] + f_cons[0] + f_moving[0] + f_static[0],
                 f_inter[1] + f_wp[1] + f_cons[1] + f_moving[1] + f_static[1])
        # The heading is let go past 90 degrees off the path only with land near or a target
        # within close_quarters_m (not for one at close quarters by time alone: the field
        # repels it, but the vessel does not turn round for it).
        free = gs != (0.0, 0.0) or self.rules is None or any(
            t.distance_m < self.rules.params.close_quarters_m for t in terms)
        nominal, error = self._command(me, total, course, free)
        if self.avoider is not None and me.is_finite():
            cap = self.limits.v_max_mps * (p.leader_speed_ratio if self.is_leader else 1.0)
            targets = targets_of(self._water_motions(drift), self._clearance)
            nominal, dpsi = self.avoider.command(me, total, nominal, now_s, targets,
                                                 self.limits, cap, p.k_heading, self.dt_s,
                                                 self.land.distance if self.land else None)
            error = error if dpsi is None else dpsi
        command, state = nominal, 'off'
        if self.guard is not None and me.is_finite():
            # (A state of its own that is not finite has the gentle stop already; the guard
            # cannot roll out from an unknown state.)
            watched = self._watched(x, y, latest, self.guard.params.lookout_m)
            motions = [self._tracks[oid].motion() for oid in watched]
            mates = self._mates(team, drift)
            verdict = self.guard.check(me, nominal, error, motions,
                                       [self._clearance.get(oid, 0.0) for oid in watched],
                                       [m for _, m in mates],
                                       [self._team_clearance.get(k, 0.0) for k, _ in mates],
                                       drift, land_drift)
            command, state = verdict.command, verdict.state
        return GuidanceOutput(
            command=command, w_s=float(w_s), force_inter=f_inter,
            force_waypoint=f_wp, force_moving=f_moving, force_static=f_static,
            force_consensus=f_cons, force_total=total, obstacles=terms,
            cross_track_m=self._cross_track(x, y), waypoint_index=self.waypoints.index,
            nominal_command=nominal, guard_state=state, rules=decision)

    def _spacing_points(self, me: UsvState,
                        peers: Sequence[UsvState]) -> List[Tuple[float, float]]:
        """
        Return the team mates' points Eq. (5) is evaluated at, in the map frame [m].

        The mates' present positions (the paper), or with ``spacing_lookahead_tr`` > 0 each
        mate placed so that its offset from this USV is the pair's offset at their closest
        approach within that many t_r (both at constant velocity; a velocity that is not
        finite, the present positions).
        """
        horizon = self.params.spacing_lookahead_tr * self.limits.t_r_s
        if horizon <= 0.0 or not math.isfinite(me.yaw + me.speed):
            return [(s.x, s.y) for s in peers]
        vx, vy = me.speed * math.cos(me.yaw), me.speed * math.sin(me.yaw)
        out = []
        for s in peers:
            dx, dy = potentials.closest_offset(
                me.x - s.x, me.y - s.y, vx - s.speed * math.cos(s.yaw),
                vy - s.speed * math.sin(s.yaw), horizon)
            out.append((me.x - dx, me.y - dy))
        return out

    def _watched(self, x: float, y: float, latest: Mapping[int, ObstacleObservation],
                 lookout_m: float) -> List[int]:
        """
        Return the ids of the obstacles the guard checks this tick, sorted.

        Those detected this tick within ``lookout_m`` of (x, y), or within the field's d if
        that is larger (centre distances): with ``lookout_m`` 0, exactly the field's terms.
        """
        limit = max(lookout_m, self.params.fov_radius_m)
        return [oid for oid in sorted(latest)
                if math.hypot(x - latest[oid].x, y - latest[oid].y) <= limit]

    def _mates(self, team: Mapping[int, UsvState],
               drift: Tuple[float, float] = (0.0, 0.0)) -> List[Tuple[int, Motion]]:
        """
        Return (id, motion) of the team mates for the guard, by id; none if it skips them.

        A mate's motion is its heading and speed through the water plus the own ``drift``
        [m/s] (the same water): over ground, as the guard's rollout is.
        """
        if self.guard is None or self.guard.params.team_radius_m <= 0.0:
            return []
        return [(k, Motion(s.x, s.y, s.speed * math.cos(s.yaw) + drift[0],
                           s.speed * math.sin(s.yaw) + drift[1], s.yaw_rate))
                for k, s in sorted(team.items()) if k != self.usv_id and s.is_finite()]

    def _water_motions(self, drift: Tuple[float, float]) -> Dict[int, Optional[Motion]]:
        """
        Return the tracked obstacles' motions in the water's frame, by id.

        The tracks are over ground; the rule layer and the avoiders predict the own vessel
        along heading at the log's speed, through the water, so the targets' velocities lose
        the own ``drift`` [m/s]: every relative motion is then the one over ground, and a
        target's course is the one through the same water, nearer its heading than its
        course over ground (Rules 13-15 judge by the heading).
        """
        if drift == (0.0, 0.0):
            return {k: tr.motion() for k, tr in self._tracks.items()}
        return {k: None if m is None else m._replace(vx=m.vx - drift[0], vy=m.vy - drift[1])
                for k, m in ((k, tr.motion()) for k, tr in self._tracks.items())}

    def _close_quarters(self, me: UsvState, terms: Sequence[ObstacleTerm],
                        targets: Mapping[int, Target]) -> Set[int]:
        """Return the ids of the terms the rule-aware mode lets repel (at close quarters)."""
        vx, vy = me.speed * math.cos(me.yaw), me.speed * math.sin(me.yaw)
        return {t.obstacle_id for t in terms if self.rules.at_close_quarters(
            me.x, me.y, vx, vy, t.distance_m, targets.get(t.obstacle_id))}

    def _rules_decide(self, me: UsvState, team: Mapping[int, UsvState],
                      targets: Sequence[Target]) -> Tuple[float, Optional[RuleDecision]]:
        """Return the path's course here [rad] and the leader's rule decision (followers: None)."""
        self.waypoints.update(me.x, me.y)
        (ax, ay), (bx, by) = self.path.points[self.waypoints.index - 1:self.waypoints.index + 1]
        course = math.atan2(by - ay, bx - ax) if (ax, ay) != (bx, by) else me.yaw
        extent = max((math.hypot(s.x - me.x, s.y - me.y) for k, s in team.items()
                      if k != self.usv_id and s.is_finite()), default=0.0)
        lx, ly = self.waypoints.los_point(me.x, me.y, self.params.los_lookahead_m)
        decision = self.rules.decide(me.x, me.y, me.yaw, me.speed, course, targets, extent,
                                     math.atan2(ly - me.y, lx - me.x))
        return course, decision

    def _command(self, me: UsvState, force: Tuple[float, float],
                 course: Optional[float] = None, free: bool = True) -> Tuple[Command, float]:
        """
        Return the command of the force (see the module docstring) and its heading error.

        :param course: rule-aware mode: the path's course here, the heading held within 90
            degrees of it unless ``free`` (None: the paper's law, nothing held).
        """
        p, lim = self.params, self.limits
        cap = lim.v_max_mps * (p.leader_speed_ratio if self.is_leader else 1.0)
        if self.rules is not None and self.is_leader:
            cap *= self.rules.speed_factor
        speed_now = min(max(me.speed, 0.0), cap) if math.isfinite(me.speed) else 0.0
        magnitude = float(math.hypot(force[0], force[1]))
        if not math.isfinite(magnitude) or not math.isfinite(me.yaw):
            # Defensive: a field that overflowed gives a gentle stop, never a NaN command.
            return Command(speed=max(speed_now - lim.a_max * self.dt_s, 0.0), yaw_rate=0.0,
                           stamp_ns=me.stamp_ns), 0.0
        heading = (math.cos(me.yaw), math.sin(me.yaw))
        along = force[0] * heading[0] + force[1] * heading[1]
        if p.command_law == 'paper':
            if magnitude > 0.0:
                psi = math.atan2(force[1], force[0])
                if course is not None:
                    psi = self.rules.limit_heading(psi, course, free)
                full = wrap_to_pi(psi - me.yaw)
                error = min(1.0, magnitude / p.heading_authority_mps2) * full
            else:
                error = 0.0
        else:
            vx = speed_now * heading[0] + p.force_horizon_s * force[0]
            vy = speed_now * heading[1] + p.force_horizon_s * force[1]
            psi = math.atan2(vy, vx)
            if course is not None:
                psi = self.rules.limit_heading(psi, course, free)
            error = wrap_to_pi(psi - me.yaw) if math.hypot(vx, vy) > 1e-9 else 0.0
        yaw_rate = min(max(p.k_heading * error, -lim.w_max), lim.w_max)
        # ||F|| cos(psi_F - theta) is F's component along the heading: the same in both laws.
        accel = min(max(along, -lim.a_max), lim.a_max)
        speed = min(max(speed_now + accel * self.dt_s, 0.0), cap)
        return Command(speed=speed, yaw_rate=yaw_rate, stamp_ns=me.stamp_ns), error
