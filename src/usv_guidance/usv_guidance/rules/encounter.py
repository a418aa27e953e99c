"""
COLREGs encounter classification of a tracked target, with hysteresis (Rules 13-15, 17).

The geometry is trafficgen's (DNV's generator of the standard encounter set,
``trafficgen.encounter.determine_colreg``, with its ``encounter_settings.json``), so the
guidance and the scorecard's source agree on what a situation is. Two relative bearings,
both measured clockwise in degrees as a mariner reads them (the project's angles are REP 103,
counter-clockwise: they are converted here):

* beta: the target seen from the own ship, from its bow (+ starboard);
* alpha: the own ship seen from the target, from the target's bow (+ the target's starboard).

Sectors (THETA13 = 67.5 deg: 22.5 deg abaft the beam seen from ahead; THETA14 = THETA15_CRIT
= 5 deg; ASTERN = (112.5, 247.5) deg: more than 22.5 deg abaft the beam):

* ``overtaking-stand-on`` (being overtaken): beta in ASTERN and |alpha| <= THETA13;
* ``overtaking-give-way`` (overtaking): alpha in ASTERN and |beta| <= THETA13;
* ``head-on``: |beta| <= THETA14 and |alpha| <= THETA14;
* ``crossing-give-way``: beta in (0, 112.5) and alpha in (-112.5, THETA15_CRIT];
* ``crossing-stand-on``: alpha in (0, 112.5) and beta in (-112.5, THETA15_CRIT];
* otherwise ``none``. The rules are tried in this order (trafficgen's), within 0.001 rad.

Hysteresis (:class:`EncounterTracker`): a situation is judged when the risk of collision
appears and keeps its type until it is over (the roles of Rules 13-17 do not swap while two
vessels are in one encounter; Rule 13(d): "any subsequent alteration of the bearing ... shall
not make the overtaking vessel a crossing vessel"). Before that a new type replaces the one
held only well inside its sector, so a target on a
boundary does not flip from tick to tick: it must hold for every bearing within ``margin_deg``
of the measured ones (:func:`classify_robust`).
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Optional

TYPES = ('head-on', 'crossing-give-way', 'crossing-stand-on', 'overtaking-give-way',
         'overtaking-stand-on', 'none')
GIVE_WAY = ('head-on', 'crossing-give-way', 'overtaking-give-way')
STAND_ON = ('crossing-stand-on', 'overtaking-stand-on')

THETA13_DEG = 67.5
"""Rule 13's 'coming up with' tolerance: 22.5 deg abaft the beam, seen from ahead [deg]."""
THETA14_DEG = 5.0
"""Rule 14's 'reciprocal or nearly reciprocal' tolerance on both bearings [deg]."""
THETA15_CRIT_DEG = 5.0
"""The crossing aspect limit of trafficgen's classification [deg]."""
ASTERN_DEG = (112.5, 247.5)
"""More than 22.5 deg abaft the beam (Rule 13(b)) [deg]."""
LIMIT_DEG = math.degrees(0.001)
"""trafficgen's tolerance on its inequalities (0.001 rad) [deg]."""


def _signed(deg: float) -> float:
    """Return an angle in (-180, 180] [deg]."""
    d = math.fmod(deg, 360.0)
    if d > 180.0:
        d -= 360.0
    elif d <= -180.0:
        d += 360.0
    return d


def relative_bearings(own_x: float, own_y: float, own_yaw: float, target_x: float,
                      target_y: float, target_course: float) -> tuple:
    """
    Return (beta, alpha) [deg], both clockwise in (-180, 180] (see the module docstring).

    Positions [m] in the map frame; ``own_yaw`` and ``target_course`` REP 103 [rad].
    """
    to_target = math.atan2(target_y - own_y, target_x - own_x)
    beta = _signed(-math.degrees(to_target - own_yaw))
    alpha = _signed(-math.degrees(to_target + math.pi - target_course))
    return beta, alpha


def classify(beta_deg: float, alpha_deg: float) -> str:
    """Return the encounter type of the bearings (trafficgen's rules, module docstring)."""
    b, a = _signed(beta_deg), _signed(alpha_deg)
    b360, a360 = b % 360.0, a % 360.0
    lim = LIMIT_DEG
    lo, hi = ASTERN_DEG
    if lo < b360 < hi and abs(a) <= THETA13_DEG + lim:
        return 'overtaking-stand-on'
    if lo < a360 < hi and abs(b) <= THETA13_DEG + lim:
        return 'overtaking-give-way'
    if abs(b) <= THETA14_DEG + lim and abs(a) <= THETA14_DEG + lim:
        return 'head-on'
    if 0.0 < b < lo and -lo < a <= THETA15_CRIT_DEG + lim:
        return 'crossing-give-way'
    if 0.0 < a < lo and -lo < b <= THETA15_CRIT_DEG + lim:
        return 'crossing-stand-on'
    return 'none'


def classify_robust(beta_deg: float, alpha_deg: float, margin_deg: float) -> Optional[str]:
    """
    Return the type if it holds for every bearing within ``margin_deg`` of these, else None.

    (The bearings and the eight neighbours (beta +- m, alpha +- m) all give the same type.)
    """
    kind = classify(beta_deg, alpha_deg)
    m = float(margin_deg)
    for db in (-m, 0.0, m):
        for da in (-m, 0.0, m):
            if classify(beta_deg + db, alpha_deg + da) != kind:
                return None
    return kind


@dataclass
class _Held:
    kind: str
    frozen: bool = False


@dataclass
class EncounterTracker:
    """
    The encounter type of each target over time, with hysteresis (see the module docstring).

    :ivar margin_deg: how far inside a new sector a target must be to change the type held.
    """

    margin_deg: float = 5.0
    _held: Dict[int, _Held] = field(default_factory=dict)

    def update(self, target_id: int, beta_deg: float, alpha_deg: float,
               at_risk: bool) -> str:
        """
        Return the type of target ``target_id`` this tick.

        :param at_risk: a risk of collision exists now: the type held is frozen for as long
            as :meth:`release` is not called.
        """
        held = self._held.get(target_id)
        now = classify(beta_deg, alpha_deg)
        if held is None:
            held = self._held[target_id] = _Held(now)
        elif not held.frozen and now != held.kind:
            if classify_robust(beta_deg, alpha_deg, self.margin_deg) == now:
                held.kind = now
        if at_risk:
            held.frozen = True
        return held.kind

    def held(self, target_id: int) -> Optional[str]:
        """Return the type held for a target, or None if it is not tracked."""
        h = self._held.get(target_id)
        return None if h is None else h.kind

    def release(self, target_id: int) -> None:
        """End the encounter with a target (passed and clear, or lost): judged afresh next."""
        self._held.pop(target_id, None)
