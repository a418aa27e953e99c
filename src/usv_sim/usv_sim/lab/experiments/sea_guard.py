"""The guard's settings on a hull in usv-sea (domain, horizon, team gap, hold) and its circle."""

import math
from typing import Tuple

from usv_sim.sim.vessels.catalog import spec_of
from usv_sim.sim.vessels.vessel import UNICYCLE


def hull_radius_m(vessel: str) -> float:
    """Return the radius of the circle a vessel's hull sweeps: half its length (0: unicycle)."""
    return 0.0 if vessel == UNICYCLE else 0.5 * spec_of(vessel).length_m


TEAM_RADIUS_M = 5.0
"""The least ``team_radius_m`` of the guard on a hull (0 on the unicycle, the paper's point
team); a longer hull keeps its own half length (:func:`team_radius_on_m`)."""


def team_radius_on_m(vessel: str) -> float:
    """
    Return the guard's ``team_radius_m`` [m] on ``vessel``: 0 on the unicycle.

    On a hull the larger of :data:`TEAM_RADIUS_M` and the hull's own radius (half its
    length), so that two hull circles are kept a hull radius apart: 5 m on the Otter (as
    before), 12.5 m on the 25 m CyberShip II. On the development seed (918) the ship's
    mates touched in 3 of 10 runs at 5 m with the paper's 2 t_r horizon, in 2 of 10 at 5 m
    with :data:`GUARD_HORIZON_S`, and with that horizon in none at 12.5 m and in none at
    15 m (one run short of the goal) (docs/VESSELS.md, "The guard's horizon on a ship").
    Chosen from those runs, then measured on fresh seeds.
    """
    if vessel == UNICYCLE:
        return 0.0
    return max(TEAM_RADIUS_M, hull_radius_m(vessel))


TEAM_HORIZON_TR = 0.1
"""The guard's ``team_horizon_tr`` on a hull: a mate's constant velocity is a forecast only
for as long as the hull takes to turn one radian (t_r / 10, as ``sea_conditions``'
``SPACING_LOOKAHEAD_TR``); over GuardParams' one t_r (274 s on the 25 m CyberShip II) it
foresaw contacts the field was already steering away from, and the guard acted in a third
of the ticks. Chosen from the development seed's runs (918), then measured on fresh ones
(docs/VESSELS.md). Twice that (0.2 t_r) was tried and not kept: fewer contacts on the
development seed, none fewer on a fresh one (docs/VESSELS.md, "A ship's domain")."""

HOLD_TR = 0.1
"""``GuardParams.hold_s`` on a hull, in t_r (0 on the unicycle, the guard as it was): a
maneuver the guard chose is held for t_r / 10, the time the hull takes to turn one radian,
while it stays safe. The field's target heading swings faster than a hull turns, so a
nominal judged safe is not the one the hull sails (on the development seed the 25 m
CyberShip II let the field through on a collision course, the guard passing it, then found
no safe maneuver left). Fixed by that reasoning before any run with it."""


DOMAIN_ABEAM_L = 3.2
"""The guard's radius on a hull, in hull lengths from its centre: the half-width (abeam) of
Fujii and Tanaka's (1971) open-water ship domain, an ellipse of semi-axes 8 L and 3.2 L (as
Liu et al., J. Navigation 69(3), 2016, quote it; 6 L and 1.6 L in narrow waters). The guard
counts gaps between hull circles, so its ``radius_m`` is this less the own half length
(:func:`guard_radius_m`). The open-water figure, not the narrow one, because the obstacle
is an erratic fast craft that keeps no harbour's discipline, and a hull that takes t_r / 10
to turn one radian cannot answer its turn once it comes (docs/VESSELS.md); the narrow
figure (1.6 L) is under the paper's 30 m for every hull here and would change nothing.
Taken from that source after development runs at 80, 100 and 219 m (docs/VESSELS.md, "A
ship's domain"), not fitted to them; then measured on two fresh seeds."""


def guard_radius_m(vessel: str, radius_m: float) -> float:
    """
    Return the guard's ``radius_m`` [m] on ``vessel``: the scenario's, or the ship domain's.

    The larger of the scenario's ``radius_m`` and :data:`DOMAIN_ABEAM_L` hull lengths less
    the own half length: 67.5 m on the 25 m CyberShip II; the Otter (2 m) and the unicycle
    keep the scenario's (the paper's 30 m).
    """
    if vessel == UNICYCLE:
        return radius_m
    return max(radius_m, DOMAIN_ABEAM_L * spec_of(vessel).length_m - hull_radius_m(vessel))


GUARD_HORIZON_S = 150.0
"""On a hull, the guard looks this far ahead at most [s] (``GuardParams.horizon_tr``), and
past it (``cpa_extension_tr``) for a time shortened in the same proportion
(:func:`guard_horizon_tr`). The paper's guard looks 2 t_r ahead, 12 s at the paper's t_r of
6 s and 115 s on the Otter (unchanged here); on the 25 m CyberShip II (t_r 274 s) it was
9 minutes, in which an 8 m/s obstacle's straight-line forecast runs 4.4 km, over twice the
ship's radar range, and every held heading runs 1.3 km, across the harbour's land. On the
development seed (918) the guard then found no safe maneuver in 300 to 1,700 ticks a run
(an emergency, steering for the largest margin) with the obstacle still about 1 km away.
150 s is the prediction horizon of scenario-based MPC for ships (Johansen, Perez and
Cristofaro 2016, as :mod:`usv_guidance.methods.sbmpc` cites it); taken after development
runs at 68 s (0.25 t_r: one collision in 10) and 137 s (docs/VESSELS.md, "The guard's
horizon on a ship"), then measured on fresh seeds."""


def guard_horizon_tr(t_r_s: float, horizon_tr: float,
                     cpa_extension_tr: float) -> Tuple[float, float]:
    """
    Return the guard's ``(horizon_tr, cpa_extension_tr)`` on a hull of response time t_r [s].

    Unchanged where ``horizon_tr`` t_r is at most :data:`GUARD_HORIZON_S`; otherwise both
    scaled by the one factor that brings the horizon to it (the extension keeps its share).
    """
    if horizon_tr * t_r_s <= GUARD_HORIZON_S:
        return horizon_tr, cpa_extension_tr
    k = GUARD_HORIZON_S / (horizon_tr * t_r_s)
    return GUARD_HORIZON_S / t_r_s, cpa_extension_tr * k


LAND_HORIZON_TR = math.pi / 20.0
"""``GuardParams.land_horizon_s`` on a hull with ``usv-sea --land-check on``, in t_r (0 on
the unicycle, and by default: the guard as it was): the time the hull takes to turn a
quarter circle at the paper's omega_max = 10 / t_r, (pi / 2) / (10 / t_r) = 0.157 t_r
(43 s on the 25 m CyberShip II, 9.0 s on the Otter). A hull that heads for a shore clears
it only by turning away from it; a command whose rollout meets land within that turn is
one the hull can no longer take back. Fixed by that reasoning
before any run with it, after the 25 m ship's followers were found sailing across the
harbor's land (docs/VESSELS.md, "Aground")."""


def guard_land_margin_m(vessel: str, land_margin_m: float) -> float:
    """
    Return the guard's ``land_margin_m`` [m] on ``vessel``: the scenario's, from the hull.

    The guard measures land from the centre, so on a hull the scenario's margin (10 m)
    plus the hull's radius keeps it between the hull circle and land: 22.5 m on the 25 m
    CyberShip II, 11 m on the Otter; the unicycle keeps the scenario's.
    """
    return land_margin_m + hull_radius_m(vessel)


LAND_DRIFT_WINDOW_S = 10.0
"""``GuardParams.land_drift_window_s`` on a hull with ``--land-check on`` [s]: the land check's
rollouts drift with the own drift over the last 10 s, not the guidance's minute
(``sea_conditions``' ``DRIFT_WINDOW_S``). On the development seed a 25 m ship that had slowed
in a hard turn slid toward a shore at 0.8-1.3 m/s across its heading for half a minute
(beside the 0.5 m/s current) while the guard judged its turn away clear, and went aground.
10 s, because under ``--noise on``'s GNSS-like error (1.5 m, 20 s) the estimate's error is
then 0.13 m/s per axis (``usv_guidance.drift``), 5.7 m over the ship's 43 s land horizon, a
quarter of its 22.5 m margin. Chosen from that one development run's slide, then measured
on fresh seeds (docs/VESSELS.md, "Aground")."""
