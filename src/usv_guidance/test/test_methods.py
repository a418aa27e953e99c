"""SB-MPC and the COLREGs velocity obstacle on constructed one-target encounters."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from usv_guidance.methods.avoid import Avoider, AVOIDERS
from usv_guidance.methods.sbmpc import Behaviour, Sbmpc, SbmpcParams
from usv_guidance.methods.vo import choose, conflict_time, VoParams
from usv_guidance.rules.supervisor import Target
from usv_msgs_py.domain import Command, UsvLimits, UsvState

W_MAX, A_MAX, V = 0.5, 0.5, 5.0


def head_on():
    """Return a target 400 m ahead heading west (own: the origin, east at 5 m/s)."""
    return Target(1, 400.0, 0.0, -5.0, 0.0)


def crossing_from_starboard():
    """Return a target 300 m ahead and to starboard heading north: both at (300, 0) at 60 s."""
    return Target(1, 300.0, -300.0, 0.0, 5.0)


def overtaker_abeam():
    """Return a faster target astern, 60 m to port, overtaking on a parallel course (clear)."""
    return Target(1, -200.0, 60.0, 8.0, 0.0)


def _sbmpc(target):
    return Sbmpc().behaviour(0.0, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [target])


def test_sbmpc_turns_to_starboard_head_on_and_gives_way_to_a_crossing_target():
    b = _sbmpc(head_on())
    assert b.chi_rad < 0.0  # starboard (REP 103: clockwise)
    b = _sbmpc(crossing_from_starboard())
    assert b.chi_rad <= 0.0 and (b.chi_rad < 0.0 or b.speed_factor < 1.0)
    b = _sbmpc(overtaker_abeam())
    assert (b.chi_rad, b.speed_factor) == (0.0, 1.0)  # nothing at risk: hold
    assert _sbmpc(Target(1, 5000.0, 5000.0, 0.0, 0.0)).chi_rad == 0.0  # nothing near


def test_sbmpc_holds_its_choice_for_the_period_and_charges_a_port_turn_its_penalty():
    mpc = Sbmpc()
    first = mpc.behaviour(0.0, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [head_on()])
    again = mpc.behaviour(4.9, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [])
    assert again is first  # re-decided every period_s only
    later = mpc.behaviour(5.0, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [])
    assert later is not first and later.chi_rad == 0.0 and later.speed_factor == 1.0
    # A port offset against a head-on target costs kappa more than its mirror image.
    p = SbmpcParams()
    port = mpc.cost(0.0, 0.0, 0.0, V, math.radians(30.0), V, W_MAX, A_MAX, [head_on()], True)
    assert port >= p.kappa


def test_sbmpc_avoids_land_in_its_cost():
    # Land everywhere north of y = 30 m: a port offset heads for it.
    def land(x, y):
        return max(30.0 - y, 0.0)
    mpc = Sbmpc()
    port = mpc.cost(0.0, 0.0, 0.0, V, math.radians(60.0), V, W_MAX, A_MAX, [], False, land)
    ahead = mpc.cost(0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [], False, land)
    assert port > ahead == 0.0


def _vo(target, params=VoParams(reach_s=2.0)):
    return choose(0.0, 0.0, 0.0, V, 0.0, V, 7.0, W_MAX, A_MAX, [target], params)


def test_vo_turns_to_starboard_head_on_and_passes_astern_of_a_crossing_target():
    heading, speed, ok = _vo(head_on())
    assert ok and heading < 0.0
    heading, speed, ok = _vo(crossing_from_starboard())
    t = crossing_from_starboard()
    rvx, rvy = speed * math.cos(heading) - t.vx, speed * math.sin(heading) - t.vy
    assert ok and t.x * rvy - t.y * rvx <= 0.0  # it keeps the target to port: astern of it
    assert conflict_time(0.0, 0.0, speed * math.cos(heading), speed * math.sin(heading), t,
                         VoParams().margin_m, VoParams().horizon_s) is None
    assert _vo(overtaker_abeam()) == (0.0, V, True)  # clear: the desired velocity


def test_vo_keeps_to_the_limits_and_falls_back_to_the_latest_conflict():
    p = VoParams()
    heading, speed, ok = choose(0.0, 0.0, 0.0, 2.0, math.pi / 2, 2.0, 7.0, 0.1, 0.2,
                                [Target(1, 0.0, 300.0, 0.0, -5.0)], p)
    # The desired course (north) is blocked by a target coming down it; the rest within
    # 0.1 rad of east and 0.2 m/s of 2 m/s.
    assert abs(heading) <= 0.1 + 1e-12 and 1.8 - 1e-12 <= speed <= 2.2 + 1e-12
    # Boxed in (a target on top of us): no admissible velocity, a finite fallback.
    heading, speed, ok = choose(0.0, 0.0, 0.0, 2.0, 0.0, 2.0, 7.0, 0.1, 0.2,
                                [Target(1, 5.0, 0.0, 0.0, 0.0)], p)
    assert not ok and math.isfinite(heading) and math.isfinite(speed)


finite = st.floats(-1e4, 1e4, allow_nan=False)
speeds = st.floats(0.0, 20.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(finite, finite, st.floats(-10.0, 10.0), speeds, st.floats(-10.0, 10.0), speeds,
       st.lists(st.tuples(finite, finite, st.floats(-20.0, 20.0), st.floats(-20.0, 20.0),
                          st.floats(0.0, 50.0)), max_size=3))
def test_no_nan_from_any_finite_input(x, y, yaw, speed, course, speed_d, raw):
    targets = [Target(k, *r) for k, r in enumerate(raw)]
    h, s, _ = choose(x, y, yaw, speed, course, speed_d, 7.0, W_MAX, A_MAX, targets)
    assert math.isfinite(h) and 0.0 <= s <= 7.0
    b = Sbmpc(SbmpcParams(horizon_s=10.0)).behaviour(0.0, x, y, yaw, speed, course, speed_d,
                                                     W_MAX, A_MAX, targets)
    assert math.isfinite(b.chi_rad) and 0.0 <= b.speed_factor <= 1.0
    assert math.isfinite(b.cost)


@pytest.mark.parametrize('target', [head_on(), crossing_from_starboard()])
def test_the_two_agree_on_the_side(target):
    b = _sbmpc(target)
    heading, _, _ = _vo(target)
    assert b.chi_rad <= 0.0 and heading <= 0.0


def _guidance(method):
    from usv_guidance.guidance import UsvGuidance
    from usv_guidance.params import GuidanceParams
    from usv_msgs_py.domain import UsvLimits, WaypointPath

    path = WaypointPath.from_points([(0.0, 0.0), (2000.0, 0.0)])
    return UsvGuidance(1, 1, UsvLimits(6.0, 7.0), method, GuidanceParams(), path, 0.1)


def test_the_methods_in_the_guidance_head_on_and_clear():
    from usv_guidance.methods.avoid import AVOIDERS
    from usv_guidance.params import METHODS, PAPER_METHODS
    from usv_msgs_py.domain import ObstacleObservation, UsvState

    assert METHODS == PAPER_METHODS + AVOIDERS
    for method in AVOIDERS:
        g, ref = _guidance(method), _guidance('unweighted')
        # Nothing in sight: the command is the unweighted field's, to the bit.
        for k in range(5):
            me = {1: UsvState(100.0 + k, 0.0, 0.0, 5.0, 0.0, k * 100_000_000)}
            assert g.step(me, []).command == ref.step(me, []).command
        # A target coming down the path, 300 m ahead: both turn to starboard (clockwise).
        turned = []
        for k in range(5, 40):
            t_ns = k * 100_000_000
            me = {1: UsvState(100.0, 0.0, 0.0, 5.0, 0.0, t_ns)}
            det = [ObstacleObservation(7, 400.0 - 5.0 * k * 0.1, 0.0, t_ns)]
            turned.append(g.step(me, det).command.yaw_rate)
        assert min(turned) < 0.0 and max(turned) <= 1e-12, (method, turned)
    import pytest as _pytest
    with _pytest.raises(ValueError, match='method must be one of'):
        _guidance('apf')


# The avoider on top of the field's command (usv_guidance.methods.avoid), with the method's
# choice fixed by a stand-in so that the command law's arithmetic is checked by hand.
T_R = 20.0  # a_max = 1.0 m/s^2, omega_max = 0.5 rad/s


class _FixedBehaviour:
    """Stands in for Sbmpc: returns one behaviour and records what it was asked with."""

    def __init__(self, chi_rad, speed_factor):
        self.b = Behaviour(chi_rad, speed_factor, 0.0)
        self.calls = []

    def behaviour(self, *args):
        self.calls.append(args)
        return self.b


def _avoid(method, me, force=(2.0, 0.0), nominal=Command(5.0, 0.01, 77), targets=(),
           cap=6.0, land=None, **kw):
    avoider = kw.pop('avoider', None) or Avoider(method, **kw)
    return avoider.command(me, force, nominal, 12.5, list(targets), UsvLimits(T_R, 8.0), cap,
                           0.5, 0.1, land)


def test_the_avoider_refuses_an_unknown_method():
    with pytest.raises(ValueError, match=r"^no avoider 'eaw'; known: sbmpc, vo$"):
        Avoider('eaw')
    assert AVOIDERS == ('sbmpc', 'vo') and Avoider('vo').method == 'vo'


@pytest.mark.parametrize('chi, factor, speed, want', [
    # course = 0 + chi; heading error chi - 0.1; yaw rate 0.5 x error (under 0.5 rad/s);
    # speed: factor x 5 m/s within 4.0 +- 1.0 x 0.1 m/s, at most the 6 m/s cap, at least 0.
    (0.3, 1.0, 4.0, (4.1, 0.1)),        # faster than a_max allows: +0.1 m/s
    (0.3, 0.5, 4.0, (3.9, 0.1)),        # slower: -0.1 m/s
    (-0.4, 0.5, 2.5, (2.5, -0.25)),     # 2.5 m/s reachable: as chosen
    (1.0, 0.0, 0.05, (0.0, 0.45)),      # a stop, never below 0 m/s
    (0.2, 1.0, -1.0, (0.1, 0.05)),      # sailing astern counts as 0 m/s
    (2.0, 1.4, 6.0, (6.0, 0.5)),        # the cap, and omega_max
])
def test_the_avoider_steers_to_the_chosen_course_and_speed_within_the_limits(chi, factor, speed,
                                                                             want):
    fixed = _FixedBehaviour(chi, factor)
    avoider = Avoider('sbmpc')
    avoider.sbmpc = fixed
    cmd, dpsi = _avoid('sbmpc', UsvState(0.0, 0.0, 0.1, speed), avoider=avoider)
    assert dpsi == pytest.approx(chi - 0.1, abs=1e-12)
    assert (cmd.speed, cmd.yaw_rate, cmd.stamp_ns) == pytest.approx((*want, 77), abs=1e-12)


def test_the_avoider_asks_sbmpc_with_the_fields_course_the_clock_and_the_land():
    def land(x, y):
        return 100.0
    for force, course in [((2.0, 1.0), math.atan2(1.0, 2.0)), ((0.5, 0.2), math.atan2(0.2, 0.5)),
                          ((0.0, 0.0), 0.1)]:  # no force: the present heading
        fixed = _FixedBehaviour(0.0, 1.0)
        avoider = Avoider('sbmpc')
        avoider.sbmpc = fixed
        nominal = Command(5.0, 0.01, 77)
        cmd, dpsi = _avoid('sbmpc', UsvState(3.0, 4.0, 0.1, 4.0), force=force, nominal=nominal,
                           targets=[head_on()], land=land, avoider=avoider)
        assert cmd is nominal and dpsi is None  # course and speed kept: the field's command
        (now, x, y, yaw, speed, course_d, speed_d, w, a, targets, land_fn), = fixed.calls
        assert (now, x, y, yaw, speed, speed_d, w, a) == (12.5, 3.0, 4.0, 0.1, 4.0, 5.0, 0.5, 1.0)
        assert course_d == pytest.approx(course, abs=1e-12)
        assert targets == [head_on()] and land_fn is land
    for chi, factor in [(1.0, 1.0), (0.0, 2.0), (0.0, 0.5)]:
        fixed = _FixedBehaviour(chi, factor)
        avoider = Avoider('sbmpc')
        avoider.sbmpc = fixed
        cmd, dpsi = _avoid('sbmpc', UsvState(0.0, 0.0, 0.0, 5.0), avoider=avoider)
        assert dpsi == chi and cmd.speed == pytest.approx(5.0 + (0.1 if factor > 1 else
                                                                 -0.1 if factor < 1 else 0))


def test_the_avoider_keeps_the_fields_command_when_vo_keeps_its_velocity(monkeypatch):
    from usv_guidance.methods import avoid
    answers, calls = [], []

    def fake_choose(*args):
        calls.append(args)
        return answers.pop(0)
    monkeypatch.setattr(avoid, 'choose', fake_choose)
    me = UsvState(0.0, 0.0, 0.1, 4.0)
    params = VoParams(reach_s=2.0)
    for nominal, answer in [(Command(5.0, 0.01, 7), (0.0, 5.0, True)),
                            (Command(-1.0, 0.0, 7), (0.0, 0.0, True)),    # speed at least 0
                            (Command(9.0, 0.0, 7), (0.0, 6.0, True))]:    # at most the cap
        answers.append(answer)
        cmd, dpsi = _avoid('vo', me, nominal=nominal, targets=[head_on()], vo=params)
        assert cmd is nominal and dpsi is None
        assert calls[-1][:8] == (0.0, 0.0, 0.1, 4.0, 0.0, nominal.speed, 6.0, 0.5)
        assert calls[-1][8:] == (1.0, [head_on()], params)
    for answer, want in [((0.3, 5.0, True), (4.1, 0.1)), ((0.0, 3.0, True), (3.9, -0.05))]:
        answers.append(answer)
        cmd, dpsi = _avoid('vo', me, targets=[head_on()])
        assert (cmd.speed, cmd.yaw_rate, cmd.stamp_ns) == pytest.approx((*want, 77), abs=1e-12)
    # No target: the field's command, and no search at all.
    n = len(calls)
    nominal = Command(5.0, 0.01, 7)
    assert _avoid('vo', me, nominal=nominal) == (nominal, None) and len(calls) == n


def test_the_avoider_runs_the_method_it_was_made_for():
    me, nominal = UsvState(0.0, 0.0, 0.0, 5.0), Command(5.0, 0.0, 3)
    for method in AVOIDERS:
        cmd, dpsi = _avoid(method, me, force=(1.0, 0.0), nominal=nominal, targets=[head_on()],
                           cap=8.0)
        if method == 'sbmpc':
            b = Sbmpc().behaviour(12.5, 0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.5, 1.0, [head_on()])
            course = b.chi_rad
        else:
            course, _, _ = choose(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 8.0, 0.5, 1.0, [head_on()])
        assert course < 0.0 and dpsi == pytest.approx(course, abs=1e-12)  # starboard


def test_sbmpcs_rule_check_forbids_port_only_against_head_on_and_starboard_crossers():
    from usv_guidance.methods.sbmpc import rules_broken

    x, y = 100.0, 50.0  # own vessel, heading east

    def t(dx, dy, vx, vy, clearance=0.0):
        return Target(1, x + dx, y + dy, vx, vy, clearance)
    head_on_t, starboard = t(200.0, 0.0, -5.0, 0.0), t(200.0, -200.0, 0.0, 5.0)
    # (A speed along one axis only, either axis; 0.5 m/s is moving.)
    for target in (head_on_t, starboard, t(200.0, 0.0, -0.5, 0.0)):
        assert rules_broken(x, y, 0.0, 0.5, [target], 400.0)       # port: broken
        assert not rules_broken(x, y, 0.0, -0.5, [target], 400.0)  # starboard: kept
        assert not rules_broken(x, y, 0.0, 0.0, [target], 400.0)   # no turn
    # Not against a port crosser (stand on), a vessel overtaken, nothing moving, nothing near.
    for target in (t(200.0, 200.0, 0.0, -5.0), t(100.0, 0.0, 2.0, 0.0),
                   t(200.0, 0.0, 0.05, 0.0), t(500.0, 0.0, -5.0, 0.0)):
        assert not rules_broken(x, y, 0.0, 0.5, [target], 400.0)
    assert not rules_broken(x, y, 0.0, 0.5, [], 400.0)
    # Near is between the hulls: 450 m off with 60 m of hulls is within 400 m.
    assert rules_broken(x, y, 0.0, 0.5, [t(450.0, 0.0, -5.0, 0.0, 60.0)], 400.0)
    assert not rules_broken(x, y, 0.0, 0.5, [t(450.0, 0.0, -5.0, 0.0, 40.0)], 400.0)
    # Every target is looked at, not only the first.
    assert rules_broken(x, y, 0.0, 0.5, [t(900.0, 0.0, -5.0, 0.0), t(200.0, 0.0, 0.0, 0.0),
                                         head_on_t], 400.0)


def test_sbmpcs_cost_by_hand():
    # Two steps of 0.5 s, p = 2, q = 4, d_safe 40 m, k_coll 0.5: own vessel east at 5 m/s from
    # the origin, the target at (37, 0) with velocity (-1, 2). At t = 0.5 s the gap is
    # hypot(37 - 0.5 - 2.5, 1) = 34.015 m: 0.5 x |(6, -2)|^2 x (40 / 34.015)^4 / 0.5^2 = 152.99;
    # at t = 1 s it is 31.064 m and the term 54.98. The hazard is the larger.
    mpc = Sbmpc(SbmpcParams(horizon_s=1.0, step_s=0.5, p=2.0))
    target = Target(1, 37.0, 0.0, -1.0, 2.0)
    far = Target(2, 500.0, 0.0, 0.0, 0.0)
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [far, target], False) == (
        pytest.approx(152.99006685098178, rel=1e-12))
    # A rule broken adds kappa (3) to the hazard.
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [target], True) == (
        pytest.approx(155.99006685098178, rel=1e-12))
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [far], True) == 3.0
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [far], False) == 0.0
    # Hulls that overlap count as 1 mm apart: (40 / 0.001)^4 / 0.5^2 x 0.5 x 40.
    overlap = Target(1, 37.0, 0.0, -1.0, 2.0, 100.0)
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [overlap], False) == (
        pytest.approx(20.0 * (40.0 / 1e-3) ** 4 / 0.25, rel=1e-12))


def test_sbmpcs_track_turns_and_slows_at_the_limits_and_checks_land_every_fifth_step():
    # Ten steps of 0.5 s toward course pi/2 at 0.1 rad/s and toward 3 m/s at 0.5 m/s^2 from
    # 5 m/s east: land is asked for at steps 5 and 10, at the Euler track's positions.
    calls = []

    def land(x, y):
        calls.append((x, y))
        return distance

    mpc = Sbmpc(SbmpcParams(horizon_s=5.0, step_s=0.5))
    for distance, want in [(50.0, 0.0), (20.0, 0.0), (10.0, 10.0 * 4.0), (0.5, 10.0 * 400.0)]:
        calls.clear()
        cost = mpc.cost(0.0, 0.0, 0.0, 5.0, math.pi / 2.0, 3.0, 0.1, 0.5, [], False, land)
        assert cost == pytest.approx(want, rel=1e-12)  # k_land (20 / max(d, 1))^2 under 20 m
        assert np.allclose(calls, [(10.488773727317634, 1.5221028311719758),
                                   (17.73572922903334, 4.552186252480554)], rtol=1e-12, atol=0.0)


def test_the_vos_conflict_time_by_hand():
    # Own vessel at (10, 5) sailing east at 5 m/s; a stationary target, hull circles of 10 m
    # plus a 40 m margin: they meet when 50 m apart.
    def tc(tx, ty, vx=5.0, vy=0.0, tvx=0.0, horizon=60.0):
        return conflict_time(10.0, 5.0, vx, vy, Target(1, tx, ty, tvx, 0.0, 10.0), 40.0,
                             horizon)
    assert tc(110.0, 5.0) == pytest.approx(10.0)        # dead ahead: (100 - 50) / 5
    assert tc(110.0, 45.0) == pytest.approx(14.0)       # 40 m off the track: (500 - 150) / 25
    assert tc(110.0, 55.0) == pytest.approx(20.0)       # 50 m off: touching at the CPA
    assert tc(110.0, 65.0) is None                      # 60 m off: passes clear
    assert tc(40.0, 5.0) == 0.0 and tc(60.0, 5.0) == 0.0  # inside, or on the circle
    assert tc(10.0 + math.sqrt(2500.5), 5.0) == pytest.approx(0.001, abs=1e-6)  # c = 0.5
    assert tc(-90.0, 5.0) is None                       # astern, opening
    assert tc(110.0, 5.0, tvx=5.0) is None              # same velocity: never closer
    assert tc(1010.0, 5.0) is None                      # 190 s: beyond the horizon
    assert tc(1010.0, 5.0, horizon=190.0) == pytest.approx(190.0)
    assert tc(110.0, 5.0, vx=0.5, horizon=200.0) == pytest.approx(100.0)  # slow: a < 1


def test_the_vos_give_way_and_side_tests_by_hand():
    from usv_guidance.methods.vo import give_way_to, wrong_side

    assert give_way_to(10.0, 5.0, 0.0, Target(1, 300.0, 5.0, -0.5, 0.0))      # head-on, slow
    assert give_way_to(10.0, 5.0, 0.0, Target(1, 300.0, -290.0, 0.0, 5.0))    # from starboard
    assert not give_way_to(10.0, 5.0, 0.0, Target(1, 300.0, 5.0, 0.0, 0.0))   # not moving
    assert not give_way_to(10.0, 5.0, 0.0, Target(1, 300.0, 300.0, 0.0, -5.0))  # from port
    # The target 50 m east and 100 m north of the own vessel; it passes on the starboard side
    # when the relative velocity points to the right of the line of sight.
    assert wrong_side(-100.0, 5.0, 1.0, 5.0, Target(1, -50.0, 105.0, 0.0, 0.0))
    assert not wrong_side(-100.0, -200.0, 5.0, 1.0, Target(1, -50.0, -100.0, 0.0, 0.0))
    assert not wrong_side(0.0, 0.0, 5.0, 1.0, Target(1, 50.0, 100.0, 3.0, 0.0))
    assert wrong_side(0.0, 0.0, 5.0, 1.0, Target(1, 50.0, 100.0, 4.8, 0.0))  # nearly abeam
    assert not wrong_side(0.0, 0.0, 5.0, 0.0, Target(1, 100.0, 0.0, 0.0, 0.0))  # dead ahead


def test_the_vos_candidates_are_what_the_limits_reach_by_hand():
    from usv_guidance.methods.vo import candidates

    p = VoParams(reach_s=2.0, heading_step_deg=10.0, speed_shares=(0.0, 0.5, 1.0))
    # omega_max 0.35 rad/s for 2 s: 0.7 rad either way, in steps of 10 deg (4 of them) and the
    # two ends; a_max 0.5 for 2 s: 1 m/s either way of 2 m/s, the shares of 5 m/s within.
    step = math.radians(10.0)
    heads = [0.3 + k * step for k in range(-4, 5)] + [0.3 - 0.7, 0.3 + 0.7]
    got = candidates(0.3, 2.0, 5.0, 0.35, 0.5, p)
    assert np.allclose(got, [(h, s) for h in heads for s in (1.0, 2.5, 3.0)], atol=1e-12)
    got = candidates(0.3, 0.4, 5.0, 0.35, 0.5, p)  # slow: from a stop to 1.4 m/s
    assert np.allclose(got, [(h, s) for h in heads for s in (0.0, 1.4)], atol=1e-12)


def test_sbmpcs_cost_by_hand_at_other_exponents_headings_and_turns():
    # p = 3: the k = 1 term, 20 (40 / 34.015)^4 / 0.5^3 = 305.98, is the larger.
    mpc = Sbmpc(SbmpcParams(horizon_s=1.0, step_s=0.5, p=3.0))
    target = Target(1, 37.0, 0.0, -1.0, 2.0)
    assert mpc.cost(0.0, 0.0, 0.0, 5.0, 0.0, 5.0, 0.1, 0.5, [target], False) == (
        pytest.approx(305.98013370196355, rel=1e-12))
    # Heading 0.3 rad from (0, 7) at 5 m/s, a still target 37 m ahead and 3 m to port:
    # 12.5 (40 / 34.630)^4 / 0.5^2 = 89.000 at t = 0.5 s.
    mpc = Sbmpc(SbmpcParams(horizon_s=1.0, step_s=0.5, p=2.0))
    target = Target(1, 34.46088947766341, 20.800257113846385, 0.0, 0.0)
    assert mpc.cost(0.0, 7.0, 0.3, 5.0, 0.3, 5.0, 0.1, 0.5, [target], False) == (
        pytest.approx(89.00010425354003, rel=1e-12))
    # The track: turning to a course 0.1 rad to port at 0.05 rad a step it stops there; to
    # 0.1 rad to starboard while speeding up from 3 to 5 m/s at 0.25 m/s a step.
    calls = []

    def land(x, y):
        calls.append((x, y))
        return 100.0
    mpc = Sbmpc(SbmpcParams(horizon_s=5.0, step_s=0.5))
    mpc.cost(0.0, 0.0, 0.0, 5.0, 0.1, 5.0, 0.1, 0.5, [], False, land)
    mpc.cost(0.0, 7.0, 0.0, 3.0, -0.1, 5.0, 0.1, 0.5, [], False, land)
    assert np.allclose(calls, [(12.446917303767673, 1.1232820896449773),
                               (24.884469369742995, 2.371199797730329),
                               (9.33425145404652, 6.14507487092223),
                               (21.398676958042582, 4.934594694079437)], rtol=1e-12, atol=0.0)


def test_sbmpc_starts_nominal_and_re_decides_by_its_own_clock():
    mpc = Sbmpc()
    assert mpc.last == Behaviour(0.0, 1.0, 0.0)
    # Nothing to avoid: the nominal behaviour at no cost (no offset, no speed change, no
    # change from the last choice).
    assert mpc.behaviour(10.0, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, []) == Behaviour(
        0.0, 1.0, 0.0)
    first = mpc.behaviour(20.0, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [head_on()])
    assert mpc.behaviour(24.9, 0.0, 0.0, 0.0, V, 0.0, V, W_MAX, A_MAX, [head_on()]) is first


@pytest.mark.parametrize('cls, changes, field', [
    (SbmpcParams, {'horizon_s': 0.0}, 'horizon_s'),
    (SbmpcParams, {'step_s': 61.0}, 'step_s'),
    (SbmpcParams, {'period_s': -5.0}, 'period_s'),
    (SbmpcParams, {'d_safe_m': 0.0}, 'd_safe_m'),
    (SbmpcParams, {'k_land': -1.0}, 'k_land'),
    (SbmpcParams, {'q': math.inf}, 'q'),
    (SbmpcParams, {'kappa': True}, 'kappa'),
    (SbmpcParams, {'speed_factors': (0.5, 1.5)}, 'speed_factors'),
    (SbmpcParams, {'speed_factors': ()}, 'speed_factors'),
    (SbmpcParams, {'course_offsets_deg': (-200.0, 0.0)}, 'course_offsets_deg'),
    (SbmpcParams, {'course_offsets_deg': 'port'}, 'course_offsets_deg'),
    (SbmpcParams, {'course_offsets_deg': (0.0, math.nan)}, 'course_offsets_deg'),
    (VoParams, {'horizon_s': 0.0}, 'horizon_s'),
    (VoParams, {'reach_s': 0.0}, 'reach_s'),
    (VoParams, {'heading_step_deg': 0.0}, 'heading_step_deg'),
    (VoParams, {'margin_m': -1.0}, 'margin_m'),
    (VoParams, {'speed_shares': (0.0, 2.0)}, 'speed_shares'),
])
def test_the_methods_tunables_refuse_values_out_of_range_naming_the_field(cls, changes, field):
    with pytest.raises(ValueError, match=f'^{field} must'):
        cls(**changes)


def test_the_methods_tunables_take_lists_and_ints_as_floats_and_reach_the_avoider():
    import array

    p = SbmpcParams(course_offsets_deg=[-30, 0, 30], speed_factors=array.array('d', [1.0]),
                    period_s=3, step_s=60.0)
    assert p.course_offsets_deg == (-30.0, 0.0, 30.0) and p.speed_factors == (1.0,)
    assert isinstance(p.period_s, float) and p == SbmpcParams(
        course_offsets_deg=(-30.0, 0.0, 30.0), speed_factors=(1.0,), period_s=3.0, step_s=60)
    assert SbmpcParams(d_close_m=0.0).d_close_m == 0.0  # >= 0 where 0 means a thing
    v = VoParams(speed_shares=[0, 1], margin_m=0)
    assert v.speed_shares == (0.0, 1.0) and v.margin_m == 0.0
    a = Avoider('sbmpc', p, v)
    assert a.sbmpc.params is p and a.vo is v


def test_the_tunables_check_at_its_bounds_and_its_messages():
    from dataclasses import dataclass
    from typing import Tuple

    from usv_guidance.methods.tunables import check

    ends = (-180.0, 180.0)
    assert SbmpcParams(course_offsets_deg=ends).course_offsets_deg == ends
    for bad in ((-180.5,), (180.5,)):
        with pytest.raises(ValueError, match=r'course_offsets_deg must hold numbers in '
                                             r'\[-180, 180\]'):
            SbmpcParams(course_offsets_deg=bad)
    with pytest.raises(ValueError, match='^speed_factors must be a non-empty list'):
        SbmpcParams(speed_factors=1.0)
    with pytest.raises(ValueError, match='^horizon_s must be > 0, got 0'):
        VoParams(horizon_s=0)
    with pytest.raises(ValueError, match='^k_p must be >= 0, got -1'):
        SbmpcParams(k_p=-1)

    @dataclass(frozen=True)
    class Plain:  # a tuple in neither shares nor angles: any numbers >= 0
        values: Tuple[float, ...] = (0.5,)

        def __post_init__(self):
            check(self)

    assert Plain((0.0, 500.0)).values == (0.0, 500.0)
    with pytest.raises(ValueError, match=r'values must hold numbers in \[0, inf\]'):
        Plain((-0.5,))
