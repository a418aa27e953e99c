"""The rule layer's one order against every target: the joint check, its hold, the port bar."""

import math

import pytest
from usv_guidance.rules.joint import candidates, Check, choose
from usv_guidance.rules.supervisor import (_Encounter, combined_offset, RuleParams,
                                           RuleSupervisor, Target)

NORTH = math.pi / 2
CRUISE = 5.0
TENS = (30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0)
R30, R40, R90 = (math.radians(d) for d in (30.0, 40.0, 90.0))


def _flat(orders):
    return [v for order in orders for v in order]


def test_candidates_in_the_order_tried_and_a_held_one_grows_on_its_side():
    assert _flat(candidates((30.0, 90.0), (-1.0, 1.0), (1.0, 0.5))) == pytest.approx(_flat(
        [(-R30, 1.0), (R30, 1.0), (-R90, 1.0), (R90, 1.0),
         (-R30, 0.5), (R30, 0.5), (-R90, 0.5), (R90, 0.5)]))
    assert _flat(candidates((30.0, 90.0), (-1.0,), (1.0,))) == pytest.approx(
        _flat([(-R30, 1.0), (-R90, 1.0)]))
    # Held 40 degrees to port: port only, from 40 (30 is smaller), at every speed.
    assert _flat(candidates((30.0, 40.0, 90.0), (-1.0, 1.0), (1.0, 0.0), (R40, 1.0))) == \
        pytest.approx(_flat([(R40, 1.0), (R90, 1.0), (R40, 0.0), (R90, 0.0)]))
    # Held 40 degrees to starboard: starboard only.
    assert _flat(candidates((30.0, 40.0), (-1.0, 1.0), (1.0,), (-R40, 1.0))) == \
        pytest.approx(_flat([(-R40, 1.0)]))
    # Held parallel (offset 0): no side is held.
    assert len(candidates((30.0,), (-1.0, 1.0), (1.0,), (0.0, 1.0))) == 2


def _checker(table):
    """Return a check of orders by a table {order: [miss per target]} (astern always kept)."""
    return lambda order: [Check(m) for m in table[order]]


def test_choose_the_combined_order_the_first_that_clears_or_the_least_bad():
    a, b, c = (-R30, 1.0), (-R40, 1.0), (-R90, 0.5)
    # The combined order clears every target: it is kept.
    assert choose(a, _checker({a: [60.0, 50.0]}), 50.0, [b, c]) == a
    # It does not: the first of the others that does, in their order.
    table = {a: [60.0, 49.9], b: [55.0, 51.0], c: [80.0, 90.0]}
    assert choose(a, _checker(table), 50.0, [b, c]) == b
    assert choose(a, _checker(table), 50.0, [c, b]) == c
    # None does: the largest worst miss; the combined one if none is larger.
    table = {a: [60.0, 20.0], b: [30.0, 45.0], c: [10.0, 90.0]}
    assert choose(a, _checker(table), 50.0, [b, c]) == b
    assert choose(a, _checker({a: [20.0], b: [20.0]}), 50.0, [b]) == a
    # A target that is no risk (inf) never holds an order back.
    assert choose(a, _checker({a: [math.inf, 50.0]}), 50.0, []) == a
    # Astern asked and not kept: no clearance.
    assert choose(a, lambda o: [Check(99.0, o != a)], 50.0, [b]) == b


def test_choose_holds_its_order_until_the_combined_one_clears_by_the_release_margin():
    a, held, other = (-R30, 1.0), (-R90, 0.5), (-R40, 1.0)
    table = {a: [55.0], held: [70.0], other: [80.0]}
    # The combined order clears, but not by 60 m: the held one stays (no swapping back and
    # forth on the boundary), even though another clears by more.
    assert choose(a, _checker(table), 50.0, [other], held, 60.0) == held
    # By 60 m: the combined order again.
    assert choose(a, _checker({a: [60.0], held: [70.0]}), 50.0, [], held, 60.0) == a
    # The held one stops clearing: chosen afresh.
    assert choose(a, _checker({a: [40.0], held: [45.0], other: [80.0]}), 50.0, [other], held,
                  60.0) == other
    # A release margin under the requirement counts as the requirement.
    assert choose(a, _checker({a: [49.0], held: [55.0], other: [80.0]}), 50.0, [other],
                  held, 10.0) == held
    assert choose(a, _checker({a: [50.0], held: [55.0]}), 50.0, [], held, 10.0) == a


def _converging_overtakers(t_meet=55.0, speed=8.5, angle_deg=60.0):
    """Two ships from both quarters, each to meet the own ship (north at 5 m/s) at t_meet."""
    a = math.radians(angle_deg)
    out = []
    for tid, vx in ((1, speed * math.cos(a)), (2, -speed * math.cos(a))):
        vy = speed * math.sin(a)
        out.append(Target(tid, -vx * t_meet, CRUISE * t_meet - vy * t_meet, vx, vy))
    return out


def _sail(targets, seconds=200.0, dt=0.5):
    """Sail north under the rule layer (heading and speed at once); return closest, orders."""
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    x = y = 0.0
    closest, orders = math.inf, set()
    for k in range(int(seconds / dt)):
        t = k * dt
        now = [Target(g.target_id, g.x + g.vx * t, g.y + g.vy * t, g.vx, g.vy) for g in targets]
        d = sup.decide(x, y, NORTH, CRUISE, NORTH, now)
        yaw, speed = NORTH + d.offset_rad, CRUISE * d.speed_factor
        x, y = x + speed * math.cos(yaw) * dt, y + speed * math.sin(yaw) * dt
        closest = min([closest] + [math.hypot(g.x - x, g.y - y) for g in now])
        orders.add((round(math.degrees(d.offset_rad)), d.speed_factor))
    return closest, orders


def test_two_ships_overtaking_from_both_quarters_are_both_kept_outside_the_domain():
    port_quarter, starboard_quarter = _converging_overtakers()
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [port_quarter, starboard_quarter])
    assert d.types == {1: 'overtaking-stand-on', 2: 'overtaking-stand-on'}
    assert d.roles == {1: 'stand-on-acting', 2: 'stand-on-acting'}
    # Each alone asks to be turned away from (35 degrees); the most starboard of the two is a
    # turn toward the ship on the starboard quarter: it would pass 20.6 m off.
    steers = [e.steer_rad for e in sup._active.values()]
    assert sorted(round(math.degrees(s)) for s in steers) == [-35, 35]
    combined = combined_offset(steers)
    assert sup._miss(0.0, 0.0, NORTH + combined, CRUISE, starboard_quarter) == pytest.approx(
        20.6, abs=0.1)
    # The order sailed clears both by the domain: 35 degrees to starboard at half speed.
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(-math.radians(35.0)), 0.5)
    for tg in (port_quarter, starboard_quarter):
        assert sup._miss(0.0, 0.0, NORTH + d.offset_rad, CRUISE * 0.5, tg) >= 50.0
    # Sailed through: neither comes within the domain (the rule layer before this check:
    # 44.4 m); each alone is cleared as before.
    closest, orders = _sail([port_quarter, starboard_quarter])
    assert closest >= 50.0 and (-35, 0.5) in orders
    for tg in (port_quarter, starboard_quarter):
        alone, _ = _sail([tg])
        assert alone >= 50.0


def test_one_target_is_never_checked_jointly():
    # One target whose alteration cannot clear it (head-on, 60 m off, 15 m/s closing): the
    # last resort, 90 degrees to starboard, is sailed as the rule layer chose it.
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 0.0, 60.0, 0.0, -10.0)])
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(-R90), 1.0)
    assert sup._joint is None


def test_an_overtaking_vessel_does_not_pass_to_port_while_a_ship_head_on_is_tracked():
    params = RuleParams(domain_m=60.0, offsets_deg=TENS)
    slow = Target(1, 20.0, 100.0, 0.0, 2.0)  # to starboard, ahead: port clears at 30 deg
    alone = RuleSupervisor(params, 6.0, CRUISE).decide(0.0, 0.0, NORTH, CRUISE, NORTH, [slow])
    assert alone.offset_rad == pytest.approx(R30)
    # A ship head-on 1.5 km ahead (closest approach in 150 s, within twice the horizon) or
    # 3.5 km (350 s, beyond it): to starboard (40 degrees, the smallest that clears there).
    for far in (1500.0, 3500.0):
        other = Target(2, 0.0, far, 0.0, -5.0)
        d = RuleSupervisor(params, 6.0, CRUISE).decide(0.0, 0.0, NORTH, CRUISE, NORTH,
                                                       [slow, other])
        assert d.types[2] == 'head-on' and d.roles == {1: 'give-way', 2: 'none'}
        assert d.offset_rad == pytest.approx(-R40), far
    # A ship that is no risk (crossing far off, or going away astern): to port still.
    for other in (Target(2, 2000.0, 2000.0, -3.0, -3.0), Target(2, -900.0, -900.0, -3.0, -3.0)):
        d = RuleSupervisor(params, 6.0, CRUISE).decide(0.0, 0.0, NORTH, CRUISE, NORTH,
                                                       [slow, other])
        assert d.offset_rad == pytest.approx(R30), other


def test_a_joint_order_held_to_port_is_dropped_once_a_turn_to_port_is_barred():
    port_quarter, starboard_quarter = _converging_overtakers()
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    sup._joint = (R40, 1.0)
    # A ship crossing from starboard, to meet the own ship in 120 s: no turn to port now.
    crossing = Target(3, 720.0, 600.0, -6.0, 0.0)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [port_quarter, starboard_quarter, crossing])
    assert d.offset_rad <= 0.0
    assert sup._joint is None or sup._joint[0] <= 0.0


# The joint check on its own, sailing east (the path's course 0, so cosines are exact), from
# the origin at 5 m/s, t_r = 6 s: the horizon is 20 t_r = 120 s, the domain 50 m.
PARALLEL = (0.0, 1.0)


def _east(extent=0.0):
    return RuleSupervisor(RuleParams(), 6.0, CRUISE, extent)


def _jointly(sup, targets, types=None, port_ok=True, combined=PARALLEL):
    order = sup._jointly(0.0, 0.0, 0.0, combined, targets, types or {}, port_ok)
    return round(math.degrees(order[0]), 9), order[1]


def _active(sup, tid, role='give-way'):
    sup._active[tid] = _Encounter(role)
    return sup


def test_the_joint_check_looks_within_the_horizon_or_at_a_target_in_an_encounter():
    far = Target(1, 1300.0, 0.0, -5.0, 0.0)  # head-on, the closest approach in 130 s
    risk = Target(2, 1000.0, 0.0, -5.0, 0.0)  # in 100 s
    edge = Target(3, 1200.0, 0.0, -5.0, 0.0)  # in 120 s: on the horizon, within it
    assert _east()._approach(0.0, 0.0, 0.0, CRUISE, edge) == (0.0, 120.0)
    assert _jointly(_east(), [far]) == PARALLEL  # beyond the horizon: no risk
    assert _jointly(_east(), [far, risk]) == (-35.0, 1.0)  # one beyond, the next still looked at
    assert _jointly(_east(), [edge]) == (-35.0, 1.0)
    assert _jointly(_active(_east(), 1), [far]) == (-35.0, 1.0)  # in an encounter: any time
    # A target 30 m astern and opening: its closest approach is now, not ahead: no risk.
    opening = Target(4, -30.0, 0.0, -6.0, 0.0)
    assert _east()._approach(0.0, 0.0, 0.0, CRUISE, opening) == (30.0, 0.0)
    assert _jointly(_east(), [opening]) == PARALLEL
    # Nor beside another that the order must clear: only the other counts (the joint check
    # would otherwise find every order as bad as the opening target's 30 m, and keep the one
    # that does not clear the other).
    abeam = Target(6, 0.0, 30.0, 0.0, 6.0)  # 30 m to port, drawing ahead and away
    ahead = Target(7, 300.0, -30.0, -5.0, 0.0)  # passes 30 m off on the path's course
    assert _east()._approach(0.0, 0.0, -math.radians(35.0), CRUISE, abeam) == (30.0, 0.0)
    assert _jointly(_east(), [abeam, ahead]) == (-35.0, 1.0)
    # Half a second ahead is ahead.
    soon = Target(5, 8.0, 20.0, -10.0, 0.0)
    assert _east()._approach(0.0, 0.0, 0.0, CRUISE, soon)[1] == pytest.approx(0.533, abs=1e-3)
    assert _jointly(_east(), [soon]) == (-70.0, 1.0)


def test_the_joint_check_passes_astern_of_a_crossing_ship_it_gives_way_to():
    # From starboard, heading north: sailing on, the own ship crosses 200 m ahead of it
    # (141 m off at the closest approach, in 60 s).
    crossing = Target(6, 200.0, -400.0, 0.0, 5.0)
    sup = _east()
    assert sup._approach(0.0, 0.0, 0.0, CRUISE, crossing) == (pytest.approx(141.42, abs=0.01),
                                                              pytest.approx(60.0))
    assert not sup._abaft(0.0, 0.0, 0.0, CRUISE, crossing, 60.0)
    types = {6: 'crossing-give-way'}
    # Giving way to it: astern, by 50 degrees to starboard.
    assert _jointly(_active(_east(), 6), [crossing], types) == (-50.0, 1.0)
    # Standing on for it, or giving way to it as another type: clear is enough.
    assert _jointly(_active(_east(), 6, 'stand-on'), [crossing], types) == PARALLEL
    assert _jointly(_active(_east(), 6), [crossing], {6: 'head-on'}) == PARALLEL


def test_the_joint_check_turns_to_port_only_where_allowed_and_stops_where_nothing_else_clears():
    # A ship crossing 100 m ahead from port, fast: to port 40 degrees if allowed (its stern),
    # else 80 to starboard.
    crossing = Target(2, 100.0, 150.0, 0.0, -10.0)
    assert _jointly(_east(), [crossing]) == (40.0, 1.0)
    assert _jointly(_east(), [crossing], port_ok=False) == (-80.0, 1.0)
    # Converging from ahead to starboard: no turn to starboard clears, at cruise or half
    # speed; all way off does (94 m off), the smallest turn held with it.
    converging = Target(1, 210.0, 100.0, -6.0, -7.0)
    assert _east()._miss(0.0, 0.0, 0.0, 0.0, converging) == pytest.approx(94.4, abs=0.1)
    assert _jointly(_east(), [converging], port_ok=False) == (-35.0, 0.0)


def test_the_joint_check_counts_the_team_in_the_domain_and_in_the_release():
    # The team 20 m wide: 70 m between the hulls to clear, 80 m to release a held order.
    ahead = Target(1, 500.0, 60.0, -5.0, 0.0)  # passes 60 m off on the path's course
    assert _jointly(_east(), [ahead]) == PARALLEL
    assert _jointly(_east(20.0), [ahead]) == (-35.0, 1.0)
    near = Target(1, 500.0, 75.0, -5.0, 0.0)  # 75 m: clear, not released
    sup = _east(20.0)
    assert _jointly(sup, [near]) == PARALLEL and sup._joint is None
    sup._joint = (-math.radians(50.0), 1.0)
    assert _jointly(sup, [near]) == (-50.0, 1.0)
    assert sup._joint == (-math.radians(50.0), 1.0)  # held on
    assert _jointly(sup, [Target(1, 500.0, 81.0, -5.0, 0.0)]) == PARALLEL  # released
    assert sup._joint is None


def test_a_held_joint_order_grows_on_its_side_and_only_a_port_one_is_dropped_by_the_bar():
    R = math.radians
    # Held 35 to port and no longer clearing: 50 to port, not the 35 to starboard chosen
    # afresh.
    tg = Target(1, 210.0, -40.0, -6.0, 3.0)
    assert _jointly(_east(), [tg]) == (-35.0, 1.0)
    sup = _east()
    sup._joint = (R(35.0), 1.0)
    assert _jointly(sup, [tg]) == (50.0, 1.0) and sup._joint == (R(50.0), 1.0)
    # A target 55 m off on the path's course (clear, not released): the held order stays,
    # unless it is to port and port is barred.
    south, north = Target(1, 500.0, -55.0, -5.0, 0.0), Target(1, 500.0, 55.0, -5.0, 0.0)
    for held, tg, port_ok, expected in (
            ((R(35.0), 1.0), south, True, (35.0, 1.0)),
            ((R(35.0), 1.0), south, False, PARALLEL),
            ((-R(40.0), 1.0), north, False, (-40.0, 1.0)),
            ((0.0, 0.5), north, False, (0.0, 0.5))):
        sup = _east()
        sup._joint = held
        assert _jointly(sup, [tg], port_ok=port_ok) == expected, (held, port_ok)


def test_an_overtaking_and_overtaken_vessel_passes_both_to_port_when_starboard_does_not_clear():
    # Overtaken from the starboard quarter (alone: away from it, 35 to port) while overtaking
    # a slow ship ahead: the most starboard order does not clear the overtaker; 35 to port
    # clears both (Rule 13: the overtaking vessel passes either side).
    overtaker = Target(1, 36.0, -60.0, -0.6, 8.0)
    slow = Target(2, 100.0, 360.0, -1.0, 1.0)
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [overtaker, slow])
    assert d.types == {1: 'overtaking-stand-on', 2: 'overtaking-give-way'}
    assert d.roles == {1: 'stand-on-acting', 2: 'give-way'}
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(math.radians(35.0)), 1.0)
    assert sup._joint is not None


def test_a_vessel_standing_on_for_two_ships_is_not_checked_jointly():
    # Two ships crossing from port, to meet the own ship in 100 and 120 s: within the horizon,
    # not yet within act_tr (60 s): it stands on for both, course and speed (Rule 17(a)).
    ships = [Target(1, -500.0, 500.0, 5.0, 0.0), Target(2, -600.0, 600.0, 5.0, 0.0)]
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, ships)
    assert d.roles == {1: 'stand-on', 2: 'stand-on'} and not d.active
    assert (d.offset_rad, d.speed_factor) == (0.0, 1.0) and sup._joint is None


def test_being_overtaken_a_ship_head_on_bars_port_within_twice_the_horizon_only():
    # An overtaker on the starboard quarter is turned away from, to port; with a ship met
    # head-on 2 km ahead (closest approach in 200 s, within twice the horizon, 240 s) to
    # starboard instead, which clears it too; 3 km ahead (300 s) to port again.
    overtaker = Target(1, 10.0, -140.0, -0.5, 8.0)
    for far, offset_deg in ((2000.0, -35.0), (3000.0, 35.0)):
        d = RuleSupervisor(RuleParams(), 6.0, CRUISE).decide(
            0.0, 0.0, NORTH, CRUISE, NORTH, [overtaker, Target(2, 0.0, far, 0.0, -5.0)])
        assert d.roles == {1: 'stand-on-acting', 2: 'none'}
        assert (d.offset_rad, d.speed_factor) == (pytest.approx(math.radians(offset_deg)),
                                                  1.0), far
