"""The rule layer in constructed one-target encounters: early starboard turns, stand-on, return."""

import math

import pytest
from usv_guidance.rules.supervisor import cpa, RuleParams, RuleSupervisor, Target

NORTH = math.pi / 2
CRUISE = 5.0
TENS = (30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0)
"""Alterations in steps of 10 degrees from 30 (the defaults start at 35), for exact tables."""


def sail(target, seconds=400.0, dt=1.0, params=RuleParams(), turn_rate=None):
    """
    Sail north along x = 0 at 5 m/s under the rule layer, the target straight at its velocity.

    The own ship's heading follows path course + offset at ``turn_rate`` [rad/s] (None: at
    once). Returns the decisions, the closest distance and the largest |offset|.
    """
    sup = RuleSupervisor(params, t_r_s=6.0, cruise_mps=CRUISE)
    x = y = 0.0
    yaw, speed = NORTH, CRUISE
    tx, ty, tvx, tvy = target
    out, closest = [], math.inf
    for _ in range(int(seconds / dt)):
        d = sup.decide(x, y, yaw, speed, NORTH, [Target(1, tx, ty, tvx, tvy)])
        out.append(d)
        want = NORTH + d.offset_rad
        if turn_rate is None:
            yaw = want
        else:
            err = (want - yaw + math.pi) % (2 * math.pi) - math.pi
            yaw += max(-turn_rate * dt, min(turn_rate * dt, err))
        speed = CRUISE * d.speed_factor
        x, y = x + speed * math.cos(yaw) * dt, y + speed * math.sin(yaw) * dt
        tx, ty = tx + tvx * dt, ty + tvy * dt
        closest = min(closest, math.hypot(tx - x, ty - y))
    return out, closest, max(abs(d.offset_rad) for d in out)


def first_action(decisions):
    return next((k, d) for k, d in enumerate(decisions) if d.offset_rad != 0.0)


def test_cpa_by_hand():
    assert cpa(100.0, 30.0, -5.0, 0.0) == (pytest.approx(30.0), pytest.approx(20.0))
    assert cpa(10.0, 0.0, 1.0, 0.0) == (10.0, 0.0)  # opening
    assert cpa(3.0, 4.0, 0.0, 0.0) == (5.0, 0.0)  # no relative motion


def test_head_on_turns_early_readably_to_starboard_and_returns():
    decisions, closest, largest = sail((0.0, 1500.0, 0.0, -5.0))
    k, d = first_action(decisions)
    assert decisions[0].types[1] == 'head-on'
    # Early: the risk appears when the CPA is 20 t_r = 120 s away (1200 m at 10 m/s).
    assert k == pytest.approx(30, abs=1)
    assert d.roles[1] == 'give-way' and d.offset_rad <= -math.radians(30.0)  # Rule 8, 14
    assert closest >= 50.0 and largest <= math.radians(90.0)
    assert decisions[-1].offset_rad == 0.0 and decisions[-1].roles[1] == 'none'  # back


def test_crossing_from_starboard_gives_way_to_starboard_and_passes_astern():
    decisions, closest, _ = sail((600.0, 600.0, -5.0, 0.0))
    k, d = first_action(decisions)
    assert d.types[1] == 'crossing-give-way' and k == 0  # a risk from the start: at once
    assert d.offset_rad <= -math.radians(30.0)
    assert closest >= 50.0
    # Astern: the target crosses the own ship's track first (east to west, ahead of it).
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    assert sup._clears(0.0, 0.0, NORTH + d.offset_rad, CRUISE,
                       Target(1, 600.0, 600.0, -5.0, 0.0), astern=True)
    assert decisions[-1].offset_rad == 0.0


def test_crossing_from_port_stands_on_until_the_give_way_vessel_plainly_does_not_act():
    decisions, closest, _ = sail((-600.0, 600.0, 5.0, 0.0))
    assert decisions[0].types[1] == 'crossing-stand-on'
    assert decisions[0].roles[1] == 'stand-on' and decisions[0].offset_rad == 0.0
    k, d = first_action(decisions)
    # Held course and speed until the CPA was under act_tr = 10 t_r = 60 s away: 60 s of 120.
    assert all(x.roles[1] == 'stand-on' and x.offset_rad == 0.0 for x in decisions[:k])
    assert k == pytest.approx(60, abs=2)
    assert d.roles[1] == 'stand-on-acting' and d.offset_rad < 0.0  # never to port (17(c))
    assert all(x.offset_rad <= 0.0 for x in decisions)
    assert closest >= 25.0  # late by design: a stand-on vessel acts last


def test_overtaking_keeps_clear_and_being_overtaken_stands_on():
    decisions, closest, _ = sail((0.0, 300.0, 0.0, 2.0))
    assert decisions[0].types[1] == 'overtaking-give-way'
    k, d = first_action(decisions)
    assert k == 0 and abs(d.offset_rad) >= math.radians(30.0) and closest >= 50.0
    decisions, _, _ = sail((0.0, -300.0, 0.0, 8.0), seconds=120.0)
    assert decisions[0].types[1] == 'overtaking-stand-on'
    assert decisions[0].roles[1] == 'stand-on' and decisions[0].offset_rad == 0.0


def test_no_risk_no_action_and_a_lost_target_ends_the_encounter():
    # Abeam to starboard 400 m off, on a parallel course: no risk.
    decisions, _, largest = sail((400.0, 0.0, 0.0, 5.0), seconds=60.0)
    assert largest == 0.0 and all(d.roles[1] == 'none' for d in decisions)
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 0.0, 1000.0, 0.0, -5.0)])
    assert d.roles[1] == 'give-way' and sup.role(1) == 'give-way'
    d = sup.decide(0.0, 5.0, NORTH, CRUISE, NORTH, [])
    assert d.offset_rad == 0.0 and sup.role(1) is None


def test_the_held_alteration_is_kept_and_hulls_and_the_team_count():
    # Each tick the same alteration: readable, not a new one every tick.
    decisions, _, _ = sail((0.0, 1500.0, 0.0, -5.0))
    acting = [d.offset_rad for d in decisions if d.offset_rad != 0.0]
    assert len(set(acting)) == 1
    # A larger domain (hulls, a team 100 m wide) needs at least as large an alteration.
    small = RuleSupervisor(RuleParams(), 6.0, CRUISE).decide(
        0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 0.0, 1000.0, 0.0, -5.0)])
    big = RuleSupervisor(RuleParams(), 6.0, CRUISE, extent_m=100.0).decide(
        0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 0.0, 1000.0, 0.0, -5.0, 60.0)])
    assert big.offset_rad <= small.offset_rad < 0.0


def test_with_a_turn_rate_limit_it_still_clears_and_never_swings_past_90_degrees():
    for target in ((0.0, 1500.0, 0.0, -5.0), (600.0, 600.0, -5.0, 0.0), (0.0, 300.0, 0.0, 2.0)):
        decisions, closest, largest = sail(target, turn_rate=10.0 / 6.0 / 5.0)
        assert closest >= 40.0 and largest <= math.radians(90.0), target


def test_params_are_checked_by_name():
    with pytest.raises(ValueError, match='domain_m'):
        RuleParams(domain_m=-1.0)
    with pytest.raises(ValueError, match='offsets_deg'):
        RuleParams(offsets_deg=(40.0, 30.0))
    with pytest.raises(ValueError, match='offsets_deg'):
        RuleParams(offsets_deg=(30.0, 100.0))
    with pytest.raises(ValueError, match='slow_factor'):
        RuleParams(slow_factor=0.0)


def test_clears_by_hand_domain_hulls_team_and_astern():
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    # North at 5 m/s from (0, 0); a westbound target at 10 m/s.
    assert not sup._clears(0.0, 0.0, NORTH, 5.0, Target(1, 200.0, 100.0, -10.0, 0.0), False)
    # From (200, 160): closest 53.7 m at 22.4 s, the own ship then east of it (astern).
    behind = Target(1, 200.0, 160.0, -10.0, 0.0)
    assert sup._clears(0.0, 0.0, NORTH, 5.0, behind, False)
    assert sup._clears(0.0, 0.0, NORTH, 5.0, behind, True)
    # From (200, 40): as close, but ahead of it.
    ahead = Target(1, 200.0, 40.0, -10.0, 0.0)
    assert sup._clears(0.0, 0.0, NORTH, 5.0, ahead, False)
    assert not sup._clears(0.0, 0.0, NORTH, 5.0, ahead, True)
    # Hulls (5 m) and the team's extent (5 m) come off the 53.7 m.
    assert not sup._clears(0.0, 0.0, NORTH, 5.0, Target(1, 200.0, 160.0, -10.0, 0.0, 5.0),
                           False)
    assert not RuleSupervisor(RuleParams(), 6.0, CRUISE, extent_m=5.0)._clears(
        0.0, 0.0, NORTH, 5.0, behind, False)
    # The same away from the origin.
    assert sup._clears(700.0, -300.0, NORTH, 5.0, Target(1, 900.0, -140.0, -10.0, 0.0), True)
    assert not sup._clears(700.0, -300.0, NORTH, 5.0, Target(1, 900.0, -260.0, -10.0, 0.0),
                           True)


def test_the_smallest_alteration_that_clears_slowing_down_and_the_last_resort():
    sup = RuleSupervisor(RuleParams(domain_m=60.0, offsets_deg=TENS), 6.0, CRUISE)
    # Head-on, 15 m/s closing: the closer, the larger the alteration.
    for y0, deg in ((400.0, 30.0), (300.0, 40.0), (250.0, 50.0), (200.0, 60.0),
                    (150.0, 80.0)):
        assert sup._alteration(0.0, 0.0, NORTH, Target(1, 0.0, y0, 0.0, -10.0),
                               'head-on') == (pytest.approx(-math.radians(deg)), 1.0), y0
    # Not below a held one.
    off, _ = sup._alteration(0.0, 0.0, NORTH, Target(1, 0.0, 400.0, 0.0, -10.0), 'head-on',
                             math.radians(45.0))
    assert off == pytest.approx(-math.radians(50.0))
    # Crossing close ahead: 80 deg at half speed passes astern where full speed cannot.
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 150.0, 75.0, -3.0, 0.0),
                           'crossing-give-way') == (pytest.approx(-math.radians(80.0)), 0.5)
    # Nothing clears: 90 deg to starboard at the speed that passes farthest. Head-on 60 m
    # off, closing at 15 m/s: at full speed the miss is |(-24, 12)| = 26.8 m (4.8 s), at half
    # speed 14.6 m, stopped 0: full speed (the old fixed last resort was half speed).
    tg = Target(1, 0.0, 60.0, 0.0, -10.0)
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'head-on') == (
        pytest.approx(-math.radians(90.0)), 1.0)
    assert sup._miss(0.0, 0.0, 0.0, CRUISE, tg) == pytest.approx(math.hypot(24.0, 12.0))
    # A target on the port bow that has turned onto the starboard alteration (the paper's
    # erratic obstacle; the harbor encounter of issue 25): stopped, it passes 44.5 m off,
    # 20.1 m at full speed, 21.8 m at half: all way off (Rule 8(e)).
    tg = Target(1, -60.0, 90.0, 6.8, -4.25)
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'head-on') == (
        pytest.approx(-math.radians(90.0)), 0.0)
    assert [round(sup._miss(0.0, 0.0, 0.0, f * CRUISE, tg), 1) for f in (1.0, 0.5, 0.0)] == [
        20.1, 21.8, 44.5]
    # Being overtaken: never slower, whatever passes farther.
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 0.0, -30.0, 0.0, 12.0),
                           'overtaking-stand-on')[1] == 1.0
    # Overtaking: to port where starboard would not clear; starboard first otherwise.
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 20.0, 100.0, 0.0, 2.0),
                           'overtaking-give-way') == (pytest.approx(math.radians(30.0)), 1.0)
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 20.0, 150.0, 0.0, 2.0),
                           'overtaking-give-way') == (pytest.approx(-math.radians(30.0)), 1.0)
    # Other roles never to port.
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 20.0, 100.0, 0.0, 2.0),
                           'head-on')[0] < 0.0


def test_decisions_are_the_same_away_from_the_origin_and_with_several_targets():
    def run(dx, dy, targets):
        sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
        return sup.decide(dx, dy, NORTH, CRUISE, NORTH,
                          [Target(k, dx + tx, dy + ty, vx, vy) for k, (tx, ty, vx, vy)
                           in targets])
    head_on = [(1, (0.0, 1000.0, 0.0, -5.0))]
    a, b = run(0.0, 0.0, head_on), run(3000.0, -2000.0, head_on)
    assert a == b and a.offset_rad < 0.0
    # Two give-way targets: the larger starboard alteration of the two.
    two = [(2, (0.0, 1000.0, 0.0, -5.0)), (1, (0.0, 120.0, 0.0, -5.0))]
    both = run(0.0, 0.0, two)
    near = run(0.0, 0.0, [two[1]])
    assert both.offset_rad == near.offset_rad < run(0.0, 0.0, [two[0]]).offset_rad
    assert both.roles == {1: 'give-way', 2: 'give-way'}
    # An overtaking alteration to port alone is taken as it is.
    port = RuleSupervisor(RuleParams(domain_m=60.0, offsets_deg=TENS), 6.0, CRUISE).decide(
        0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 20.0, 100.0, 0.0, 2.0)])
    assert port.offset_rad == pytest.approx(math.radians(30.0))


def test_risk_counts_hulls_the_team_and_the_horizon():
    def decide(target, extent=0.0, params=RuleParams()):
        return RuleSupervisor(params, 6.0, CRUISE, extent).decide(
            0.0, 0.0, NORTH, CRUISE, NORTH, [target])
    # A reciprocal course 60 m off: no risk alone; a risk with 15 m of hulls or a wide team.
    assert decide(Target(1, 60.0, 1000.0, 0.0, -5.0)).roles[1] == 'none'
    assert decide(Target(1, 60.0, 1000.0, 0.0, -5.0, 15.0)).roles[1] == 'give-way'
    assert decide(Target(1, 60.0, 1000.0, 0.0, -5.0), extent=15.0).roles[1] == 'give-way'
    # The closest approach 130 s ahead: beyond 20 t_r = 120 s, not yet a risk.
    assert decide(Target(1, 0.0, 1300.0, 0.0, -5.0)).roles[1] == 'none'
    assert decide(Target(1, 0.0, 1300.0, 0.0, -5.0),
                  params=RuleParams(horizon_tr=22.0)).roles[1] == 'give-way'
    # A stationary target dead ahead is a risk (a vessel not under command, say).
    assert decide(Target(1, 0.0, 500.0, 0.0, 0.0)).roles[1] == 'give-way'


def test_a_held_alteration_grows_when_it_no_longer_clears_and_ends_past_and_clear():
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    first = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 0.0, 1000.0, 0.0, -5.0)])
    # The target turns toward the altered course: the held alteration no longer clears.
    after = sup.decide(0.0, 0.0, NORTH + first.offset_rad, CRUISE, NORTH,
                       [Target(1, 150.0, 300.0, -3.0, -5.0)])
    assert after.offset_rad < first.offset_rad
    # Past (opening) but within the domain: still on; past and clear: over.
    still = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 40.0, -10.0, 0.0, -5.0)])
    assert still.roles[1] == 'give-way'
    over = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, 60.0, -10.0, 0.0, -5.0)])
    assert over.roles[1] == 'none' and over.offset_rad == 0.0 and sup.role(1) is None


def test_stand_on_acts_when_the_cpa_is_under_act_tr_and_too_close():
    params = RuleParams(act_tr=5.0)
    sup = RuleSupervisor(params, 6.0, CRUISE)
    # From port, crossing; closest approach 0 at 120 s: stand on.
    tg = Target(1, -600.0, 600.0, 5.0, 0.0)
    assert sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [tg]).roles[1] == 'stand-on'
    # 31 s to go: still; 29 s: act, to starboard.
    at31 = Target(1, -155.0, 155.0, 5.0, 0.0)
    assert sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [at31]).roles[1] == 'stand-on'
    at29 = Target(1, -145.0, 145.0, 5.0, 0.0)
    d = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [at29])
    assert d.roles[1] == 'stand-on-acting' and d.offset_rad < 0.0
    # A stand-on target that will pass clear on the present course is left alone.
    sup = RuleSupervisor(params, 6.0, CRUISE)
    sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [tg])
    clear = sup.decide(0.0, 0.0, NORTH, CRUISE, NORTH, [Target(1, -145.0, 300.0, 5.0, 0.0)])
    assert clear.roles[1] == 'stand-on' and clear.offset_rad == 0.0


def test_more_params_checks():
    for bad in (math.nan, True, 'x'):
        with pytest.raises(ValueError, match='horizon_tr'):
            RuleParams(horizon_tr=bad)
    RuleParams(domain_m=0.0, offsets_deg=(90.0,), slow_factor=1.0)
    with pytest.raises(ValueError, match='offsets_deg must be increasing, each in'):
        RuleParams(offsets_deg=())
    with pytest.raises(ValueError, match='offsets_deg'):
        RuleParams(offsets_deg=(0.5, 91.0))
    with pytest.raises(ValueError, match='slow_factor'):
        RuleParams(slow_factor=1.5)


@pytest.mark.parametrize('side', [1.0, -1.0])
def test_being_overtaken_it_acts_by_turning_away_from_the_side_the_overtaker_converges_from(
        side):
    # An overtaking ship 300 m astern on the starboard (side 1) or port (-1) quarter, 8 m/s,
    # converging on the own ship's track: the closest approach 0 m, 100 s ahead. It does not
    # keep clear, so the own ship stands on and then acts (Rule 17(a)(ii)): away from it, to
    # port when it comes up on the starboard quarter (17(c) forbids that only in a crossing).
    target = (60.0 * side, -300.0, -0.6 * side, 8.0)
    decisions, closest, largest = sail(target, seconds=200.0, turn_rate=10.0 / 6.0 / 5.0)
    assert decisions[0].types[1] == 'overtaking-stand-on'
    assert decisions[0].roles[1] == 'stand-on' and decisions[0].offset_rad == 0.0
    k, d = first_action(decisions)
    assert d.roles[1] == 'stand-on-acting' and k > 0
    assert math.copysign(1.0, d.offset_rad) == side  # away: > 0 is port
    # Every alteration of the encounter on that side (held, only made larger, never swapped).
    assert all(x.offset_rad * side >= 0.0 for x in decisions)
    assert closest >= 50.0 and largest <= math.radians(90.0)


def test_a_held_alteration_grows_on_its_own_side():
    sup = RuleSupervisor(RuleParams(domain_m=60.0, offsets_deg=TENS), 6.0, CRUISE)
    # Overtaking a slow ship 20 m to starboard: port clears at 30 degrees (the table above).
    tg = Target(1, 20.0, 100.0, 0.0, 2.0)
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'overtaking-give-way') == (
        pytest.approx(math.radians(30.0)), 1.0)
    # A held port alteration of 40 degrees grows to port only, from 40.
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'overtaking-give-way', math.radians(40.0)) == (
        pytest.approx(math.radians(40.0)), 1.0)
    # Held to starboard: starboard, even where port would clear with less.
    off, _ = sup._alteration(0.0, 0.0, NORTH, Target(1, 20.0, 150.0, 0.0, 2.0),
                             'overtaking-give-way', -math.radians(30.0))
    assert off <= -math.radians(30.0)
    # Nothing clears: the last resort is on the held side (90 degrees; at full speed, which
    # passes 17.9 m off against 9.7 m at half speed).
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 0.0, 40.0, 0.0, -10.0),
                           'overtaking-give-way', math.radians(30.0)) == (
        pytest.approx(math.radians(90.0)), 1.0)
    # Being overtaken: the last resort at full speed, on the held side.
    assert sup._alteration(0.0, 0.0, NORTH, Target(1, 0.0, -30.0, 0.0, 12.0),
                           'overtaking-stand-on', math.radians(30.0)) == (
        pytest.approx(math.radians(90.0)), 1.0)


def test_being_overtaken_it_does_not_turn_to_port_while_it_meets_another_ship_head_on():
    # The overtaking ship of the test above on the starboard quarter, 60 s from the closest
    # approach (acting at once); alone, the own ship turns away from it, to port.
    overtaker = Target(1, 36.0, -60.0, -0.6, 8.0)
    alone = RuleSupervisor(RuleParams(), 6.0, CRUISE).decide(
        0.0, 0.0, NORTH, CRUISE, NORTH, [overtaker])
    assert alone.roles[1] == 'stand-on-acting' and alone.offset_rad > 0.0
    # With a ship ahead on a reciprocal course (head-on, Rule 14) whose closest approach is
    # 200 s away (beyond the 20 t_r = 120 s of a risk, within twice that), to starboard; with
    # it 300 s away, or a ship far astern on the port quarter going away, to port still.
    for other, port in ((Target(2, 0.0, 2000.0, 0.0, -5.0), False),
                        (Target(2, 0.0, 3000.0, 0.0, -5.0), True),
                        (Target(2, -800.0, -800.0, -3.0, -3.0), True)):
        d = RuleSupervisor(RuleParams(), 6.0, CRUISE).decide(
            0.0, 0.0, NORTH, CRUISE, NORTH, [overtaker, other])
        assert d.roles[1] == 'stand-on-acting' and (d.offset_rad > 0.0) == port, other


def _moved(tg, angle, dx, dy):
    """Return a target rotated by ``angle`` about the origin, then moved by (dx, dy)."""
    c, s = math.cos(angle), math.sin(angle)
    return Target(tg.target_id, c * tg.x - s * tg.y + dx, s * tg.x + c * tg.y + dy,
                  c * tg.vx - s * tg.vy, s * tg.vx + c * tg.vy, tg.clearance_m)


SCENES = {  # (numbers off the round ones: no tick exactly on a boundary of the rules)
    'overtaken from starboard': [Target(1, 36.3, -61.7, -0.61, 8.03, 4.1)],
    'overtaken, and a ship head-on': [Target(1, 36.3, -61.7, -0.61, 8.03),
                                      Target(2, 10.3, 2003.7, 0.01, -5.03, 20.3)],
    'overtaken, and a ship head-on in 300 s': [Target(1, 36.3, -61.7, -0.61, 8.03),
                                               Target(2, 0.3, 3003.7, 0.01, -5.03)],
    'crossing from starboard': [Target(1, 503.3, 497.1, -5.03, 0.01, 10.3)],
    'crossing from port': [Target(1, -301.3, 298.7, 5.03, 0.01)],
    'head-on and overtaking': [Target(1, 0.3, 1003.7, 0.01, -5.03),
                               Target(2, -15.3, 151.7, 0.01, 2.03)],
}


@pytest.mark.parametrize('scene', sorted(SCENES))
def test_every_decision_is_the_same_for_the_scene_turned_and_moved(scene):
    # Sailing each scene for 121 s in steps of 0.93 s, and the same scene turned by 1.1 rad
    # and moved by (1200, -700) m: the same roles, types and offsets (relative to the path)
    # every tick.
    def run(angle, dx, dy):
        sup = RuleSupervisor(RuleParams(), 6.0, CRUISE, extent_m=12.0)
        c, s = math.cos(angle), math.sin(angle)
        x = y = 0.0
        targets = list(SCENES[scene])
        out = []
        for _ in range(130):
            course = NORTH + angle
            d = sup.decide(c * x - s * y + dx, s * x + c * y + dy, course, CRUISE, course,
                           [_moved(t, angle, dx, dy) for t in targets])
            out.append((round(d.offset_rad, 9), d.speed_factor, d.roles, d.types, d.active))
            heading = NORTH + d.offset_rad
            x += 0.93 * CRUISE * d.speed_factor * math.cos(heading)
            y += 0.93 * CRUISE * d.speed_factor * math.sin(heading)
            targets = [Target(t.target_id, t.x + 0.93 * t.vx, t.y + 0.93 * t.vy, t.vx, t.vy,
                              t.clearance_m) for t in targets]
        return out
    plain, turned = run(0.0, 0.0, 0.0), run(1.1, 1200.0, -700.0)
    assert any(o[4] for o in plain), scene  # something happens in every scene
    for k, (a, b) in enumerate(zip(plain, turned)):
        assert a == b, (k, a, b)


def test_the_side_an_overtaken_vessel_turns_to_first_by_hand():
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    east = 0.0
    # Sailing east from (500, 200): a ship 30 m to the south (starboard) of the track, 0.5 m to
    # the north (port), or dead astern; each overtaking at 10 m/s, 250 m behind.
    for lateral, first in ((-30.0, 1.0), (0.5, -1.0), (0.0, -1.0)):
        tg = Target(1, 250.0, 200.0 + lateral, 10.0, 0.0)
        off, factor = sup._alteration(500.0, 200.0, east, tg, 'overtaking-stand-on')
        assert math.copysign(1.0, off) == first and factor == 1.0, lateral
        assert abs(off) == pytest.approx(math.radians(35.0)), lateral
        # With a head-on or crossing target about: starboard only, never to port.
        off, _ = sup._alteration(500.0, 200.0, east, tg, 'overtaking-stand-on', port_ok=False)
        assert off == pytest.approx(-math.radians(35.0)), lateral


def test_clears_on_the_domain_itself_and_astern_against_a_brute_force_closest_approach():
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    # Exactly the domain (50 m) is clear: lying still, a target passing 50 m abeam.
    assert sup._clears(0.0, 0.0, NORTH, 0.0, Target(1, 50.0, 100.0, 0.0, -10.0), False)
    assert not sup._clears(0.0, 0.0, NORTH, 0.0, Target(1, 49.9, 100.0, 0.0, -10.0), False)
    # Astern: at the closest approach the own ship is abaft the target's beam, found here by
    # stepping both ships along in 1 ms steps.
    import numpy as np
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(200):
        x, y, tx, ty = rng.uniform(-500.0, 500.0, 4)
        course, tcourse = rng.uniform(-math.pi, math.pi, 2)
        speed, tspeed = rng.uniform(1.0, 8.0, 2)
        tg = Target(1, tx, ty, tspeed * math.cos(tcourse), tspeed * math.sin(tcourse))
        ux, uy = speed * math.cos(course), speed * math.sin(course)
        ts = np.arange(0.0, 400.0, 0.001)
        gap = np.hypot(tx + tg.vx * ts - x - ux * ts, ty + tg.vy * ts - y - uy * ts)
        k = int(gap.argmin())
        if k == len(ts) - 1 or gap[k] < 60.0:
            continue  # beyond the window, or not clear by distance: astern is not asked
        t = ts[k]
        behind = ((x + ux * t - tx - tg.vx * t) * tg.vx + (y + uy * t - ty - tg.vy * t) * tg.vy)
        if abs(behind) < 1.0:
            continue  # abeam to within the steps
        assert sup._clears(x, y, course, speed, tg, True) == (behind < 0.0)
        checked += 1
    assert checked > 50


def test_an_encounter_ends_past_and_clear_between_the_hulls_away_from_the_origin():
    sup = RuleSupervisor(RuleParams(), 6.0, CRUISE)
    ox, oy = 2000.0, -1500.0
    assert sup.decide(ox, oy, NORTH, CRUISE, NORTH,
                      [Target(1, ox, oy + 1000.0, 0.0, -5.0, 15.0)]).roles[1] == 'give-way'
    # Past (opening), 60 m between the centres: 45 m between the hulls is inside the domain.
    still = sup.decide(ox, oy, NORTH, CRUISE, NORTH,
                       [Target(1, ox + 60.0, oy - 10.0, 0.0, -5.0, 15.0)])
    assert still.roles[1] == 'give-way'
    over = sup.decide(ox, oy, NORTH, CRUISE, NORTH,
                      [Target(1, ox + 80.0, oy - 10.0, 0.0, -5.0, 15.0)])
    assert over.roles[1] == 'none' and sup.role(1) is None
    # Judged afresh once over: the type its bearings give now, not the head-on it was.
    from usv_guidance.rules.encounter import classify, relative_bearings
    now = classify(*relative_bearings(ox, oy, NORTH, ox + 80.0, oy - 10.0, -NORTH))
    assert over.types[1] == now != 'head-on'


def test_cpa_of_slow_relative_motion_and_more_params_by_name():
    assert cpa(10.0, 0.0, -0.5, 0.0) == (pytest.approx(0.0), pytest.approx(20.0))
    RuleParams(offsets_deg=(0.5, 90.0), resume_margin=1.0)
    with pytest.raises(ValueError, match=r'^offsets_deg must be increasing, each in \(0, 90\]'):
        RuleParams(offsets_deg=(0.0, 30.0))
    for bad in ('x', 0.99, True, math.inf, math.nan):
        with pytest.raises(ValueError, match=r'^resume_margin must be a finite number >= 1'):
            RuleParams(resume_margin=bad)
    # Lists are taken (YAML, a ROS double array) and kept as tuples of floats, as numbers are.
    p = RuleParams(offsets_deg=[30, 60.0], domain_m=40, resume_margin=2)
    assert p.offsets_deg == (30.0, 60.0)
    assert p == RuleParams(offsets_deg=(30.0, 60.0), domain_m=40.0, resume_margin=2.0)
    assert type(p.domain_m) is float and type(p.resume_margin) is float
    assert all(type(o) is float for o in p.offsets_deg)
    for bad in ('35', [35.0, 'x'], [True], 35.0, [40.0, 30.0]):
        with pytest.raises(ValueError, match=r'^offsets_deg must be increasing, each in'):
            RuleParams(offsets_deg=bad)
