"""How usv-sea makes a paper scenario a vessel's: limits, duration, current, spacing, noise."""

from dataclasses import replace
import functools
import math
from typing import Optional, Sequence, Tuple

import numpy as np
from usv_guidance.metrics import nearest_distances
from usv_guidance.params import GuidanceParams
from usv_guidance.potentials import team_equilibrium
from usv_guidance.tracking import TRACKERS
from usv_msgs_py.domain import UsvLimits
from usv_sim.lab.experiments.sea_guard import (guard_horizon_tr, guard_land_margin_m,
                                               guard_radius_m, HOLD_TR, hull_radius_m,
                                               LAND_DRIFT_WINDOW_S, LAND_HORIZON_TR,
                                               TEAM_HORIZON_TR,
                                               team_radius_on_m)
from usv_sim.sim.runner import check_scenario, scenario_path
from usv_sim.sim.scenario import Scenario, ScenarioError, UsvSpec
from usv_sim.sim.sensing import NavigationConfig
from usv_sim.sim.vessels.catalog import spec_of
from usv_sim.sim.vessels.maneuvers import measured_t_r, turning_circle
from usv_sim.sim.vessels.vessel import UNICYCLE

CRUISE_SHARE = 0.9
"""A hull's top speed in the guidance (v_max): this share of its calm-water top speed."""
DURATION_FACTOR = 2.5
"""A hull's run lasts at least this many times the time its path takes at v_max, over
ground in the run's current (:func:`sail_time_s`)."""
SIDES = {'cross': 90.0, 'head': 180.0, 'follow': 0.0}
"""The current's direction from the route's bearing [deg, clockwise]."""
NOISE = {'navigation': NavigationConfig(position_noise_std_m=1.5, heading_noise_std_rad=0.02,
                                        correlation_time_s=20.0),
         'noise_std_m': 2.0, 'drop_probability': 0.05, 'latency_s': 0.3}
"""The errors of ``--noise on`` (usv-sea's docstring, :mod:`usv_sim.lab.experiments.sea`)."""
SPACING_LOOKAHEAD_TR = 0.1
"""``GuidanceParams.spacing_lookahead_tr`` on a hull (0 on the unicycle, the paper's field).

A follower weighs each team mate at their closest approach within 0.1 t_r, the time the
hull takes to turn one radian at the paper's omega_max = 10 / t_r (the 25 m CyberShip II:
27 s; the Otter: 6 s): a pair that is closing in is held apart by the spacing term while
the hulls can still answer it. Fixed by that reasoning before any run with it; measured in
docs/VESSELS.md."""

DRIFT_WINDOW_S = 60.0
"""``GuidanceParams.drift_window_s`` on a hull or in a current (0 on the unicycle in still
water, the paper's setting): the own drift over the last 60 s of the own track enters the
guard's rollout, and the rule layer and the avoiders see the targets in the water's frame.
60 s because under :data:`NOISE`'s GNSS-like error (1.5 m, 20 s) the estimate's error is
then 0.035 m/s per axis (``usv_guidance.drift``), and a harbor's current changes over
minutes. Fixed by that reasoning before any run with it; measured in docs/VESSELS.md."""

NOISY_TRACKER = 'imm'
"""The guidance's tracker with ``--noise on`` (``GuidanceParams.prediction_model``; its
detection noise ``track_meas_std_m`` the noise's 2 m): the interacting multiple model of
constant velocity and the coordinated turn (``usv_guidance.tracking``), for EAW's prediction
and the guard alike. The paper's cubic fit of 20 detections over 2 s differentiates 2 m of
detection noise into velocity errors of tens of m/s (on the development seed a straight
8 m/s obstacle was estimated at (-31, -6), (29, -6) and (2, 1) m/s within a minute), and a
guard that reads it may judge a maneuver safe against an obstacle it believes stopped. Fixed
by that reasoning (exact detections keep the cubic, which is then exact on a straight line)
before any run with it."""

SHIP_LENGTH_M = 20.0
"""A hull this long or longer carries a ship's radar (:data:`RADAR_RANGE_M`)."""
RADAR_RANGE_M = 1852.0
"""A ship's radar range in ``usv-sea`` [m]: 1 nautical mile, half of what IMO's performance
standard asks of an X-band radar for a 10 m craft without a radar reflector in clutter-free
conditions (MSC.192(79), Table 2: 2 NM, antenna 15 m above the sea), for a harbor's clutter
and a lower antenna. The detection (``sensing.radar_range_m``) and the guard's look-out
(``GuardParams.lookout_m``) reach that far; the field keeps the paper's d. Smaller hulls (the
Otter) keep the paper's d for both. Fixed by that standard before any run with it; why a
ship needs it: docs/VESSELS.md (the 25 m CyberShip II meets an 8 m/s obstacle 13 s after it
enters d)."""


def radar_range_m(vessel: str) -> float:
    """Return a vessel's radar range in ``usv-sea`` [m] (0: the scenario's d)."""
    if vessel == UNICYCLE or spec_of(vessel).length_m < SHIP_LENGTH_M:
        return 0.0
    return RADAR_RANGE_M


SPACINGS = ('paper', 'turning', 'hulls', 'equilibrium')
"""The team's spacing on a hull (``--spacing``, :func:`team_spacing_m`)."""


@functools.lru_cache(maxsize=None)
def equilibrium_spacing_m(n: int, d_ij_m: float, length_m: float, eta_11: float,
                          eta_12: float) -> float:
    """
    Return the smallest d_ij >= ``d_ij_m`` [m] keeping one hull length between the nearest.

    At the field's equilibrium for ``n`` hulls of ``length_m``, the nearest pair keeps one
    hull length of water between its hull circles. The paper's Eq. (5) over all pairs
    settles n > 3 vessels with their nearest pairs closer than d_ij
    (:func:`usv_guidance.potentials.team_equilibrium`): six at 35 m settle 24.9 m apart,
    where two 25 m hulls touch. One hull length is what three 25 m ships at the
    paper's 50 m keep (50 - 25 m): the rule gives three vessels the paper's d_ij exactly and
    six what three keep. Bisection to 0.01 m on the nearest pair, which grows with d_ij.
    Measured (docs/VESSELS.md): six 25 m ships at 79.3 m still touched in 1 of 4
    development runs (the formation breathes about its rest), so it is not the default.
    """
    need = 2.0 * length_m

    def nearest(d: float) -> float:
        _, mates = nearest_distances(team_equilibrium(n, d, eta_11, eta_12), np.empty((0, 2)))
        return float(mates.min())

    if n < 2 or nearest(d_ij_m) >= need - 1e-6:
        return d_ij_m
    lo, hi = d_ij_m, 2.0 * d_ij_m
    while nearest(hi) < need:
        lo, hi = hi, 2.0 * hi
    while hi - lo > 0.01:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if nearest(mid) < need else (lo, mid)
    return hi


@functools.lru_cache(maxsize=None)
def tactical_diameter_m(vessel: str) -> float:
    """Return a hull's tactical diameter [m] (its turning circle, ``usv-characterize``)."""
    return float(turning_circle(vessel)['tactical_diameter_m'])


def team_spacing_m(d_ij_m: float, vessel: str, spacing: str = 'paper', n: int = 3,
                   eta: Optional[Tuple[float, float]] = None) -> float:
    """
    Return the team's spacing d_ij [m] for a scenario's ``d_ij_m`` sailed by ``vessel``.

    ``paper``: the scenario's. ``turning`` (a choice of ours, made before any run with it;
    issue 26 left the remedy open): at least the vessel's tactical diameter plus its length
    (two hull radii), so that a vessel turning toward a team mate from its place in the
    formation has a full turn's transfer of water before the two hull circles touch. The
    paper's 50 m (S1 with six USVs: 35 m) is kept wherever it is the larger, so the unicycle
    and the Otter (19.9 m + 2 m) sail the paper's spacing; the 25 m CyberShip II gets
    70.4 + 25 = 95.4 m. Measured (docs/VESSELS.md, 32 held-out runs): the 25 m ships' hulls
    touched in 6 runs instead of 23, but the wider team was then within 10 m of the obstacle
    in 6 of S1's 16 (none at the paper's spacing): not the default. ``hulls``: the paper's
    d_ij kept between the hull circles, d_ij plus the length (the 25 m CyberShip II: 75 m,
    S1 with six: 60 m), as the obstacles' distances count between hulls. ``equilibrium``:
    :func:`equilibrium_spacing_m` for a team of ``n`` (``eta``: Eq. (5)'s eta_11, eta_12;
    None: GuidanceParams' defaults),
    the paper's d_ij for three vessels and for the Otter, 79.3 m for six 25 m ships.
    """
    if spacing not in SPACINGS:
        raise ValueError(f"unknown spacing {spacing} (known: {', '.join(SPACINGS)})")
    if spacing == 'paper' or vessel == UNICYCLE:
        return d_ij_m
    if spacing == 'hulls':
        return d_ij_m + 2.0 * hull_radius_m(vessel)
    if spacing == 'equilibrium':
        if eta is None:
            eta = (GuidanceParams().eta_11, GuidanceParams().eta_12)
        return equilibrium_spacing_m(n, d_ij_m, 2.0 * hull_radius_m(vessel), *eta)
    return max(d_ij_m, tactical_diameter_m(vessel) + 2.0 * hull_radius_m(vessel))


def _widened(scenario: Scenario, k: float) -> Tuple[UsvSpec, ...]:
    """
    Return the USVs with the formation's start offsets scaled by ``k`` (> 1), or less.

    As far toward ``k`` as the water at the start allows, in tenths of the way from 1 (the
    six-USV S1 does not fit its start at the 25 m ship's spacing): the inter-USV field opens
    the formation out to d_ij from there.
    """
    for j in range(10, -1, -1):
        f = 1.0 + (k - 1.0) * j / 10.0
        usvs = tuple(replace(u, offset_m=(f * u.offset_m[0], f * u.offset_m[1]))
                     for u in scenario.usvs)
        try:
            check_scenario(replace(scenario, usvs=usvs))
        except ScenarioError:
            continue
        return usvs
    return scenario.usvs


def over_ground_speed_mps(v_mps: float, current: Tuple[float, float],
                          direction: Tuple[float, float]) -> float:
    """
    Return the speed over ground [m/s] along a unit ``direction`` (east, north).

    The vessel makes ``v_mps`` through the water and crabs so that its velocity over ground,
    its own plus the ``current`` [m/s] (east, north), lies along the direction:
    u = c.e + sqrt(v^2 - (c x e)^2). 0 when it cannot hold the line or makes no way along
    it (a current across stronger than v, or one from ahead at least v); with the current
    across exactly v it heads straight into it and makes c.e.
    """
    along = current[0] * direction[0] + current[1] * direction[1]
    across = current[0] * direction[1] - current[1] * direction[0]
    if v_mps * v_mps < across * across:
        return 0.0
    return max(along + math.sqrt(v_mps * v_mps - across * across), 0.0)


MAX_STRETCH = 2.0
"""A current lengthens a hull's run at most this many times (:func:`sail_time_s`): a hull
that makes less than half its speed over ground, or none (the 1:70 model CyberShip II at
0.52 m/s in a 0.5 m/s current), is outside what the conditions are meant to show, and its
run would last hours; the 25 m CyberShip II stemming 1 m/s needs 1.76."""


def sail_time_s(points: Sequence[Tuple[float, float]], v_mps: float,
                current: Tuple[float, float]) -> float:
    """
    Return the time [s] a vessel at ``v_mps`` through the water takes along ``points``.

    Segment by segment over ground in the ``current`` [m/s] (east, north;
    :func:`over_ground_speed_mps`), never less than the time through still water (a current
    from astern does not shorten a run) nor more than :data:`MAX_STRETCH` times it.
    """
    water = ground = 0.0
    for (ax, ay), (bx, by) in zip(points, points[1:]):
        length = math.hypot(bx - ax, by - ay)
        if length == 0.0:
            continue
        u = over_ground_speed_mps(v_mps, current, ((bx - ax) / length, (by - ay) / length))
        water += length / v_mps
        ground += length / u if u > 0.0 else math.inf
    return max(water, min(ground, MAX_STRETCH * water))


def route_bearing_deg(scenario: Scenario) -> float:
    """Return the bearing of goal from start [deg, clockwise from north]."""
    (x0, y0), (x1, y1) = scenario.start, scenario.goal
    return math.degrees(math.atan2(x1 - x0, y1 - y0))


def sea_scenario(base: Scenario, vessel: str, current_mps: float, side: str,
                 noise: bool, spacing: str = 'paper',
                 team_radius_m: Optional[float] = None,
                 spacing_lookahead_tr: Optional[float] = None,
                 drift_window_s: Optional[float] = None,
                 radar_m: Optional[float] = None,
                 tracker: Optional[str] = None, land_check: bool = False) -> Scenario:
    """
    Return the paper scenario ``base`` sailed by ``vessel`` in a current, with noise.

    :param spacing: the team's spacing (:func:`team_spacing_m`); a wider one scales the
        formation's offsets and the inter-USV field's d_ij alike.
    :param team_radius_m: the guard's gap to team mates' hulls [m] (None:
        :func:`team_radius_on_m`: at least :data:`TEAM_RADIUS_M` on a hull, 0 on the
        unicycle).
    :param spacing_lookahead_tr: the followers' look-ahead of the spacing term, in t_r
        (None: :data:`SPACING_LOOKAHEAD_TR` on a hull, the scenario's on the unicycle).
    :param drift_window_s: the window of the own drift's estimate [s] (None:
        :data:`DRIFT_WINDOW_S` on a hull or in a current, the scenario's otherwise).
    :param radar_m: the radar's range and the guard's look-out [m] (None:
        :func:`radar_range_m`; 0: the scenario's d).
    :param tracker: the guidance's ``prediction_model`` (None: :data:`NOISY_TRACKER` with
        noise on, the scenario's otherwise).
    :param land_check: on a hull, the guard also judges every command against land over a
        quarter turn (``sea_guard.LAND_HORIZON_TR``, ``LAND_DRIFT_WINDOW_S``,
        :func:`~usv_sim.lab.experiments.sea_guard.guard_land_margin_m`); off by default
        (measured: less time on land, more hull contacts; docs/VESSELS.md, "Aground").
    """
    usvs, duration, guidance = base.usvs, base.duration_s, base.guidance
    d_ij = team_spacing_m(guidance.d_ij_m, vessel, spacing, len(base.usvs),
                          (guidance.eta_11, guidance.eta_12))
    if d_ij != guidance.d_ij_m:
        guidance = replace(guidance, d_ij_m=d_ij)
        usvs = _widened(replace(base, guidance=guidance), d_ij / base.guidance.d_ij_m)
    if spacing_lookahead_tr is None and vessel != UNICYCLE:
        spacing_lookahead_tr = SPACING_LOOKAHEAD_TR
    if spacing_lookahead_tr is not None:
        guidance = replace(guidance, spacing_lookahead_tr=float(spacing_lookahead_tr))
    if drift_window_s is None and (vessel != UNICYCLE or current_mps != 0.0):
        drift_window_s = DRIFT_WINDOW_S
    if drift_window_s is not None:
        guidance = replace(guidance, drift_window_s=float(drift_window_s))
    direction = math.radians(route_bearing_deg(base) + SIDES[side])
    current = (current_mps * math.sin(direction), current_mps * math.cos(direction))
    if vessel != UNICYCLE:
        v_max = min(max(u.limits.v_max_mps for u in usvs),
                    CRUISE_SHARE * spec_of(vessel).v_max_mps)
        t_r = measured_t_r(vessel)
        radius = hull_radius_m(vessel)
        usvs = tuple(replace(u, vessel=vessel, limits=UsvLimits(t_r, v_max),
                             hull_radius_m=max(u.hull_radius_m, radius)) for u in usvs)
        sail = sail_time_s(scenario_path(base).points, v_max, current)
        duration = max(duration, DURATION_FACTOR * sail)
    sensing, navigation = base.sensing, base.navigation
    if tracker is None and noise:
        tracker = NOISY_TRACKER
    if tracker is not None and tracker != guidance.prediction_model:
        guidance = replace(guidance, prediction_model=tracker)
        if tracker in TRACKERS and noise:
            guidance = replace(guidance, track_meas_std_m=NOISE['noise_std_m'])
    if noise:
        navigation = NOISE['navigation']
        sensing = replace(sensing, noise_std_m=NOISE['noise_std_m'],
                          drop_probability=NOISE['drop_probability'],
                          latency_s=NOISE['latency_s'])
    name = f'{base.name}-{vessel}-{current_mps:g}{side if current_mps else ""}' \
           f'-{"noise" if noise else "exact"}'
    if d_ij != base.guidance.d_ij_m:
        name += f'-dij{d_ij:.0f}'
    if land_check and vessel != UNICYCLE:
        name += '-land'
    if team_radius_m is None:
        team_radius_m = team_radius_on_m(vessel)
    guard = replace(base.guard_params, team_radius_m=float(team_radius_m))
    radar = radar_range_m(vessel) if radar_m is None else float(radar_m)
    if radar > 0.0:
        sensing = replace(sensing, radar_range_m=radar)
        guard = replace(guard, lookout_m=radar)
    if vessel != UNICYCLE and team_radius_m > 0.0:
        guard = replace(guard, team_horizon_tr=TEAM_HORIZON_TR)
    if vessel != UNICYCLE:
        horizon_tr, extension_tr = guard_horizon_tr(t_r, guard.horizon_tr,  # t_r from above
                                                    guard.cpa_extension_tr)
        guard = replace(guard, hold_s=HOLD_TR * t_r, horizon_tr=horizon_tr,
                        cpa_extension_tr=extension_tr,
                        radius_m=guard_radius_m(vessel, guard.radius_m))
        if land_check:
            guard = replace(guard, land_horizon_s=LAND_HORIZON_TR * t_r,
                            land_drift_window_s=LAND_DRIFT_WINDOW_S,
                            land_margin_m=guard_land_margin_m(vessel, guard.land_margin_m))
    return replace(base, name=name, usvs=usvs, duration_s=duration, current_mps=current,
                   sensing=sensing, navigation=navigation, guidance=guidance,
                   guard_params=guard)
