"""SB-MPC and the COLREGs velocity obstacle on constructed one-target encounters."""

import math

from hypothesis import given, settings, strategies as st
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
