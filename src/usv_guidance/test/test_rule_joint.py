"""The rule layer's one order against every target: the joint check, its hold, the port bar."""

import math

import pytest
from usv_guidance.rules.joint import candidates, Check, choose
from usv_guidance.rules.supervisor import combined_offset, RuleParams, RuleSupervisor, Target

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
