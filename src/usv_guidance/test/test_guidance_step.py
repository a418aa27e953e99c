"""
One guidance step's wiring: what ``UsvGuidance.step`` hands to its parts, and what it keeps.

The fields, the command law, the rule layer, the avoiders and the guard each have tests of
their own; these check that a step gives them the right inputs (the hulls' clearance, the
path's course, the team's extent, the speed cap, the clock, the land) and keeps its tracks
and its field of view to their documented edges. A part is watched by wrapping its method
(the original still runs), never replaced, except where a test sets the rule layer's
decision to see what the step does with it.
"""

import math

import numpy as np
import pytest
from usv_guidance.guard import GuardParams
from usv_guidance.guidance import TIME_ORIGIN_NS, UsvGuidance
from usv_guidance.methods.vo import VoParams
from usv_guidance.params import GuidanceParams, METHODS
from usv_guidance.rules.supervisor import RuleDecision
from usv_guidance.tracking import KalmanTrack
from usv_msgs_py.domain import ObstacleObservation, UsvLimits, UsvState, WaypointPath

DT = 0.1
LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
EAST = WaypointPath.from_points([(0.0, 0.0), (1000.0, 0.0)])
EPOCH_NS = 1_766_370_000_123_456_789  # a real clock's stamp (2025-12-22), not a round one


def watch(obj, name):
    """Wrap ``obj.name`` so every call's arguments and result are recorded; return the list."""
    calls = []
    original = getattr(obj, name)

    def wrapper(*args, **kwargs):
        result = original(*args, **kwargs)
        calls.append((args, kwargs, result))
        return result

    setattr(obj, name, wrapper)
    return calls


def guidance(method='aw', usv_id=1, leader_id=1, path=EAST, **kwargs):
    params = kwargs.pop('params', GuidanceParams())
    return UsvGuidance(usv_id, leader_id, LIMITS, method, params, path, DT, **kwargs)


def obs(oid, x, y, stamp=0):
    return ObstacleObservation(oid, x, y, stamp)


def test_hull_clearance_makes_the_field_see_the_distance_between_the_hulls():
    me = {1: UsvState(0.0, 0.0, 0.0, 3.0)}
    hulls = guidance(clearance={7: 20.0}, guard=GuardParams())
    checks = watch(hulls.guard, 'check')
    out = hulls.step(me, [obs(7, 60.0, 0.0)])
    point = guidance().step(me, [obs(7, 40.0, 0.0)])
    (term,), (bare,) = out.obstacles, point.obstacles
    assert term.distance_m == bare.distance_m == 40.0
    assert (term.clearance_m, bare.clearance_m) == (20.0, 0.0)
    assert term.w_s == bare.w_s and out.w_s == point.w_s
    # Eq. (7) between the hulls: the repulsion of a hull 60 m off with 20 m of hulls is that
    # of a point 40 m off.
    assert out.force_moving == pytest.approx(point.force_moving, rel=1e-12)
    assert out.force_moving[0] < 0.0
    assert checks[-1][0][4] == [20.0]  # the guard gets the clearance too
    # Hulls that overlap are at distance 0, not negative.
    overlap = guidance(clearance={7: 50.0}).step(me, [obs(7, 40.0, 0.0)])
    assert overlap.obstacles[0].distance_m == 0.0


def test_the_guard_gets_the_team_mates_by_id_with_their_hulls_and_without_bad_states():
    team = {3: UsvState(0.0, 40.0, 0.0, 2.0, 0.3), 1: UsvState(0.0, 0.0, 0.0, 3.0),
            2: UsvState(30.0, -5.0, math.pi / 2, 4.0), 4: UsvState(math.nan, 0.0, 0.0)}
    g = guidance(usv_id=1, guard=GuardParams(team_radius_m=5.0),
                 team_clearance={2: 12.5, 4: 3.0})
    checks = watch(g.guard, 'check')
    g.step(team, [])
    args = checks[-1][0]
    assert args[5] == [(30.0, -5.0, 4.0 * math.cos(math.pi / 2), 4.0, 0.0),
                       (0.0, 40.0, 2.0, 0.0, 0.3)]
    assert args[6] == [12.5, 0.0]  # a mate not named is a point
    off = guidance(usv_id=1, guard=GuardParams(team_radius_m=0.0), team_clearance={2: 12.5})
    checks = watch(off.guard, 'check')
    off.step(team, [])
    assert checks[-1][0][5] == [] and checks[-1][0][6] == []


def test_the_field_of_view_holds_its_edge_and_every_obstacle_inside_it():
    out = guidance().step({1: UsvState(0.0, 0.0, 0.0, 3.0)},
                          [obs(1, 150.5, 0.0), obs(2, 150.0, 0.0), obs(3, 0.0, -90.0)])
    assert [t.obstacle_id for t in out.obstacles] == [2, 3]  # d <= 150 m: the edge is in


def test_tracks_skip_what_is_not_finite_keep_the_first_of_a_tie_and_live_their_timeout():
    g = guidance()
    me = UsvState(0.0, 0.0, 0.0, 3.0, stamp_ns=0)
    out = g.step({1: me}, [obs(5, math.nan, 0.0), obs(7, 40.0, 0.0), obs(7, 80.0, 0.0)])
    assert [t.obstacle_id for t in out.obstacles] == [7]  # a NaN report does not stop the rest
    assert out.obstacles[0].distance_m == 40.0  # same stamp: the first report counts
    timeout_ns = int(g.params.track_timeout_s * 1e9)
    g.step({1: UsvState(0.0, 0.0, 0.0, 3.0, stamp_ns=timeout_ns)}, [])
    assert 7 in g._tracks  # not refreshed for exactly the timeout: kept
    g.step({1: UsvState(0.0, 0.0, 0.0, 3.0, stamp_ns=timeout_ns + 1000)}, [])
    assert 7 not in g._tracks


def test_track_times_count_from_an_origin_below_the_first_stamp():
    g = guidance()
    g.step({1: UsvState(0.0, 0.0, 0.0, 3.0, stamp_ns=EPOCH_NS)}, [obs(7, 40.0, 0.0, EPOCH_NS)])
    origin = EPOCH_NS - EPOCH_NS % TIME_ORIGIN_NS
    assert g._tracks[7].last_time_s == (EPOCH_NS - origin) * 1e-9
    assert 0.0 <= g._tracks[7].last_time_s < TIME_ORIGIN_NS * 1e-9


@pytest.mark.parametrize('model', ['kf', 'imm'])
def test_a_tracker_model_makes_kalman_tracks_with_the_guidance_tunables(model):
    params = GuidanceParams(prediction_model=model, track_meas_std_m=2.5, track_accel_std=0.7)
    g = guidance('eaw', params=params)
    g.step({1: UsvState(0.0, 0.0, 0.0, 3.0)}, [obs(7, 40.0, 0.0)])
    track = g._tracks[7]
    assert isinstance(track, KalmanTrack)
    assert (track.obstacle_id, track.model) == (7, model)
    assert np.array_equal(track.r, np.eye(2) * 2.5 ** 2) and track.q == 0.7 ** 2


def test_an_unknown_method_is_refused_naming_every_method():
    with pytest.raises(ValueError, match=', '.join(METHODS)):
        guidance('apf')


# The rule-aware mode. A 3-point path at 45 degrees that does not start at the origin.
DIAGONAL = WaypointPath.from_points([(100.0, 100.0), (1100.0, 1100.0), (2100.0, 1100.0)])
COURSE = math.pi / 4


def _follower_far_ahead(command_law, obstacle_at=None):
    """Step a follower 300 m ahead of its leader and 60 m to port: the team pulls it back."""
    g = guidance(usv_id=2, leader_id=1, path=DIAGONAL,
                 params=GuidanceParams(colregs=True, command_law=command_law))
    limits = watch(g.rules, 'limit_heading')
    along, port = 300.0, 60.0
    x = 100.0 + along * math.cos(COURSE) - port * math.sin(COURSE)
    y = 100.0 + along * math.sin(COURSE) + port * math.cos(COURSE)
    team = {1: UsvState(100.0, 100.0, COURSE, 0.0), 2: UsvState(x, y, COURSE, 0.0)}
    seen = []
    if obstacle_at is not None:  # ahead of it along the path, at that distance
        seen = [obs(7, x + obstacle_at * math.cos(COURSE), y + obstacle_at * math.sin(COURSE))]
    return g, g.step(team, seen), limits


@pytest.mark.parametrize('law', ['paper', 'velocity'])
def test_rule_mode_holds_the_heading_within_90_degrees_of_the_path_s_course(law):
    g, out, limits = _follower_far_ahead(law)
    (heading, course, free), _, held = limits[-1]
    assert course == pytest.approx(COURSE, abs=1e-12) and free is False
    # The team's pull points about 169 degrees off the course, to starboard: held at -90.
    assert math.degrees(heading - course) == pytest.approx(-180.0 + 11.3, abs=2.0)
    assert held == pytest.approx(COURSE - math.pi / 2, abs=1e-12)
    assert out.command.yaw_rate < 0.0 and g.rules.swings_allowed == 0


@pytest.mark.parametrize('law', ['paper', 'velocity'])
def test_rule_mode_lets_the_heading_go_at_close_quarters_and_not_at_their_edge(law):
    g, out, limits = _follower_far_ahead(law, obstacle_at=29.0)
    assert limits[-1][0][2] is True and g.rules.swings_allowed == 1
    assert out.w_s > 0.0
    edge = g.rules.params.close_quarters_m
    g, out, limits = _follower_far_ahead(law, obstacle_at=edge)
    assert limits[-1][0][2] is False and g.rules.swings_allowed == 0
    assert out.w_s == 0.0  # only the terms at close quarters weigh the others
    assert out.obstacles[0].distance_m == pytest.approx(edge, abs=1e-9)


def _follower_met(vy, y0=0.0, yaw=0.0, wide=False):
    """
    Two steps of a follower sailing at 5 m/s; a target 90 m ahead at (-12, vy) m/s.

    The scene is drawn sailing east and turned by ``yaw`` [rad] about the origin. ``wide``: a
    second target, of a lower id, 40 m to port and passing as far off (never at close
    quarters), comes first.
    """
    c, s = math.cos(yaw), math.sin(yaw)

    def turned(x, y):
        return c * x - s * y, s * x + c * y

    g = guidance(usv_id=2, leader_id=1, params=GuidanceParams(colregs=True),
                 path=WaypointPath.from_points([(0.0, 0.0), turned(1000.0, 0.0)]))
    limits = watch(g.rules, 'limit_heading')
    seen = [(7, 0.0, y0, vy)] + ([(5, 0.0, 40.0, 0.0)] if wide else [])
    for k, along in enumerate((0.0, 0.5)):
        stamp = k * 100_000_000
        team = {1: UsvState(*turned(along - 60.0, 0.0), yaw, 5.0, stamp_ns=stamp),
                2: UsvState(*turned(along, 0.0), yaw, 5.0, stamp_ns=stamp)}
        out = g.step(team, [obs(i, *turned(90.0 - 12.0 * k * DT, y + v * k * DT), stamp)
                            for i, _, y, v in seen])
    return out, limits


def test_rule_mode_repels_a_target_at_close_quarters_by_time_from_the_paper_s_radius():
    # 90 m ahead, 89.5 m between them after a step, closing at 5 + 12 m/s: 5.3 s, under
    # one t_r (6 s), to a collision: the field repels it from d_repel, the heading is held.
    out, limits = _follower_met(0.0)
    assert out.obstacles[0].distance_m > 30.0
    assert out.force_moving[0] < 0.0 and out.w_s > 0.0
    assert limits[-1][0][2] is False
    # The same target 40 m to port, passing 40 m off as soon: not at close quarters, no
    # repulsion (the field would have pushed it away from d_repel = 120 m on).
    out, _ = _follower_met(0.0, y0=40.0)
    assert out.force_moving == (0.0, 0.0) and out.w_s == 0.0
    # Sailing north, the same: the closing one repels (south), the passing one does not.
    out, _ = _follower_met(0.0, yaw=math.pi / 2)
    assert out.force_moving[1] < 0.0 and abs(out.force_moving[0]) < 1e-9
    out, _ = _follower_met(0.0, y0=40.0, yaw=math.pi / 2)
    assert out.force_moving == (0.0, 0.0)
    # A target not at close quarters does not stop the ones after it from repelling.
    out, _ = _follower_met(0.0, wide=True)
    assert [t.obstacle_id for t in out.obstacles] == [5, 7]
    assert out.force_moving[0] < 0.0 and abs(out.force_moving[1]) < 1e-9


def test_rule_mode_hands_the_leader_s_layer_the_team_s_extent_and_returns_its_decision():
    g = guidance(usv_id=2, leader_id=2, path=DIAGONAL, params=GuidanceParams(colregs=True))
    decisions = watch(g.rules, 'decide')
    nan = UsvState(math.nan, math.nan, 0.0, 0.0)
    team = {1: nan, 2: UsvState(200.0, 150.0, COURSE, 5.0), 3: UsvState(230.0, 190.0, 0.0, 5.0)}
    target = obs(7, 200.0 + 400.0 * math.cos(COURSE), 150.0 + 400.0 * math.sin(COURSE))
    out = g.step(team, [target])
    args, _, decision = decisions[-1]
    assert args[:5] == (200.0, 150.0, COURSE, 5.0, pytest.approx(COURSE, abs=1e-12))
    assert [t.target_id for t in args[5]] == [7]
    assert args[6] == 50.0  # the farthest finite team mate; not itself, not the NaN one
    assert decision is not None and out.rules is decision
    g.step({2: UsvState(200.0, 150.0, COURSE, 5.0, stamp_ns=100_000_000)}, [])
    assert decisions[-1][0][6] == 0.0  # alone


def test_rule_mode_caps_the_leader_s_speed_at_the_decision_s_share_of_its_cruise():
    g = guidance(path=DIAGONAL, params=GuidanceParams(colregs=True))
    cruise = LIMITS.v_max_mps * g.params.leader_speed_ratio
    assert g.rules.supervisor.cruise_mps == cruise

    def half_speed(*args, **kwargs):
        g.rules.decision = RuleDecision(0.0, 0.5, {}, {}, True)
        return g.rules.decision

    g.rules.decide = half_speed
    out = g.step({1: UsvState(100.0, 100.0, COURSE, cruise)}, [])
    assert out.command.speed == pytest.approx(0.5 * cruise, abs=1e-12)


@pytest.mark.parametrize('method', ['vo', 'sbmpc'])
@pytest.mark.parametrize('leader', [True, False])
def test_the_avoider_gets_the_cap_the_clock_and_the_land_and_the_guard_its_heading(
        method, leader):
    from test_guidance import _land_east_of
    land = _land_east_of(90)
    vo = VoParams(margin_m=45.0)
    g = guidance(method, usv_id=1, leader_id=1 if leader else 2, land=land, vo=vo,
                 guard=GuardParams())
    assert g.avoider.vo is vo and g.guard.land_distance == land.distance
    calls, checks = watch(g.avoider, 'command'), watch(g.guard, 'check')
    cap = LIMITS.v_max_mps * (g.params.leader_speed_ratio if leader else 1.0)
    x = y = 0.0
    for k in range(5):  # a target head-on, closing at 10 m/s
        stamp = EPOCH_NS + k * 100_000_000
        team = {1: UsvState(x, y, 0.0, 5.0, stamp_ns=stamp)}
        if not leader:
            team[2] = UsvState(x - 40.0, y, 0.0, 5.0, stamp_ns=stamp)
        g.step(team, [obs(7, 80.0 - 0.5 * k, 0.0, stamp)])
        x += 0.5
    origin = EPOCH_NS - EPOCH_NS % TIME_ORIGIN_NS
    acted = 0
    for (args, kwargs, (command, dpsi)), (gargs, _, _) in zip(calls, checks):
        me, now_s, cap_mps, land_distance = args[0], args[3], args[6], args[9]
        assert now_s == (me.stamp_ns - origin) * 1e-9
        assert cap_mps == cap and land_distance == land.distance
        assert command.speed <= cap
        if dpsi is not None:
            acted += 1
            assert gargs[1] is command and gargs[2] == dpsi  # the guard checks what it steers
    assert len(calls) == 5 and acted >= 1


def test_the_guard_looks_out_to_its_lookout_and_the_field_to_d():
    # d = 150 m (the default); obstacles at 100, 400 and 900 m, in id order 9, 7, 8.
    me = {1: UsvState(0.0, 0.0, 0.0, 3.0)}
    seen = [obs(9, 100.0, 0.0), obs(7, 0.0, 400.0), obs(8, -900.0, 0.0)]
    for lookout, watched in ((0.0, [9]), (100.0, [9]), (400.0, [7, 9]), (1000.0, [7, 8, 9])):
        g = guidance(guard=GuardParams(lookout_m=lookout), clearance={7: 20.0})
        checks = watch(g.guard, 'check')
        out = g.step(me, seen)
        assert [t.obstacle_id for t in out.obstacles] == [9]  # the field: within d only
        (args, _, _), = checks
        assert [(m.x, m.y) for m in args[3]] == [
            {7: (0.0, 400.0), 8: (-900.0, 0.0), 9: (100.0, 0.0)}[k] for k in watched]
        assert args[4] == [20.0 if k == 7 else 0.0 for k in watched]
    with pytest.raises(ValueError, match='lookout_m must be >= 0'):
        GuardParams(lookout_m=-1.0)
