"""
A last-resort safety guard between guidance and the vessel (beyond the paper).

The potential field is a guidance law, not a guarantee: a fast vessel that swerves late can
still get through it. The guard checks every command the field gives against the detected
moving obstacles and replaces it only when it must.

Method: a sampled search over the reachable maneuvers (a dynamic-window / velocity-obstacle
style check by forward simulation), chosen over a control barrier function because the
unicycle with rate limits has no closed-form safe set around a turning obstacle, and over a
pure velocity obstacle because the USV cannot change its velocity at once (a_max = 20 / t_r,
omega_max = 10 / t_r) and the obstacle may be turning. Every tick, when an obstacle is tracked:

1. Each tracked obstacle is predicted over the horizon H = ``horizon_tr`` t_r under two
   hypotheses, constant velocity and constant turn rate (both from its track's fit).
2. A maneuver is (heading change dpsi, target speed v): the USV turns toward theta + dpsi at
   its full turn rate omega_max and changes speed toward v at a_max, both held to H. The
   nominal maneuver is the one the field commands (its target heading change and speed).
   In a current the rollout drifts with the own drift estimate (``drift``), so it is over
   ground, as the tracks are.
3. A maneuver is safe when, over H, it keeps every obstacle (each hypothesis) at least
   ``radius_m`` away, or, for an obstacle already closer than that, at least
   ``inside_ratio`` of the present distance (it must not close in further), and keeps
   ``land_margin_m`` from land (with ``land_horizon_s`` > 0, over that time only, and the
   nominal maneuver too: below). Past H, both are extrapolated at their final velocities for
   another ``cpa_extension_tr`` t_r and the closest point of approach counts too: without
   it, slowing down would look safe merely because it pushes the encounter past the horizon.
   Team mates count too when ``team_radius_m`` > 0 (beyond the paper's field, whose spacing
   term alone does not keep hulls that turn slowly apart): each is predicted at constant
   velocity from its reported heading and speed (its turn rate is the field's command of the
   moment, not a maneuver it holds) over ``team_horizon_tr`` t_r, without the extension, and
   kept ``team_radius_m`` off between the hull circles, with the same ``inside_ratio`` rule.
4. If the nominal maneuver is safe the command passes unchanged (the guard never acts when
   nothing is near). Otherwise the guard takes the safe maneuver of least cost
   |dpsi - dpsi_nom| / pi + |v - v_nom| / v_max, plus ``port_penalty`` for a turn to port, so
   where both sides are safe it gives way to starboard (COLREGs Rules 14 and 15: alter course
   to starboard in head-on and crossing situations). If no maneuver is safe it takes the one
   that keeps the largest distance (an emergency, reported as such).

Land (``land_horizon_s`` > 0, beyond the guard as it was, for hulls that turn slowly): the
field's Eq. (8) repels land only within d_io, and a hull that needs more water than that to
turn away from a shore sails onto it (the simulator has no grounding; once the hull is on a
land cell Eq. (8)'s nearest land point is its own cell and the field no longer pushes it
off). Then every maneuver, the nominal and the held one included, is also judged against the
map over its first ``land_horizon_s``: safe when its centre keeps ``land_margin_m`` from land
(the signed distance of ``LandField.clearance``) or, already closer, comes no closer than it
is now. Where no maneuver is safe, the emergency maneuver is, of those clear of land, the
one of the largest margin to the obstacles and mates, or, where none is clear of land, the
one that comes least close to it: land first, because a hull on land is aground for
certain, while the obstacles' margins are a domain around a prediction (on the 25 m ship,
emergencies that weighed both alike sailed onto land for lack of a mate's gap). With land
only near and nothing tracked, the guard runs for land alone.

The command of a maneuver is its first step: yaw rate sat(k_heading dpsi, omega_max) and the
target speed v (the dynamics limit the acceleration). Angles are counter-clockwise (REP 103),
so starboard is dpsi < 0.
"""

from dataclasses import dataclass, fields
import math
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
from usv_guidance.prediction import arc_points, Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_msgs_py.geometry import wrap_to_pi

GUARD_STATES = ('off', 'pass', 'safe', 'emergency')
"""What the guard did in a tick: not asked, let the command pass, replaced it by a safe one,
or replaced it by the least unsafe one (no safe maneuver existed)."""


@dataclass(frozen=True)
class GuardParams:
    """
    Tunables of the safety guard.

    :ivar radius_m: safety radius kept from every moving obstacle [m] (collision: 10 m).
    :ivar horizon_tr: prediction horizon, in units of the USV's t_r.
    :ivar cpa_extension_tr: past the horizon, the closest approach at constant velocities is
        looked for over this many t_r more.
    :ivar step_s: time step of the forward simulation [s].
    :ivar heading_span_deg: maneuvers turn up to this much to either side [deg].
    :ivar heading_step_deg: spacing of the sampled heading changes [deg].
    :ivar speed_levels: target speeds sampled evenly in [0, v_max] (>= 2).
    :ivar port_penalty: extra cost of a turn to port (a preference for starboard).
    :ivar inside_ratio: inside the radius, a safe maneuver keeps this share of the present
        distance.
    :ivar land_margin_m: a maneuver must keep this far from land over the horizon [m]
        (centre distance; a hull's radius is the caller's to add).
    :ivar land_horizon_s: with > 0, land is judged over this long [s] only, for every
        maneuver including the nominal one (module docstring); 0 (the default): the guard as
        it was, land checked over the whole horizon for the replacing maneuvers only. A hull
        that cannot clear a shore within its quarter turn is too late; ``usv-sea
        --land-check on`` sets that time on a hull (off by default there too: it kept the
        25 m ships off land, and their hulls touched more often; docs/VESSELS.md,
        "Aground").
    :ivar land_drift_window_s: with > 0 (and ``land_horizon_s`` > 0), the land check's
        rollouts drift with the guidance's second own-drift estimate over this window [s]
        (``check``'s ``land_drift``) instead of the rollouts' ``drift``: a hull that slowed in
        a hard turn slides sideways for tens of seconds (the 25 m CyberShip II at 1.3 m/s),
        which an estimate over a minute averages away; 0 (the default): the same drift.
    :ivar team_radius_m: the gap kept between this USV's hull circle and a team mate's [m];
        0 (the default) leaves team mates to the field, as the paper does. Off by default
        because on the paper's agile point teams it does harm (docs/VESSELS.md, "A guard that
        counts team mates": the guard then acts ten times as often and the followers close
        to the radius, as its held maneuvers overrule the field's spacing); ``usv-sea`` sets
        it on hulls, whose slow turns the field alone does not keep apart (the hull's half
        length, at least 5 m: 12.5 m on the 25 m CyberShip II).
    :ivar team_horizon_tr: team mates are predicted over this many t_r (> 0; past
        ``horizon_tr``, the whole horizon): the field keeps re-steering them, so a long
        straight-line forecast of a mate is a false alarm more often than a warning.
    :ivar lookout_m: the guard checks every obstacle detected within this range of the USV
        [m] (centre distance), or within the field's d if that is larger; 0 (the default):
        within d, what the field sees. A hull that turns slowly needs warning from farther
        than the paper's d (docs/VESSELS.md: the 25 m CyberShip II meets an 8 m/s obstacle
        13 s after it enters d = 130 m); ``usv-sea`` sets its radar's range on a ship.
    :ivar hold_s: once the guard has replaced the command, it keeps steering for the heading
        (in the map frame) and speed of the maneuver it chose for this long [s] while that
        maneuver stays safe, instead of judging the field's next target afresh; 0 (the
        default): judged afresh every tick. A slow hull never executes the field's target
        heading of the moment (it takes t_r / 10 to turn one radian, and the target swings
        meanwhile), so a nominal maneuver judged safe is not the one sailed; ``usv-sea``
        sets t_r / 10 on a hull.
    """

    radius_m: float = 30.0
    horizon_tr: float = 2.0
    cpa_extension_tr: float = 1.0
    step_s: float = 0.5
    heading_span_deg: float = 120.0
    heading_step_deg: float = 15.0
    speed_levels: int = 4
    port_penalty: float = 0.25
    inside_ratio: float = 0.95
    land_margin_m: float = 10.0
    team_radius_m: float = 0.0
    team_horizon_tr: float = 1.0
    lookout_m: float = 0.0
    hold_s: float = 0.0
    land_horizon_s: float = 0.0
    land_drift_window_s: float = 0.0

    def __post_init__(self) -> None:
        """Refuse values out of range, naming the field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f'{f.name} must be a finite number, got {value!r}')
        for name in ('radius_m', 'horizon_tr', 'step_s', 'heading_span_deg',
                     'heading_step_deg', 'team_horizon_tr'):
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        if int(self.speed_levels) != self.speed_levels or self.speed_levels < 2:
            raise ValueError(f'speed_levels must be an integer >= 2, got {self.speed_levels}')
        for name in ('port_penalty', 'land_margin_m', 'cpa_extension_tr', 'team_radius_m',
                     'lookout_m', 'hold_s', 'land_horizon_s', 'land_drift_window_s'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        if not 0.0 < self.inside_ratio <= 1.0:
            raise ValueError(f'inside_ratio must be in (0, 1], got {self.inside_ratio}')


@dataclass(frozen=True)
class GuardResult:
    """
    The guard's verdict on one command.

    :ivar command: the command to apply.
    :ivar state: one of :data:`GUARD_STATES`.
    :ivar predicted_min_m: the nominal maneuver's closest predicted approach [m] to any
        motion checked (obstacles, and team mates when counted), the horizon and its
        extension (inf when nothing is checked).
    """

    command: Command
    state: str
    predicted_min_m: float


class SafetyGuard:
    """The guard of one USV; see the module docstring."""

    def __init__(self, params: GuardParams, limits: UsvLimits, k_heading: float,
                 land_distance: Optional[Callable[[float, float], float]] = None,
                 land_clearance: Optional[Callable[[np.ndarray], np.ndarray]] = None) -> None:
        """
        Set up the maneuver grid for one USV.

        :param k_heading: the guidance's heading gain [1/s] (yaw rate = k_heading * error).
        :param land_distance: distance [m] from a point to the nearest land, or None.
        :param land_clearance: the signed distance [m] of points (K, 2) from land
            (``LandField.clearance``), for ``land_horizon_s`` > 0; None: no land check there.
        """
        self.params = params
        self.limits = limits
        self.k_heading = float(k_heading)
        self.land_distance = land_distance
        self.land_clearance = land_clearance if params.land_horizon_s > 0.0 else None
        span = math.radians(params.heading_span_deg)
        n_h = int(math.floor(span / math.radians(params.heading_step_deg) + 1e-9))
        headings = math.radians(params.heading_step_deg) * np.arange(-n_h, n_h + 1)
        speeds = np.linspace(0.0, limits.v_max_mps, int(params.speed_levels))
        dpsi, v = np.meshgrid(headings, speeds, indexing='ij')
        self.dpsi = dpsi.ravel()
        self.speeds = v.ravel()
        steps = max(1, int(math.ceil(params.horizon_tr * limits.t_r_s / params.step_s)))
        self.times = params.step_s * np.arange(1, steps + 1)
        # The rollout's samples judged against land (land_horizon_s > 0): every other one
        # within it, as _clear_of_land's, and at least the first.
        n_land = int(np.count_nonzero(self.times <= params.land_horizon_s + 1e-9))
        self._land_steps = np.arange(0, max(n_land, 1), 2)
        # The maneuver held (hold_s > 0): its heading in the map frame [rad], its speed
        # [m/s] and the stamp it is held until [ns].
        self._held: Optional[Tuple[float, float, int]] = None

    def rollout(self, me: UsvState, dpsi: np.ndarray, speed: np.ndarray,
                drift: Tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """
        Return the positions (K, T, 2) [m] of K maneuvers at the horizon's times.

        The heading moves toward theta + dpsi at omega_max, the speed toward ``speed`` at
        a_max; positions by the midpoint rule over ``step_s``, plus ``drift`` [m/s] (east,
        north: the own drift over ground, ``usv_guidance.drift``) times the time.
        :meth:`final_velocity` gives the velocity at the horizon's end.
        """
        lim, dt = self.limits, self.params.step_s
        t_mid = self.times - 0.5 * dt
        dpsi = np.asarray(dpsi, dtype=float)[:, None]
        dv = (np.asarray(speed, dtype=float) - max(me.speed, 0.0))[:, None]
        psi = me.yaw + np.clip(dpsi, -lim.w_max * t_mid, lim.w_max * t_mid)
        vel = max(me.speed, 0.0) + np.clip(dv, -lim.a_max * t_mid, lim.a_max * t_mid)
        out = np.empty(psi.shape + (2,))
        out[..., 0] = me.x + np.cumsum(vel * np.cos(psi) * dt, axis=1)
        out[..., 1] = me.y + np.cumsum(vel * np.sin(psi) * dt, axis=1)
        if drift != (0.0, 0.0):
            out[..., 0] += drift[0] * self.times
            out[..., 1] += drift[1] * self.times
        return out

    def final_velocity(self, me: UsvState, dpsi: np.ndarray, speed: np.ndarray,
                       drift: Tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Return the velocity (K, 2) [m/s] of K maneuvers at the horizon's end (over ground)."""
        lim, t = self.limits, float(self.times[-1])
        psi = me.yaw + np.clip(np.asarray(dpsi, dtype=float), -lim.w_max * t, lim.w_max * t)
        dv = np.asarray(speed, dtype=float) - max(me.speed, 0.0)
        vel = max(me.speed, 0.0) + np.clip(dv, -lim.a_max * t, lim.a_max * t)
        return np.stack([vel * np.cos(psi) + drift[0], vel * np.sin(psi) + drift[1]], axis=1)

    def obstacle_paths(self, motions: Sequence[Motion]) -> Tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray]:
        """
        Return the obstacles' predicted positions, final velocities and owners.

        Shapes (H, T, 2), (H, 2) and (H,), one row per hypothesis: constant velocity for every
        obstacle, and constant turn rate for a turning one.
        """
        t = self.times
        paths, final, owner = [], [], []
        for j, m in enumerate(motions):
            paths.append(np.stack([m.x + m.vx * t, m.y + m.vy * t], axis=1))
            final.append((m.vx, m.vy))
            owner.append(j)
            speed = math.hypot(m.vx, m.vy)
            if abs(m.turn_rate) > 1e-6 and speed > 1e-6:
                course = math.atan2(m.vy, m.vx)
                paths.append(arc_points(m.x, m.y, course, m.turn_rate, speed, speed * t))
                end = course + m.turn_rate * t[-1]
                final.append((speed * math.cos(end), speed * math.sin(end)))
                owner.append(j)
        return (np.asarray(paths).reshape(-1, len(t), 2), np.asarray(final).reshape(-1, 2),
                np.asarray(owner, dtype=int))

    def land_slack(self, me: UsvState, paths: np.ndarray,
                   shift: Tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """
        Return each rollout's (K, T, 2) margin to land [m] (>= 0: clear), (K,).

        Its centre's least signed distance from land over the first ``land_horizon_s``,
        less ``land_margin_m``, or, where the USV is already closer than that, less its
        present distance (it must come no closer). ``shift`` [m/s] is added to the paths'
        drift (the land check's own, less the rollouts'). inf without a land check.
        """
        if self.land_clearance is None:
            return np.full(len(paths), math.inf)
        t = self.times[self._land_steps][None, :, None]
        pts = paths[:, self._land_steps, :] + np.asarray(shift, dtype=float) * t
        ahead = np.asarray(self.land_clearance(pts.reshape(-1, 2)), float).reshape(
            pts.shape[:2]).min(axis=1)
        now = float(np.asarray(self.land_clearance(np.array([[me.x, me.y]])))[0])
        return ahead - min(self.params.land_margin_m, now)

    def _clear_of_land(self, path: np.ndarray) -> bool:
        if self.land_distance is None:
            return True
        margin = self.params.land_margin_m
        return all(self.land_distance(float(x), float(y)) >= margin for x, y in path[::2])

    def check(self, me: UsvState, nominal: Command, nominal_dpsi: float,
              motions: Sequence[Motion],
              clearance: Optional[Sequence[float]] = None,
              team: Sequence[Motion] = (),
              team_clearance: Optional[Sequence[float]] = None,
              drift: Tuple[float, float] = (0.0, 0.0),
              land_drift: Optional[Tuple[float, float]] = None) -> GuardResult:
        """
        Return the command to apply instead of ``nominal`` (or ``nominal`` itself).

        :param nominal_dpsi: the heading change [rad] the guidance steers toward.
        :param motions: the tracked obstacles' motions (empty: nothing to check).
        :param clearance: per motion, the sum of the two hull radii [m] (ship-sized
            obstacles): ``radius_m`` is then kept between the hulls, centre distance less
            the clearance. None or 0: point obstacles, the guard as it was.
        :param team: the team mates' motions (ignored when ``team_radius_m`` is 0).
        :param team_clearance: per team mate, the sum of the two hull radii [m] (None: 0).
        :param drift: the own drift over ground [m/s] (east, north; ``usv_guidance.drift``),
            added to every maneuver's rollout: ``motions`` are over ground, as the radar
            tracks them, and ``team`` is given over ground too (the mates' heading and speed
            plus the same drift). (0, 0): predictions along heading at the log's speed.
        :param land_drift: the own drift [m/s] the land check's rollouts take instead
            (``land_drift_window_s``); None: ``drift``.
        """
        p, lim = self.params, self.limits
        if p.team_radius_m <= 0.0:
            team = ()
        if not motions and not team and self.land_clearance is None:
            return GuardResult(nominal, 'pass', math.inf)
        c = np.concatenate([
            np.zeros(len(motions)) if clearance is None else np.asarray(clearance, float),
            np.zeros(len(team)) if team_clearance is None else np.asarray(team_clearance,
                                                                          float)])
        radius = np.array([p.radius_m] * len(motions) + [p.team_radius_m] * len(team))
        n_obstacles = len(motions)
        motions = list(motions) + [m._replace(turn_rate=0.0) for m in team]
        obstacles, ob_vel, owner = self.obstacle_paths(motions)
        now = np.array([math.hypot(m.x - me.x, m.y - me.y) for m in motions]) - c
        need = c[owner] + np.minimum(radius[owner], p.inside_ratio * now[owner])
        t_ext = p.cpa_extension_tr * lim.t_r_s
        # Team rows: only the times within team_horizon_tr, and no extension past them.
        mate = owner >= n_obstacles
        late = mate[:, None] & (self.times[None, :] > p.team_horizon_tr * lim.t_r_s)

        def margins(dpsi: np.ndarray,
                    speed: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
            # (K, T, 2) vs (H, T, 2): the worst (distance - need) over hypotheses and times.
            paths = self.rollout(me, dpsi, speed, drift)
            if not len(obstacles):  # land alone (land_horizon_s > 0)
                inf = np.full(len(paths), math.inf)
                return inf, inf, paths
            d = np.hypot(paths[:, None, :, 0] - obstacles[None, :, :, 0],
                         paths[:, None, :, 1] - obstacles[None, :, :, 1])
            d = (np.where(late[None], math.inf, d) if mate.any() else d).min(axis=2)
            # Past the horizon: closest approach at constant velocities within t_ext.
            r = paths[:, None, -1, :] - obstacles[None, :, -1, :]
            v = self.final_velocity(me, dpsi, speed, drift)[:, None, :] - ob_vel[None, :, :]
            vv = np.maximum(np.einsum('khj,khj->kh', v, v), 1e-12)
            t_cpa = np.clip(-np.einsum('khj,khj->kh', r, v) / vv, 0.0, t_ext)
            past = np.hypot(*(r + v * t_cpa[..., None]).transpose(2, 0, 1))
            d = np.minimum(d, np.where(mate[None], math.inf, past))
            return (d - need[None, :]).min(axis=1), d.min(axis=1), paths

        v_nom = min(max(nominal.speed, 0.0), lim.v_max_mps)
        dpsi_nom = float(nominal_dpsi) if math.isfinite(nominal_dpsi) else 0.0
        nom_margin, nom_min, nom_path = margins(np.array([dpsi_nom]), np.array([v_nom]))
        by_horizon = self.land_clearance is not None  # land over land_horizon_s, for all
        shift = (0.0, 0.0) if land_drift is None else (land_drift[0] - drift[0],
                                                       land_drift[1] - drift[1])
        held = self._held
        if held is not None and me.stamp_ns <= held[2]:
            # The maneuver chosen last, kept while it is safe and clear of land.
            dpsi_held = np.array([wrap_to_pi(held[0] - me.yaw)])
            h_margin, _, h_path = margins(dpsi_held, np.array([held[1]]))
            clear = self.land_slack(me, h_path, shift)[0] >= 0.0 if by_horizon \
                else self._clear_of_land(h_path[0])
            if h_margin[0] >= 0.0 and clear:
                return GuardResult(self._steer(me, float(dpsi_held[0]), held[1]), 'safe',
                                   float(nom_min[0]))
        self._held = None
        if nom_margin[0] >= 0.0 and (not by_horizon
                                     or self.land_slack(me, nom_path, shift)[0] >= 0.0):
            return GuardResult(nominal, 'pass', float(nom_min[0]))
        margin, _, paths = margins(self.dpsi, self.speeds)
        cost = (np.abs(self.dpsi - dpsi_nom) / math.pi + np.abs(self.speeds - v_nom)
                / lim.v_max_mps + p.port_penalty * (self.dpsi > 1e-9))
        slack = self.land_slack(me, paths, shift) if by_horizon else None
        for k in np.argsort(cost, kind='stable'):
            if margin[k] < 0.0:
                continue
            if slack[k] >= 0.0 if by_horizon else self._clear_of_land(paths[k]):
                if p.hold_s > 0.0:
                    self._held = (me.yaw + float(self.dpsi[k]), float(self.speeds[k]),
                                  me.stamp_ns + int(round(p.hold_s * 1e9)))
                return GuardResult(self._command(me, k), 'safe', float(nom_min[0]))
        if slack is None:
            k = int(np.argmax(margin))
        elif (slack >= 0.0).any():  # land first: of the maneuvers clear of it, the safest
            k = int(np.argmax(np.where(slack >= 0.0, margin, -math.inf)))
        else:  # none clear of land: the one that comes least close (or least deep)
            k = int(np.argmax(slack))
        return GuardResult(self._command(me, k), 'emergency', float(nom_min[0]))

    def _command(self, me: UsvState, k: int) -> Command:
        return self._steer(me, float(self.dpsi[k]), float(self.speeds[k]))

    def _steer(self, me: UsvState, dpsi: float, speed: float) -> Command:
        lim = self.limits
        yaw_rate = min(max(self.k_heading * dpsi, -lim.w_max), lim.w_max)
        return Command(speed=speed, yaw_rate=yaw_rate, stamp_ns=me.stamp_ns)
