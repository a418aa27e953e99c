"""The rule-aware mode in the guidance: constructed one-target runs of a lone leader, and parts."""

import math

import pytest
from usv_guidance.guidance import UsvGuidance
from usv_guidance.params import GuidanceParams
from usv_guidance.rules.mode import MAX_SWING_RAD, ModeParams, RETURN_RAD, RuleMode
from usv_guidance.rules.supervisor import RuleDecision
from usv_msgs_py.domain import ObstacleObservation, UsvLimits, UsvState, WaypointPath
from usv_msgs_py.geometry import wrap_to_pi

DT = 0.1
CRUISE = 0.8 * 7.0  # the leader's cap: leader_speed_ratio x v_max
TCA = 120.0  # the target reaches the meeting point on the path then


def sail(course, speed, colregs=True, method='eaw', seconds=240.0, give_way_at=None):
    """
    Sail a lone leader east along y = 0 at 5.6 m/s against one target; return the figures.

    The target, on ``course`` [rad] at ``speed``, would meet it on the path at TCA s. With
    ``give_way_at`` [s] the target itself turns 60 degrees to starboard then (a give-way
    vessel acting).
    """
    path = WaypointPath.from_points([(0.0, 0.0), (3000.0, 0.0)])
    g = UsvGuidance(1, 1, UsvLimits(t_r_s=6.0, v_max_mps=7.0), method,
                    GuidanceParams(colregs=colregs, fov_radius_m=150.0), path, DT)
    x = y = yaw = 0.0
    v = CRUISE
    mx = CRUISE * TCA
    tx, ty = mx - speed * TCA * math.cos(course), -speed * TCA * math.sin(course)
    closest, swing, first, speeds = math.inf, 0.0, None, []
    for k in range(int(seconds / DT)):
        t = k * DT
        if give_way_at is not None and abs(t - give_way_at) < DT / 2:
            course -= math.radians(60.0)
        stamp = k * 100_000_000
        # AIS-like reports at any range (the field itself still acts within d = 150 m).
        out = g.step({1: UsvState(x, y, yaw, v, stamp_ns=stamp)},
                     [ObstacleObservation(7, tx, ty, stamp)])
        v = out.command.speed
        yaw += out.command.yaw_rate * DT
        x, y = x + v * math.cos(yaw) * DT, y + v * math.sin(yaw) * DT
        tx, ty = tx + speed * math.cos(course) * DT, ty + speed * math.sin(course) * DT
        closest = min(closest, math.hypot(tx - x, ty - y))
        swing = max(swing, abs(wrap_to_pi(yaw)))
        speeds.append(v)
        if first is None and abs(yaw) > math.radians(1.0):
            first = (t, yaw)
        if first is not None and t < first[0] + 30.0 and abs(yaw) > abs(first[1]):
            first = (first[0], yaw)  # the largest heading of the first alteration's 30 s
    return {'closest': closest, 'swing': swing, 'first': first, 'y': y, 'speeds': speeds,
            'allowed': g.rules.swings_allowed if g.rules else None}


@pytest.mark.parametrize('name, course, speed', [
    ('head-on', math.pi, 5.0),
    ('crossing from starboard', math.pi / 2, 5.0),
    ('overtaking', 0.0, 2.0),
])
def test_give_way_is_early_readable_to_starboard_and_back_to_the_path(name, course, speed):
    r = sail(course, speed)
    t_first, heading = r['first']
    assert t_first < TCA - 60.0, name  # early: a minute and more before the CPA
    assert heading <= -math.radians(30.0), name  # Rules 8, 14, 15: 30 degrees to starboard
    assert r['closest'] >= 50.0, name  # the domain
    assert r['swing'] <= MAX_SWING_RAD and r['allowed'] == 0, name
    assert abs(r['y']) < 2.0, name  # back on the path


def test_stand_on_holds_course_and_speed_while_the_give_way_vessel_acts():
    # From port, crossing: the target gives way 60 s before the CPA; we hold on.
    r = sail(-math.pi / 2, 5.0, give_way_at=TCA - 60.0)
    assert r['first'] is None  # never off the path's course by a degree
    assert min(r['speeds']) == pytest.approx(CRUISE)


def test_stand_on_acts_to_starboard_when_the_give_way_vessel_does_not():
    r = sail(-math.pi / 2, 5.0)
    t_first, heading = r['first']
    assert TCA - 11.0 * 6.0 < t_first < TCA  # within act_tr = 10 t_r of the CPA, not before
    assert heading < 0.0  # Rule 17(c): not to port for a vessel on our port side
    assert r['closest'] >= 40.0 and r['swing'] <= MAX_SWING_RAD


def test_the_heading_is_held_within_90_degrees_unless_free():
    mode = RuleMode(ModeParams(), 6.0, CRUISE, True)
    assert mode.limit_heading(1.0, 0.0, False) == 1.0
    assert mode.limit_heading(2.5, 0.0, False) == MAX_SWING_RAD
    assert mode.limit_heading(-2.5, 0.0, False) == -MAX_SWING_RAD
    assert mode.limit_heading(-0.8, 1.0, False) == pytest.approx(1.0 - MAX_SWING_RAD)
    assert mode.limit_heading(-2.5, 1.0, False) == 1.0 + MAX_SWING_RAD  # the nearer side
    assert mode.swings_allowed == 0
    assert mode.limit_heading(2.5, 0.0, True) == 2.5 and mode.swings_allowed == 1
    # Exactly 90 degrees off is not past them: not counted, free or not.
    assert mode.limit_heading(MAX_SWING_RAD, 0.0, True) == MAX_SWING_RAD
    assert mode.limit_heading(-MAX_SWING_RAD, 0.0, True) == -MAX_SWING_RAD
    assert mode.swings_allowed == 1


def test_the_reference_is_the_altered_course_or_the_los_point_at_most_45_degrees_off():
    mode = RuleMode(ModeParams(), 6.0, CRUISE, True)
    assert mode.reference(0.0, 0.0, 0.0, (30.0, 10.0), 50.0) == (30.0, 10.0)  # LOS
    far = mode.reference(0.0, -300.0, 0.0, (10.0, 0.0), 50.0)  # LOS 88 degrees off
    assert math.atan2(far[1] + 300.0, far[0]) == pytest.approx(RETURN_RAD)
    mode.decision = RuleDecision(-math.radians(30.0), 1.0, {}, {}, True)
    alt = mode.reference(0.0, 0.0, 0.0, (30.0, 10.0), 50.0)
    assert alt == pytest.approx((50.0 * math.cos(math.radians(30.0)),
                                 -50.0 * math.sin(math.radians(30.0))))
    mode.decision = RuleDecision(0.0, 1.0, {}, {}, True)  # parallel to the path
    assert mode.reference(0.0, -80.0, 0.0, (30.0, 0.0), 50.0) == (50.0, -80.0)


def test_followers_have_no_supervisor_and_the_mode_is_off_by_default():
    assert RuleMode(ModeParams(), 6.0, CRUISE, False).decide(0, 0, 0, 1, 0, (), 0.0) is None
    path = WaypointPath.from_points([(0.0, 0.0), (1000.0, 0.0)])
    g = UsvGuidance(1, 1, UsvLimits(6.0, 7.0), 'eaw', GuidanceParams(), path, DT)
    assert g.rules is None and g.step({1: UsvState(0.0, 0.0, 0.0, 5.0)}, []).rules is None


def test_bad_values_are_refused():
    for bad in (0.0, -1.0, math.inf, True, 'x'):
        with pytest.raises(ValueError, match='close_quarters_m'):
            ModeParams(close_quarters_m=bad)
    for bad in (-0.5, math.nan, math.inf, True, 'x'):
        with pytest.raises(ValueError, match='close_quarters_tr'):
            ModeParams(close_quarters_tr=bad)
    assert ModeParams(close_quarters_tr=0).close_quarters_tr == 0.0
    for bad in (1, 'yes', None):
        with pytest.raises(ValueError, match='colregs must be true or false'):
            GuidanceParams(colregs=bad)
    # The rule layer's own tunables are the mode's too, checked by name.
    with pytest.raises(ValueError, match='^domain_m must be'):
        ModeParams(domain_m=-1.0)
    with pytest.raises(ValueError, match='^offsets_deg must be'):
        ModeParams(offsets_deg=[50.0, 40.0])


def test_the_mode_s_rule_layer_has_the_mode_s_tunables():
    from usv_guidance.rules.supervisor import RuleParams
    from usv_msgs_py.ros.params import ivar_docs
    params = ModeParams(domain_m=80.0, offsets_deg=[40, 60], close_quarters_m=20.0)
    assert isinstance(params, RuleParams) and params.offsets_deg == (40.0, 60.0)
    leader = RuleMode(params, 6.0, CRUISE, True)
    assert leader.supervisor.params is params and leader.supervisor.params.domain_m == 80.0
    # A target 60 m off a reciprocal course: a risk inside an 80 m domain, none in 50 m.
    from usv_guidance.rules.supervisor import Target
    target = [Target(1, 60.0, 1000.0, 0.0, -5.0)]
    assert leader.decide(0.0, 0.0, math.pi / 2, CRUISE, math.pi / 2, target, 0.0).active
    assert not RuleMode(ModeParams(), 6.0, CRUISE, True).decide(
        0.0, 0.0, math.pi / 2, CRUISE, math.pi / 2, target, 0.0).active
    # Every field documented, the inherited ones by the rule layer's docstring (the node's
    # parameter descriptions).
    docs = ivar_docs(ModeParams)
    assert set(docs) == {'close_quarters_m', 'close_quarters_tr', 'domain_m', 'horizon_tr',
                         'act_tr', 'offsets_deg', 'margin_deg', 'slow_factor', 'resume_margin'}
    assert docs['domain_m'].startswith('the closest approach between hulls')


def test_targets_of_carries_ids_and_hull_clearances_and_the_limits_hold_at_their_edges():
    from types import SimpleNamespace as Motion
    from usv_guidance.rules.mode import targets_of
    from usv_guidance.rules.supervisor import Target
    motions = {4: Motion(x=1.0, y=2.0, vx=3.0, vy=4.0), 2: None,
               3: Motion(x=-1.0, y=0.5, vx=0.0, vy=-2.0)}
    want = (Target(3, -1.0, 0.5, 0.0, -2.0, 0.0), Target(4, 1.0, 2.0, 3.0, 4.0, 7.5))
    assert targets_of(motions, {4: 7.5}) == want
    ModeParams(close_quarters_m=0.5)
    mode = RuleMode(ModeParams(), 6.0, CRUISE, True)
    # Exactly 90 degrees off is within the limit (not counted); each free swing counts.
    assert mode.limit_heading(1.0 + MAX_SWING_RAD, 1.0, False) == 1.0 + MAX_SWING_RAD
    assert mode.swings_allowed == 0
    mode.limit_heading(2.5, 0.0, True)
    mode.limit_heading(-2.5, 0.0, True)
    assert mode.swings_allowed == 2
    # Away from the origin and off a north or east path: the LOS point exactly 45 degrees off
    # is taken as it is; 50 degrees off, the point on the 45-degree line.
    course, x, y = 0.7, 300.0, -200.0
    on = (x + 100.0 * math.cos(course + RETURN_RAD), y + 100.0 * math.sin(course + RETURN_RAD))
    assert mode.reference(x, y, course, on, 50.0) == on
    off = (x + 100.0 * math.cos(course - math.radians(50.0)),
           y + 100.0 * math.sin(course - math.radians(50.0)))
    ref = mode.reference(x, y, course, off, 50.0)
    assert math.atan2(ref[1] - y, ref[0] - x) == pytest.approx(course - RETURN_RAD)


def test_close_quarters_by_distance_and_by_the_time_to_a_close_approach():
    from usv_guidance.rules.supervisor import Target
    mode = RuleMode(ModeParams(), 6.0, CRUISE, False)  # followers use it too
    far = 100.0
    # By distance (between the hulls), whatever the motion: under 30 m, not at it.
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, 29.999, None)
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, 30.0, None)
    # By time: 100 m dead ahead closing at 5 + 11.6 m/s meets the hull in 6.02 s; 16.7 m/s:
    # 5.99 s, inside one t_r (6 s).
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, -11.6, 0.0))
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, -11.7, 0.0))
    # Passing: the closest approach under 30 m counts, at 30 m not; with the hulls' radii
    # taken off (40 m between centres, 15 m of hulls: 25 m between the hulls).
    fast = -20.0  # 4 s to the closest approach
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 29.9, fast, 0.0))
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 30.0, fast, 0.0))
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far,
                                  Target(1, far, 40.0, fast, 0.0, clearance_m=15.0))
    # Opening (the closest approach is past) or lying still relative to it: not by time.
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, -far, 0.0, -20.0, 0.0))
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, 5.0, 0.0))
    # The horizon scales with t_r, and 0 turns the time test off.
    slow = RuleMode(ModeParams(), 12.0, CRUISE, False)
    assert slow.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, -11.6, 0.0))
    off = RuleMode(ModeParams(close_quarters_tr=0.0), 6.0, CRUISE, False)
    assert not off.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, -40.0, 0.0))
    assert off.at_close_quarters(0.0, 0.0, 5.0, 0.0, 29.0, Target(1, 29.0, 0.0, 0.0, 0.0))


def test_close_quarters_by_time_away_from_the_origin_and_on_its_edges():
    from usv_guidance.rules.supervisor import Target
    mode = RuleMode(ModeParams(), 5.0, CRUISE, False)
    ox, oy, far = 300.0, -200.0, 100.0
    # Sailing north-east at (3, 4) m/s; the target 100 m ahead on that line at -(12, 16):
    # 100 m at 25 m/s, 4 s, inside one t_r (5 s); 25 m to one side of the line it passes
    # 25 m off (under 30), 40 m to the side 40 m off.
    ahead = (ox + 60.0, oy + 80.0)
    side = (-0.8, 0.6)  # unit, to port of (0.6, 0.8)
    for off, near in ((0.0, True), (25.0, True), (40.0, False)):
        tg = Target(1, ahead[0] + off * side[0], ahead[1] + off * side[1], -12.0, -16.0)
        assert mode.at_close_quarters(ox, oy, 3.0, 4.0, far, tg) is near, off
    # Under a second away (35 m off at 40 m/s closing) counts; exactly one t_r away counts
    # (100 m at 5 + 15 m/s: 5 s), a hair over it not.
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, 35.0, Target(1, 35.0, 0.0, -35.0, 0.0))
    assert mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far, Target(1, far, 0.0, -15.0, 0.0))
    assert not mode.at_close_quarters(0.0, 0.0, 5.0, 0.0, far,
                                      Target(1, far + 1e-9, 0.0, -15.0, 0.0))
