"""
One alteration against every target at once: the rule layer's check of its combined order.

The rule layer (:mod:`usv_guidance.rules.supervisor`) finds an alteration per target and
steers the most starboard of them at the lowest of their speeds. Against one target that is
the alteration found for it. Against several it need not clear the others: two ships
overtaking from both quarters each ask to be turned away from, and the turn away from one is
a turn toward the other (DNV's overtaking-stand-on pairs, trafficgen's fresh sets: hulls
overlapping); a turn for a give-way target can run onto a ship that was no risk on the
planned course, and so was never in an encounter. An officer of the watch chooses one
manoeuvre for the whole situation (Rule 8(d): "such as to result in passing at a safe
distance"; Rule 2(b) asks for regard to the special circumstances of several vessels).

So, with two or more targets tracked, the combined order is checked against each of them:
sailing it, the closest approach between the hulls must be ``domain_m`` plus the team's extent
or more for every target in an encounter whose closest approach is ahead (as the rule layer
asks of its alteration for it), and for every other target whose closest approach is ahead
within the horizon (Rule 7's risk, judged on the order rather than on the planned course), and
astern of every crossing target the vessel gives way to. If it does not clear them all, the
smallest alteration that does is sailed instead and held (made larger only, on its own side)
while it clears them, until the rule layer's own order clears them again by ``resume_margin``
times the domain (the hysteresis of the rule layer's return to the path's course): on the sides
the rule layer allows (starboard only while a target met head-on or crossing is in an encounter
or at risk soon: Rules 14, 15, 17(c); no departure to port even when nothing clears), at
cruise, half and no speed (Rule 8(e)), in the order the rule layer tries them. If none clears,
the alteration whose worst closest approach is the largest, or the rule layer's own order if
that is no worse (Rule 17(b): the action that best aids to avoid collision).
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

Order = Tuple[float, float]
"""An order: (course offset from the path's course [rad], < 0 starboard; speed factor)."""


@dataclass(frozen=True)
class Check:
    """
    One target as the joint check sees it.

    :ivar miss: the closest approach between the hulls sailing an order [m] (inf if the
        closest approach is behind or beyond the horizon: no risk).
    :ivar astern_ok: sailing an order, the vessel passes astern of the target (True when not
        asked).
    """

    miss: float
    astern_ok: bool = True


def candidates(offsets_deg: Sequence[float], sides: Sequence[float],
               factors: Sequence[float], held: Optional[Order] = None) -> List[Order]:
    """
    Return the orders to try, in the order to try them.

    Per speed factor, smallest offset first, per offset the sides in ``sides`` order; with an
    order ``held``, only offsets at least as large as it, on its side.
    """
    out: List[Order] = []
    for f in factors:
        for deg in offsets_deg:
            rad = math.radians(deg)
            for side in sides:
                if held is not None and held[0] != 0.0 and (
                        rad < abs(held[0]) - 1e-12 or side != math.copysign(1.0, held[0])):
                    continue
                out.append((side * rad, f))
    return out


def choose(combined: Order, check: Callable[[Order], Sequence[Check]], required_m: float,
           allowed: Iterable[Order], held: Optional[Order] = None,
           release_m: float = math.inf) -> Order:
    """
    Return the order to sail against every target (the module docstring says which).

    ``held`` (the order chosen before) while it clears, unless ``combined`` clears by
    ``release_m`` (the hysteresis that keeps the two from taking turns tick by tick);
    otherwise ``combined`` if it clears, else the first of ``allowed`` that does, else the one
    of them whose worst miss is the largest (``combined`` if none is larger).

    :param check: an order's :class:`Check` per target. :param required_m: the closest
        approach between the hulls every target must be passed at [m].
    """
    checked: Dict[Order, Sequence[Check]] = {}

    def of(order: Order) -> Sequence[Check]:
        # Each order is checked once: clears and worst ask again, and the held order's
        # candidates come twice in ``allowed``.
        if order not in checked:
            checked[order] = check(order)
        return checked[order]

    def clears(order: Order, by: float = required_m) -> bool:
        return all(c.miss >= by and c.astern_ok for c in of(order))

    def worst(order: Order) -> float:
        return min(c.miss for c in of(order))  # called only for an order that fails one

    if held is not None and clears(held):
        return combined if clears(combined, max(release_m, required_m)) else held
    if clears(combined):
        return combined
    tried: List[Order] = []
    for order in allowed:
        if clears(order):
            return order
        tried.append(order)
    best, best_worst = combined, worst(combined)
    for order in tried:
        w = worst(order)
        if w > best_worst:
            best, best_worst = order, w
    return best
