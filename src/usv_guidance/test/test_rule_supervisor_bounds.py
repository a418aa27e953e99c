"""The rule layer on its boundaries: risk, acting, ending, holding and pausing, to the metre."""

import math

import pytest
from usv_guidance.rules.supervisor import (_course_of, _Encounter, combined_offset, cpa,
                                           RuleParams, RuleSupervisor, Target)

NORTH = math.pi / 2
CRUISE = 5.0
R35 = math.radians(35.0)


def supervisor(extent=0.0, params=RuleParams()):
    """Return a rule layer of a vessel with t_r = 6 s sailing at 5 m/s."""
    return RuleSupervisor(params, 6.0, CRUISE, extent)


def east(tg):
    """Return a target of a scene drawn sailing north turned a quarter, to sail east."""
    return Target(tg.target_id, tg.y, -tg.x, tg.vy, -tg.vx, tg.clearance_m)


def north(sup, *targets, yaw=NORTH, speed=CRUISE):
    """
    Decide at the origin on a path north, heading ``yaw`` at ``speed``.

    The scene is drawn sailing north and decided turned a quarter, sailing east, where the
    path's course is 0 and its cosine and sine exact: a case on a boundary stays on it to the
    bit (cos(pi / 2) is 6e-17, not 0). The decision is the same either way (its offsets are
    from the path's course).
    """
    return sup.decide(0.0, 0.0, yaw - NORTH, speed, 0.0, [east(t) for t in targets])


def test_the_course_of_a_target_lying_still_is_the_own_heading():
    assert _course_of(Target(1, 0.0, 0.0, 1e-6, 0.0), 1.0) == 1.0  # 1 um/s: lying still
    assert _course_of(Target(1, 0.0, 0.0, 2e-6, 0.0), 1.0) == 0.0
    assert _course_of(Target(1, 0.0, 0.0, 0.0, 0.5), 0.0) == NORTH  # slow, but under way
    # A relative motion of 1 um/s is still motion: its closest approach is where it leads.
    assert cpa(-1.0, 0.0, 1e-6, 0.0) == (0.0, pytest.approx(1e6))


def test_a_risk_is_under_the_domain_between_the_hulls_ahead_and_within_the_time():
    sup, team = supervisor(), supervisor(extent=15.0)
    ux, uy = 0.0, CRUISE  # the planned course: north at cruise speed

    def risk(tg, within=120.0, s=sup):
        return s._risk(0.0, 0.0, ux, uy, tg, within)
    # Reciprocal courses, the closest approach 100 s ahead: at the domain itself no risk.
    assert not risk(Target(1, 50.0, 1000.0, 0.0, -5.0))
    assert risk(Target(1, 49.0, 1000.0, 0.0, -5.0))
    assert risk(Target(1, 60.0, 1000.0, 0.0, -5.0, 15.0))  # 45 m between the hulls
    assert not risk(Target(1, 66.0, 1000.0, 0.0, -5.0, 15.0))
    assert risk(Target(1, 60.0, 1000.0, 0.0, -5.0), s=team)  # the team 15 m wide
    assert not risk(Target(1, 66.0, 1000.0, 0.0, -5.0), s=team)
    # The time: 120 s is within 120 s; half a second ahead is ahead; keeping station (no
    # relative motion) or opening is no risk, however close.
    assert risk(Target(1, 0.0, 1200.0, 0.0, -5.0))
    assert not risk(Target(1, 0.0, 1200.0, 0.0, -5.0), within=119.9)
    assert risk(Target(1, 0.0, 5.0, 0.0, -5.0), within=0.5)
    assert not risk(Target(1, 30.0, 0.0, 0.0, 5.0))
    assert not risk(Target(1, 0.0, -30.0, 0.0, -1.0))
    # The same through a decision.
    assert north(supervisor(), Target(1, 50.0, 1000.0, 0.0, -5.0)).roles[1] == 'none'
    assert north(supervisor(), Target(1, 0.0, 5.0, 0.0, -5.0)).roles[1] == 'give-way'
    assert north(supervisor(), Target(1, 30.0, 0.0, 0.0, 5.0)).roles[1] == 'none'


def test_every_target_is_judged_whatever_the_one_before():
    far = Target(1, 3000.0, 0.0, 0.0, 0.0)  # no risk
    d = north(supervisor(), far, Target(2, 0.0, 1000.0, 0.0, -5.0))
    assert d.roles == {1: 'none', 2: 'give-way'} and d.offset_rad < 0.0 and d.active


def test_the_offsets_of_several_encounters_combined():
    assert combined_offset([]) == 0.0
    assert combined_offset([0.0, 0.0]) == 0.0  # every one parallel to the path
    assert combined_offset([0.0, 0.3]) == 0.3  # paused, and one to port
    assert combined_offset([0.3, 0.5]) == 0.5
    assert combined_offset([-0.6, 0.3, 0.0, -0.9]) == -0.9  # starboard first


# A crossing from port: the closest approach is 60 s ahead when (8, -6) [m/s] is the relative
# velocity (own ship north at 5 m/s, the target at (8, -1)); a target placed d m off that
# track across it (along (0.6, 0.8)) and 8 t m back along it reaches d m at t s, exactly.
def crossing_from_port(d, t, clearance=0.0):
    """Return a target crossing from port whose closest approach is ``d`` m at ``t`` s."""
    return Target(1, 0.6 * d - 8.0 * t, 0.8 * d + 6.0 * t, 8.0, -1.0, clearance)


def stand_on(extent=0.0, clearance=0.0):
    """Return a rule layer standing on for a target crossing from port, 60 s from collision."""
    sup = supervisor(extent)
    d = north(sup, crossing_from_port(0.0, 60.0, clearance))
    assert d.types[1] == 'crossing-stand-on' and d.roles[1] == 'stand-on'
    assert d.offset_rad == 0.0 and not d.active  # standing on is not an alteration
    return sup


def test_the_stand_on_vessel_acts_only_inside_the_domain_and_under_act_tr():
    assert cpa(-480.0, 360.0, 8.0, -6.0) == (0.0, 60.0)  # the construction, by hand
    assert cpa(-456.0, 392.0, 8.0, -6.0) == (40.0, 60.0)
    # act_tr = 10 t_r = 60 s: at 60 s not yet, under 60 s (and inside 50 m) it acts.
    assert north(stand_on(), crossing_from_port(40.0, 60.0)).roles[1] == 'stand-on'
    assert north(stand_on(), crossing_from_port(50.0, 30.0)).roles[1] == 'stand-on'
    acting = north(stand_on(), crossing_from_port(40.0, 59.0))
    assert acting.roles[1] == 'stand-on-acting' and acting.offset_rad < 0.0 and acting.active
    # The hulls (15 m) and the team (30 m) make 60 m too close.
    assert north(stand_on(), crossing_from_port(60.0, 30.0)).roles[1] == 'stand-on'
    assert north(stand_on(clearance=15.0),
                 crossing_from_port(60.0, 30.0, 15.0)).roles[1] == 'stand-on-acting'
    assert north(stand_on(extent=30.0),
                 crossing_from_port(60.0, 30.0)).roles[1] == 'stand-on-acting'
    assert north(stand_on(extent=30.0),
                 crossing_from_port(85.0, 30.0)).roles[1] == 'stand-on'


def test_acting_as_the_stand_on_vessel_is_a_readily_apparent_alteration():
    # Heading 40 degrees to port of the path (back to it, say), the present course runs into
    # the target 30 s ahead while the path's own course would pass 86 m off: acting, it
    # alters by a readily apparent 35 degrees to starboard of the path, not by none.
    sup = stand_on()
    yaw = NORTH + math.radians(40.0)
    ux, uy = CRUISE * math.cos(yaw), CRUISE * math.sin(yaw)
    tg = Target(1, -30.0 * (8.0 - ux), -30.0 * (-1.0 - uy), 8.0, -1.0)
    assert cpa(tg.x, tg.y, tg.vx - ux, tg.vy - uy) == (
        pytest.approx(0.0, abs=1e-9), pytest.approx(30.0))
    assert sup._clears(0.0, 0.0, NORTH, CRUISE, tg, False)
    d = north(sup, tg, yaw=yaw)
    assert d.roles[1] == 'stand-on-acting' and d.offset_rad == pytest.approx(-R35)


def test_the_type_is_kept_for_the_whole_encounter_and_judged_afresh_after_it():
    sup = supervisor()
    assert north(sup, Target(1, 0.0, 1000.0, 0.0, -5.0)).types[1] == 'head-on'
    # Now well inside the crossing sector, with no risk on the planned course: still head-on.
    from usv_guidance.rules.encounter import classify, classify_robust, relative_bearings
    crossing = Target(1, 400.0, 500.0, -5.0, 0.0)
    bearings = relative_bearings(0.0, 0.0, NORTH, 400.0, 500.0, math.pi)
    assert classify_robust(*bearings, 5.0) == 'crossing-give-way'
    assert not sup._risk(0.0, 0.0, 0.0, CRUISE, crossing, 240.0)
    d = north(sup, crossing)
    assert d.types[1] == 'head-on' and d.roles[1] == 'give-way'
    # Past and clear, 80 m abeam: over, and judged from its bearings (none).
    over = north(sup, Target(1, 80.0, -10.0, 0.0, -5.0))
    assert over.roles[1] == 'none' and over.types[1] == 'none'
    # Judged afresh, with the hysteresis again: 115 degrees on the starboard quarter, its bow
    # 60 degrees off the own ship (being overtaken, 2.5 degrees inside the sector: not far
    # enough in to leave 'none'), going away; then 125 degrees (well inside).

    def quarter(beta_deg):
        b = NORTH - math.radians(beta_deg)
        x, y = 200.0 * math.cos(b), 200.0 * math.sin(b)
        c = b + math.pi + math.radians(60.0)
        return Target(1, x, y, math.cos(c), math.sin(c))
    for beta, kind in ((115.0, 'none'), (125.0, 'overtaking-stand-on')):
        tg = quarter(beta)
        b, a = relative_bearings(0.0, 0.0, NORTH, tg.x, tg.y, math.atan2(tg.vy, tg.vx))
        assert b == pytest.approx(beta) and a == pytest.approx(60.0)
        assert classify(b, a) == 'overtaking-stand-on'
        d = north(sup, tg)
        assert d.roles[1] == 'none' and d.types[1] == kind, beta


def test_the_encounter_ends_only_past_and_only_clear():
    def on(extent=0.0):
        sup = supervisor(extent)
        assert north(sup, Target(1, 0.0, 1000.0, 0.0, -5.0)).roles[1] == 'give-way'
        return sup
    # 100 m abeam, half a second before the closest approach: not past yet.
    assert north(on(), Target(1, 100.0, 5.0, 0.0, -5.0)).roles[1] == 'give-way'
    # Abeam, hulls 15 m: 50 m between them is not over the domain; 51 m is.
    assert north(on(), Target(1, 65.0, 0.0, 0.0, -5.0, 15.0)).roles[1] == 'give-way'
    assert north(on(), Target(1, 66.0, 0.0, 0.0, -5.0, 15.0)).roles[1] == 'none'
    # A team 30 m wide: 60 m abeam is not clear of it, 81 m is.
    assert north(on(30.0), Target(1, 60.0, 0.0, 0.0, -5.0)).roles[1] == 'give-way'
    assert north(on(30.0), Target(1, 81.0, 0.0, 0.0, -5.0)).roles[1] == 'none'


def test_the_pause_parallel_to_the_path_has_hysteresis():
    sup = supervisor()
    assert north(sup, Target(1, 0.0, 1000.0, 0.0, -5.0)).offset_rad == pytest.approx(-R35)
    # The path's course now passes 55 m off: not the 60 m (1.2 domain) a pause needs.
    d = north(sup, Target(1, 55.0, 950.0, 0.0, -5.0), yaw=NORTH - R35)
    assert d.offset_rad == pytest.approx(-R35)
    # 70 m: parallel to the path (offset 0, still on).
    d = north(sup, Target(1, 70.0, 900.0, 0.0, -5.0), yaw=NORTH - R35)
    assert d.offset_rad == 0.0 and d.active and d.roles[1] == 'give-way'
    # Back to 55 m: still over the domain, so still parallel (the alteration would clear).
    tg = Target(1, 55.0, 800.0, 0.0, -5.0)
    assert sup._clears(0.0, 0.0, NORTH - R35, CRUISE, tg, False)
    assert north(sup, tg).offset_rad == 0.0
    # Under the domain: the held alteration is taken up again.
    assert north(sup, Target(1, 45.0, 700.0, 0.0, -5.0)).offset_rad == pytest.approx(-R35)


def test_a_held_half_speed_is_kept_while_it_clears():
    # Crossing from starboard, 90 m to starboard and 60 m ahead at 3 m/s: 80 degrees at half
    # speed is the smallest alteration that passes astern of it by the domain.
    sup = supervisor()
    d = north(sup, Target(1, 90.0, 60.0, -3.0, 0.0))
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(-math.radians(80.0)), 0.5)
    # Later it is 60 m dead ahead: 80 degrees clears (astern) at either speed, the path's
    # course does not; the half speed is held (a readable manoeuvre: no speed back and forth).
    tg = Target(1, 0.0, 60.0, -3.0, 0.0)
    c = -math.radians(80.0)  # (decided turned a quarter: the path's course is 0)
    assert sup._clears(0.0, 0.0, c, CRUISE, east(tg), True)
    assert sup._clears(0.0, 0.0, c, 0.5 * CRUISE, east(tg), True)
    assert not sup._clears(0.0, 0.0, 0.0, 0.5 * CRUISE, east(tg), True)
    d = north(sup, tg, yaw=NORTH - math.radians(80.0), speed=0.5 * CRUISE)
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(-math.radians(80.0)), 0.5)


def test_a_crossing_give_way_vessel_keeps_astern_when_it_pauses_and_when_it_holds():
    # Giving way to a ship crossing from starboard: 35 degrees to starboard, held.
    def giving_way():
        sup = supervisor()
        d = north(sup, Target(1, 600.0, 600.0, -5.0, 0.0))
        assert d.types[1] == 'crossing-give-way' and d.offset_rad == pytest.approx(-R35)
        return sup
    # The path's course would pass 71 m off (clear by 1.2 domain) but across its bow:
    # no pause (the alteration held, or a larger one).
    ahead = Target(1, 300.0, 200.0, -5.0, 0.0)
    sup = giving_way()
    assert sup._clears(0.0, 0.0, NORTH, CRUISE, ahead, False, 1.2)
    assert not sup._clears(0.0, 0.0, NORTH, CRUISE, ahead, True, 1.2)
    assert north(sup, ahead, yaw=NORTH - R35).offset_rad <= -R35 + 1e-9
    # The held alteration would pass clear, but ahead of it: no larger one at cruise or half
    # speed passes astern, and the vessel takes all way off (Rule 8(e)), the held 35 degrees
    # kept: stopped, it lets the target pass ahead (89 m off).
    sup = giving_way()
    closing = Target(1, 100.0, 400.0, -2.0, -4.0)
    assert sup._clears(0.0, 0.0, NORTH - R35, CRUISE, closing, False)
    assert not sup._clears(0.0, 0.0, NORTH - R35, CRUISE, closing, True)
    d = north(sup, closing, yaw=NORTH - R35)
    assert (d.offset_rad, d.speed_factor) == (pytest.approx(-R35), 0.0)
    assert d.roles[1] == 'give-way'
    # Stopped, it waits, one order tick by tick: all way off, the 35 degrees held (no pause
    # parallel to the path at no speed, which would hide the turn), until the target is past
    # and clear and the encounter ends.
    orders = []
    for k in range(0, 100, 10):
        tg = Target(1, 100.0 - 2.0 * k, 400.0 - 4.0 * k, -2.0, -4.0)
        d = north(sup, tg, yaw=NORTH - R35, speed=0.0)
        orders.append((round(d.offset_rad, 12), d.speed_factor, d.active))
    assert orders == [(round(-R35, 12), 0.0, True)] * 9 + [(0.0, 1.0, False)]


def test_a_stopped_vessel_lets_a_crossing_target_pass_ahead():
    # Stopped, the own velocity along the relative position at the closest approach is 0:
    # the vessel does not cross ahead (Rule 15), on whatever course. Here the target's
    # closest approach is square abeam, where the test was decided by the rounding before.
    sup = supervisor()
    tg = Target(1, 300.0, 200.0, -5.0, 0.0)
    for course in (0.0, NORTH, math.pi, -NORTH):
        assert sup._abaft(0.0, 0.0, course, 0.0, tg, 60.0)
        assert sup._clears(0.0, 0.0, course, 0.0, tg, True)
    # Under way the sign decides: north at 5 m/s, 40 s on, it is 100 m ahead of it on its track.
    assert not sup._abaft(0.0, 0.0, NORTH, CRUISE, tg, 40.0)
    assert not sup._abaft(0.0, 0.0, NORTH, 0.5, tg, 40.0)  # slow, but under way


def test_a_slow_vessel_under_way_pauses_parallel_to_its_path():
    # Cruising at 1 m/s, half speed is 0.5 m/s: under way, so the pause is taken once the
    # path's course clears (only a vessel stopped holds its turn instead).
    sup = RuleSupervisor(RuleParams(), 6.0, 1.0)
    enc = _Encounter('give-way', -R35, 0.5, -R35)
    sup._steer(enc, 0.0, 0.0, 0.0, Target(1, 1000.0, 1000.0, 0.0, 0.0), 'head-on', True)
    assert (enc.steer_rad, enc.offset_rad, enc.speed_factor) == (0.0, -R35, 0.5)
    enc = _Encounter('give-way', -R35, 0.0, -R35)
    sup._steer(enc, 0.0, 0.0, 0.0, Target(1, 1000.0, 1000.0, 0.0, 0.0), 'head-on', True)
    assert (enc.steer_rad, enc.speed_factor) == (-R35, 0.0)


# The overtaking ship of test_rule_supervisor: on the starboard quarter, acting at once; alone
# the own ship turns away from it, to port.
OVERTAKER = Target(1, 36.0, -60.0, -0.6, 8.0)


def test_no_turn_to_port_while_standing_on_for_a_ship_crossing_from_port():
    assert north(supervisor(), OVERTAKER).offset_rad > 0.0
    sup = supervisor()
    crossing = Target(2, -600.0, 600.0, 5.0, 0.0)
    assert north(sup, crossing).roles[2] == 'stand-on'
    # The crossing ship in an encounter already (standing on for it, not acting: Rule 17(c)
    # then forbids a turn to port for a vessel on one's own port side).
    d = north(sup, OVERTAKER, Target(2, -595.0, 600.0, 5.0, 0.0))
    assert d.roles == {1: 'stand-on-acting', 2: 'stand-on'} and d.offset_rad < 0.0


def test_the_type_judged_this_tick_decides_whether_a_turn_to_port_is_allowed():
    # A ship ahead first judged as one the own ship overtakes (no constraint), then met
    # head-on 200 s away (within twice the horizon): no turn to port from the overtaker.
    # (The ship ahead is judged first: its number is the lower.)
    sup = supervisor()
    assert north(sup, Target(1, 0.0, 2500.0, 0.0, 4.9)).types[1] == 'overtaking-give-way'
    d = north(sup, Target(1, 0.0, 2000.0, 0.0, -5.0),
              Target(2, OVERTAKER.x, OVERTAKER.y, OVERTAKER.vx, OVERTAKER.vy))
    assert d.types[1] == 'head-on' and d.roles[1] == 'none'
    assert d.roles[2] == 'stand-on-acting' and d.offset_rad < 0.0
    # A ship lying still 800 m ahead (160 s) is one to overtake: the turn to port is allowed.
    d = north(supervisor(), OVERTAKER, Target(2, 0.0, 800.0, 0.0, 0.0))
    assert d.roles == {1: 'stand-on-acting', 2: 'none'} and d.offset_rad > 0.0


@pytest.mark.parametrize('course_deg', [0.0, 30.0, 135.0, -100.0])
@pytest.mark.parametrize('lateral', [-10.0, 10.0])
def test_being_overtaken_the_other_side_at_the_same_size_before_a_larger_one(
        course_deg, lateral):
    # 200 m astern, 10 m to starboard (-) or port (+), overtaking at 10 m/s and converging
    # at 2 m/s: turning toward the side it converges to does not clear at 35 degrees, the
    # other side does. Turned to every course and moved away from the origin.
    c = math.radians(course_deg)
    ahead, left = (math.cos(c), math.sin(c)), (-math.sin(c), math.cos(c))
    ox, oy = 500.0, 200.0
    tg = Target(1, ox - 200.0 * ahead[0] + lateral * left[0],
                oy - 200.0 * ahead[1] + lateral * left[1],
                10.0 * ahead[0] - math.copysign(2.0, lateral) * left[0],
                10.0 * ahead[1] - math.copysign(2.0, lateral) * left[1])
    sup = supervisor()
    first = math.copysign(1.0, lateral) * -1.0  # away from it: starboard when it is on port
    assert not sup._clears(ox, oy, c + first * R35, CRUISE, tg, False)
    assert sup._clears(ox, oy, c - first * R35, CRUISE, tg, False)
    assert sup._alteration(ox, oy, c, tg, 'overtaking-stand-on') == (
        pytest.approx(-first * R35), 1.0)


@pytest.mark.parametrize('course_deg', [0.0, 30.0, 135.0, -100.0])
def test_being_overtaken_a_held_turn_to_port_stays_to_port(course_deg):
    # A ship far on the port quarter (it would have the own ship turn to starboard first):
    # the held alteration to port is kept to port.
    c = math.radians(course_deg)
    ahead, left = (math.cos(c), math.sin(c)), (-math.sin(c), math.cos(c))
    ox, oy = 500.0, 200.0
    tg = Target(1, ox - 800.0 * ahead[0] + 500.0 * left[0],
                oy - 800.0 * ahead[1] + 500.0 * left[1], 6.0 * ahead[0], 6.0 * ahead[1])
    sup = supervisor()
    assert sup._alteration(ox, oy, c, tg, 'overtaking-stand-on') == (pytest.approx(-R35), 1.0)
    assert sup._alteration(ox, oy, c, tg, 'overtaking-stand-on', R35) == (
        pytest.approx(R35), 1.0)


def test_the_last_resort_s_speed_is_the_one_that_passes_farthest_and_never_slower_overtaken():
    # Nothing clears a 200 m domain: 90 degrees to starboard (east), at the speed whose closest
    # approach is largest. A ship on the port quarter, 141 m off, at (4, 2) m/s: at 5 m/s it
    # passes 134.2 m off, at 2.5 m/s 20.0 m, stopped 44.7 m (and at 0.2 m/s 41.9 m).
    sup = supervisor(params=RuleParams(domain_m=200.0))
    tg = Target(1, -100.0, -100.0, 4.0, 2.0)
    assert [round(sup._miss(0.0, 0.0, 0.0, s, tg), 1) for s in (5.0, 2.5, 0.0, 0.2)] == [
        134.2, 20.0, 44.7, 41.9]
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'head-on') == (-math.pi / 2, 1.0)
    # Being overtaken by one from that quarter at (6, 2) m/s: stopped it would pass 63.2 m
    # off, at full speed 44.7 m; an overtaken vessel does not slow down for it (Rule 17).
    tg = Target(1, -100.0, -100.0, 6.0, 2.0)
    assert round(sup._miss(0.0, 0.0, 0.0, 0.0, tg), 1) == 63.2
    assert round(sup._miss(0.0, 0.0, 0.0, CRUISE, tg), 1) == 44.7
    assert sup._alteration(0.0, 0.0, NORTH, tg, 'overtaking-stand-on') == (-math.pi / 2, 1.0)
