"""Behaviour of one guidance step: leader/follower roles, weights, limits, no NaN ever."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from usv_guidance.guidance import UsvGuidance
from usv_guidance.params import GuidanceParams
from usv_guidance.weights import series_weights
from usv_msgs_py.domain import Command, ObstacleObservation, UsvLimits, UsvState, WaypointPath

PATH = WaypointPath.from_points([(0.0, 0.0), (0.0, 500.0), (0.0, 1000.0)])
PARAMS = GuidanceParams()
LIMITS = UsvLimits(t_r_s=6.0, v_max_mps=7.0)
NORTH = math.pi / 2


def make(usv_id, method='eaw', leader=1, params=PARAMS, limits=LIMITS):
    return UsvGuidance(usv_id, leader, limits, method, params, PATH, 0.1)


def state(x, y, yaw=NORTH, speed=4.0, t_ns=0):
    return UsvState(x=x, y=y, yaw=yaw, speed=speed, stamp_ns=t_ns)


def test_leader_ignores_followers():
    leader = make(1)
    alone = leader.step({1: state(0.0, 100.0)}, [])
    leader = make(1)
    crowded = leader.step({1: state(0.0, 100.0), 2: state(3.0, 99.0), 3: state(-2.0, 104.0)},
                          [])
    assert alone.command == crowded.command
    assert crowded.force_inter == (0.0, 0.0)


def test_team_at_equilibrium_on_the_path_keeps_its_spacing():
    d = PARAMS.d_ij_m
    team = {1: state(0.0, 200.0), 2: state(-d / 2, 200.0 - d * math.sqrt(3) / 2),
            3: state(d / 2, 200.0 - d * math.sqrt(3) / 2)}
    for uid in (2, 3):
        out = make(uid).step(team, [])
        # Equal velocities and equilibrium distances: no force, speed and heading held (the
        # rounding noise left in F turns the heading by less than 1e-12 rad/s).
        assert np.hypot(*out.force_total) < 1e-12
        assert out.command.speed == pytest.approx(4.0) and abs(out.command.yaw_rate) < 1e-12


def detection(x, y, t_ns, oid=7):
    return ObstacleObservation(obstacle_id=oid, x=x, y=y, stamp_ns=t_ns)


def test_aw_uses_w_s_and_eaw_the_series_once_the_track_fits():
    params = GuidanceParams()
    me = 1
    aw, eaw = make(me, 'aw', leader=2), make(me, 'eaw', leader=2)
    for k in range(8):
        t_ns = k * 100_000_000
        team = {1: state(0.0, 0.0, t_ns=t_ns), 2: state(0.0, 50.0, t_ns=t_ns)}
        det = [detection(10.0, 150.0 - 0.8 * k, t_ns)]
        out_aw, out_eaw = aw.step(team, det), eaw.step(team, det)
    d = math.hypot(10.0, 150.0 - 0.8 * 7)
    w_s = math.exp(-params.k_w * d / LIMITS.t_r_s)
    assert out_aw.w_s == pytest.approx(w_s) and out_eaw.w_s == pytest.approx(w_s)
    assert out_aw.obstacles[0].weights.tolist() == pytest.approx([w_s])
    weights = out_eaw.obstacles[0].weights
    assert len(weights) == params.z_points + 1
    assert weights == pytest.approx(series_weights(w_s, params.z_points))
    assert out_eaw.obstacles[0].points.shape == (params.z_points + 1, 2)
    # (1 - w_s) scales the cooperative terms in AW and EAW.
    unweighted = make(me, 'unweighted', leader=2).step(team, det)
    assert np.hypot(*out_aw.force_inter) == pytest.approx(
        (1 - w_s) * np.hypot(*unweighted.force_inter))


def test_no_obstacle_in_fov_means_no_weight():
    out = make(1, 'aw').step({1: state(0.0, 0.0)},
                             [detection(0.0, PARAMS.fov_radius_m + 1.0, 0)])
    assert out.w_s == 0.0 and out.obstacles == ()


def test_leader_slows_when_the_field_points_backwards():
    leader = make(1)
    # Past the goal, facing away from it: the attraction points backwards.
    out = leader.step({1: state(0.0, 1100.0, yaw=NORTH, speed=5.0)}, [])
    assert out.command.speed < 5.0


def test_commands_respect_the_limits():
    lim = UsvLimits(t_r_s=10.0, v_max_mps=5.0)
    g = make(1, limits=lim)
    out = g.step({1: state(300.0, 0.0, yaw=-NORTH, speed=5.0)}, [])
    assert abs(out.command.yaw_rate) <= lim.w_max
    assert 0.0 <= out.command.speed <= lim.v_max_mps * PARAMS.leader_speed_ratio
    assert abs(out.command.speed - min(5.0, lim.v_max_mps * PARAMS.leader_speed_ratio)) \
        <= lim.a_max * 0.1 + 1e-12


def test_unknown_method_and_bad_dt_are_refused():
    with pytest.raises(ValueError, match='method'):
        UsvGuidance(1, 1, LIMITS, 'magic', PARAMS, PATH, 0.1)
    with pytest.raises(ValueError, match='dt_s'):
        UsvGuidance(1, 1, LIMITS, 'aw', PARAMS, PATH, 0.0)


def test_params_refuse_bad_values_by_name():
    for kwargs, name in (({'repel_ratio': 1.0}, 'repel_ratio'), ({'z_points': 1}, 'z_points'),
                         ({'fov_radius_m': -5.0}, 'fov_radius_m'),
                         ({'eta_3': math.nan}, 'eta_3')):
        with pytest.raises(ValueError, match=name):
            GuidanceParams(**kwargs)


@pytest.mark.parametrize('name, bad, good', [
    ('repel_ratio', 0.0, 0.001), ('z_points', 1, 2), ('z_points', 2.5, 3),
    ('track_window', 3, 4), ('track_window', 4.5, 5), ('prediction_reach', 0.0, 1.0),
    ('prediction_reach', 1.5, 1.0), ('leader_speed_ratio', 0.0, 1.0),
    ('leader_speed_ratio', 1.5, 1.0), ('k_v', True, 0.0), ('k_v', '0.3', 0.3),
    ('colregs', 1, True), ('command_law', 'fast', 'velocity'),
])
def test_each_range_end_is_refused_or_accepted_by_name(name, bad, good):
    with pytest.raises(ValueError, match=f'^{name} must be'):
        GuidanceParams(**{name: bad})
    assert getattr(GuidanceParams(**{name: good}), name) == good
    # The checks go on past a choice or a switch: a bad number after them is still refused.
    with pytest.raises(ValueError, match='track_accel_std'):
        GuidanceParams(command_law='velocity', colregs=True, track_accel_std=0.0)


def test_a_refused_choice_names_every_known_value():
    with pytest.raises(ValueError, match='command_law must be one of paper, velocity'):
        GuidanceParams(command_law='fast')


coord = st.floats(-1e6, 1e6, allow_nan=False)
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
# Any float at all, NaN and both infinities included, one draw in four.
anything = st.one_of(st.floats(), finite, finite, finite)
# An obstacle within 190 m of the USV (inside the 150 m FOV most of the time), moving at
# up to 12 m/s, so that tracks fill and EAW predicts; or anywhere at all.
near = st.builds(lambda o, r, b, v, a: (o, r * math.cos(b), r * math.sin(b),
                                        v * math.cos(a), v * math.sin(a)),
                 st.integers(0, 3), st.floats(0.0, 190.0), st.floats(-math.pi, math.pi),
                 st.floats(0.1, 1.2), st.floats(-math.pi, math.pi))


def test_no_input_gives_a_nan_command_and_the_strategy_reaches_every_branch():
    """
    Commands stay finite and within the limits whatever the inputs, NaN and inf included.

    With and without the safety guard. The strategy is checked too, so that it cannot silently
    stop reaching a branch: of the examples, at least a twentieth have an obstacle inside the
    FOV, a non-finite state of the USV itself and a non-finite detection, and one in a hundred
    an EAW step that used a prediction (each example also records its branches as hypothesis
    events). The shares are well under the strategies' odds: Hypothesis does not draw
    uniformly (it starts from simple examples and mutates what it found) and what it draws
    depends on how it is run; seen here: in_fov 63 to 97 of 300, predicted 15 to 20, bad_me
    137 to 139, bad_detection 57 and more (bounds of a quarter and a fifth failed in colcon's
    run and in the mutation harness's).
    """
    from hypothesis import event

    seen = dict.fromkeys(('examples', 'in_fov', 'predicted', 'bad_me', 'bad_detection'), 0)

    @settings(max_examples=300, deadline=None)
    @given(me=st.tuples(st.one_of(coord, anything), coord, anything, anything),
           peers=st.lists(st.tuples(coord, coord, anything, st.floats(-50, 50)), max_size=3),
           obstacles=st.lists(st.one_of(near, st.tuples(
               st.integers(0, 3), anything, anything, st.floats(-1, 1), st.floats(-1, 1))),
               min_size=1, max_size=3),
           method=st.sampled_from(['unweighted', 'aw', 'eaw', 'eaw']), leader=st.booleans(),
           guard=st.booleans(), bad=st.sampled_from([None, None, 0, 1, 2, 3]),
           bad_value=st.sampled_from([math.nan, math.inf, -math.inf]),
           bad_detection=st.sampled_from([False, False, True]))
    def check(me, peers, obstacles, method, leader, guard, bad, bad_value, bad_detection):
        if bad is not None:  # one field of the USV's own state not finite
            me = tuple(bad_value if j == bad else v for j, v in enumerate(me))
        from usv_guidance.guard import GuardParams

        g = UsvGuidance(1, 1 if leader else 2, LIMITS, method, PARAMS, PATH, 0.1,
                        guard=GuardParams() if guard else None)
        flags = set()
        for k in range(6):
            t_ns = k * 100_000_000
            team = {1: UsvState(me[0], me[1] + k, me[2], me[3], 0.0, t_ns)}
            for j, p in enumerate(peers, start=2):
                team[j] = UsvState(p[0], p[1], p[2], p[3], 0.0, t_ns)
            dets = [ObstacleObservation(o, me[0] + dx + vx * k, me[1] + dy + vy * k, t_ns)
                    if math.isfinite(me[0]) and abs(me[0]) < 1e7 else
                    ObstacleObservation(o, dx, dy, t_ns) for o, dx, dy, vx, vy in obstacles]
            if bad_detection and k >= 2:
                dets[0] = ObstacleObservation(dets[0].obstacle_id, bad_value, dets[0].y, t_ns)
            out = g.step(team, dets)
            assert math.isfinite(out.command.speed) and math.isfinite(out.command.yaw_rate)
            assert 0.0 <= out.command.speed <= LIMITS.v_max_mps
            assert abs(out.command.yaw_rate) <= LIMITS.w_max
            assert math.isfinite(out.w_s)
            if out.obstacles:
                flags.add('in_fov')
            if any(len(t.points) > 1 for t in out.obstacles):
                flags.add('predicted')
            if not team[1].is_finite():
                flags.add('bad_me')
            if any(not d.is_finite() for d in dets):
                flags.add('bad_detection')
        seen['examples'] += 1
        for f in flags:
            seen[f] += 1
            event(f)

    check()
    n = seen['examples']
    assert n >= 100, seen
    assert seen['in_fov'] >= 0.05 * n and seen['predicted'] >= 0.01 * n, seen
    assert seen['bad_me'] >= 0.05 * n and seen['bad_detection'] >= 0.05 * n, seen


def test_eaw_points_never_fall_past_the_usv():
    # An obstacle coming straight at the USV from 100 m: with Delta s = 120 m the uncut series
    # would reach 20 m past the USV, where its push points toward the obstacle.
    params = GuidanceParams(delta_s_m=120.0, prediction_reach=0.5)
    g = make(1, 'eaw', leader=2, params=params)
    for k in range(25):
        t_ns = k * 100_000_000
        y = 100.0 - 0.8 * k
        team = {1: state(0.0, 0.0, t_ns=t_ns), 2: state(0.0, -50.0, t_ns=t_ns)}
        out = g.step(team, [detection(0.0, y, t_ns)])
    pts = out.obstacles[0].points
    ahead = y  # the USV lies this far ahead of the obstacle along its course
    along = y - pts[:, 1]  # each point's distance along the obstacle's course
    assert np.all(along <= 0.5 * ahead + 1e-6) and along[-1] == pytest.approx(0.5 * ahead)
    # Every point pushes the USV away from the obstacle (south, here).
    assert out.force_moving[1] < 0.0
    assert all(p[1] > 0.0 for p in pts)


def _eq7_force(x, y, points, weights, eta_3, d_repel):
    """Eq. (7)'s force at (x, y), by hand: w eta_3 (d_repel - rho) away from each point."""
    fx = fy = 0.0
    for (px, py), w in zip(points, weights):
        rho = math.hypot(x - px, y - py)
        if rho < d_repel:
            fx += w * eta_3 * (d_repel - rho) * (x - px) / rho
            fy += w * eta_3 * (d_repel - rho) * (y - py) / rho
    return fx, fy


@pytest.mark.parametrize('step_m', [0.8, 0.05])
def test_eaw_series_runs_from_the_actual_position_along_the_predicted_course(step_m):
    # An obstacle crossing west at 8 m/s (or 0.5 m/s), ahead and right of a follower heading
    # north; the USV stands 5 m east of the origin.
    eaw = make(1, 'eaw', leader=2)
    for k in range(10):
        t_ns = k * 100_000_000
        team = {1: state(5.0, 0.0, t_ns=t_ns), 2: state(5.0, 50.0, t_ns=t_ns)}
        out = eaw.step(team, [detection(40.0 - step_m * k, 30.0, t_ns)])
    term = out.obstacles[0]
    # m_{k,0} is the actual (latest detected) position and carries the largest weight.
    assert term.points[0].tolist() == [40.0 - step_m * 9, 30.0]
    assert np.all(np.diff(term.weights) < 0.0)
    # m_{k,1} .. m_{k,Z} lie ever farther west along the course (a straight track: y stays).
    assert np.all(np.diff(term.points[:, 0]) < 0.0)
    assert term.points[:, 1] == pytest.approx(np.full(PARAMS.z_points + 1, 30.0), abs=1e-6)
    # Delta s is cut to prediction_reach x how far the USV lies ahead along the course.
    span = term.points[0, 0] - term.points[-1, 0]
    assert span == pytest.approx(PARAMS.prediction_reach * (35.0 - step_m * 9), rel=1e-6)
    d_repel = PARAMS.repel_ratio * PARAMS.fov_radius_m
    expected = _eq7_force(5.0, 0.0, term.points, term.weights, PARAMS.eta_3, d_repel)
    assert out.force_moving == pytest.approx(expected, rel=1e-12)


def test_several_obstacles_each_repel_and_the_nearest_sets_one_minus_w_s():
    methods = {m: make(1, m, leader=2) for m in ('aw', 'unweighted')}
    team = {1: state(0.0, 0.0), 2: state(0.0, 60.0, yaw=NORTH + 0.3, speed=5.0)}
    near, far = detection(30.0, 20.0, 0, oid=3), detection(-70.0, 60.0, 0, oid=9)
    out = {m: g.step(team, [far, near]) for m, g in methods.items()}
    d_near, d_far = math.hypot(30.0, 20.0), math.hypot(70.0, 60.0)
    w_near = math.exp(-PARAMS.k_w * d_near / LIMITS.t_r_s)
    w_far = math.exp(-PARAMS.k_w * d_far / LIMITS.t_r_s)
    aw = out['aw']
    assert [t.obstacle_id for t in aw.obstacles] == [3, 9]
    assert [t.w_s for t in aw.obstacles] == pytest.approx([w_near, w_far])
    assert aw.w_s == pytest.approx(w_near)  # the largest w_s,k, not the smallest
    for got, base in ((aw.force_inter, out['unweighted'].force_inter),
                      (aw.force_consensus, out['unweighted'].force_consensus)):
        assert got == pytest.approx(((1 - w_near) * base[0], (1 - w_near) * base[1]),
                                    rel=1e-12, abs=1e-15)
    d_repel = PARAMS.repel_ratio * PARAMS.fov_radius_m
    expected = _eq7_force(0.0, 0.0, [(30.0, 20.0), (-70.0, 60.0)], [w_near, w_far],
                          PARAMS.eta_3, d_repel)
    assert aw.force_moving == pytest.approx(expected, rel=1e-12)
    # The unweighted field: weight 1 on each obstacle and nothing on the cooperative terms.
    assert out['unweighted'].force_moving == pytest.approx(
        _eq7_force(0.0, 0.0, [(30.0, 20.0), (-70.0, 60.0)], [1.0, 1.0], PARAMS.eta_3,
                   d_repel), rel=1e-12)


def _land_east_of(x_land):
    """Return the land of a 1 m grid over [-100, 100]^2, land from x = ``x_land`` east."""
    from usv_guidance.land import LandField
    from usv_planner.map_io import HarborMap

    occ = np.zeros((200, 200), dtype=np.int8)
    occ[:, int(x_land) + 100:] = 100
    return LandField(HarborMap(occ, 1.0, (-100.0, -100.0, 0.0)))


def _eq5_gradient(r, others, p):
    """Eq. (5)'s gradient by hand: sum_j dU/drho (r - r_j) / rho_j."""
    g = np.zeros(2)
    for o in others:
        off = np.asarray(r) - np.asarray(o)
        rho = np.hypot(*off)
        du = 0.5 * p.eta_11 * (1 / rho - p.d_ij_m / rho ** 2) + p.eta_12 * (rho - p.d_ij_m)
        g += du * off / rho
    return g


@pytest.mark.parametrize('method', ['aw', 'unweighted'])
def test_a_follower_step_by_hand_every_term_and_its_sign(method):
    p = PARAMS
    land = _land_east_of(30)
    g = UsvGuidance(1, 2, LIMITS, method, p, PATH, 0.1, land=land)
    me = UsvState(x=5.0, y=3.0, yaw=NORTH + 0.1, speed=4.0, stamp_ns=0)
    lead = UsvState(x=-20.0, y=50.0, yaw=NORTH - 0.2, speed=5.0, stamp_ns=0)
    mate = UsvState(x=40.0, y=-20.0, yaw=NORTH, speed=3.0, stamp_ns=0)
    out = g.step({1: me, 2: lead, 3: mate}, [detection(-30.0, 40.0, 0, oid=4)])
    d_obs = math.hypot(35.0, 37.0)
    w_s = math.exp(-p.k_w * d_obs / LIMITS.t_r_s)
    outer = 1.0 if method == 'unweighted' else 1.0 - w_s
    r = np.array([5.0, 3.0])
    # Eq. (5), both team mates, scaled by (1 - w_s) (AW) or not (unweighted).
    f_inter = -outer * _eq5_gradient(r, [(-20.0, 50.0), (40.0, -20.0)], p)
    # Eq. (13)'s damping toward the mates' mean velocity.
    v_me = 4.0 * np.array([math.cos(NORTH + 0.1), math.sin(NORTH + 0.1)])
    v_mean = (5.0 * np.array([math.cos(NORTH - 0.2), math.sin(NORTH - 0.2)])
              + 3.0 * np.array([0.0, 1.0])) / 2
    f_cons = outer * -p.k_v * (v_me - v_mean)
    # Eq. (7) at the obstacle, weight w_s (AW) or 1 (unweighted): away from it.
    f_moving = _eq7_force(5.0, 3.0, [(-30.0, 40.0)], [w_s if method == 'aw' else 1.0],
                          p.eta_3, p.repel_ratio * p.fov_radius_m)
    # Eq. (8) at the nearest land cell centre (30.5, 3.5): away from the land, i.e. west.
    off = r - np.array([30.5, 3.5])
    rho = np.hypot(*off)
    f_static = p.eta_4 * (1 / rho - 1 / p.d_io_m) / rho ** 2 * off / rho
    assert f_static[0] < 0.0 and f_moving[0] > 0.0 and f_moving[1] < 0.0
    assert out.force_waypoint == (0.0, 0.0)  # a follower has no waypoint term
    for got, want in ((out.force_inter, f_inter), (out.force_consensus, f_cons),
                      (out.force_moving, f_moving), (out.force_static, f_static),
                      (out.force_total, f_inter + f_cons + f_moving + f_static)):
        assert got == pytest.approx(tuple(want), rel=1e-9, abs=1e-15)
    assert out.w_s == pytest.approx(w_s)
    term, = out.obstacles
    assert (term.obstacle_id, term.distance_m) == (4, pytest.approx(d_obs))
    assert out.nominal_command == out.command and out.guard_state == 'off'


def test_the_guard_gets_this_steps_state_command_heading_error_and_obstacle_motion():
    from usv_guidance.guard import GuardParams, SafetyGuard

    p = PARAMS
    guarded = UsvGuidance(1, 1, LIMITS, 'eaw', p, PATH, 0.1, guard=GuardParams())
    bare = make(1, 'eaw')
    # An obstacle coming head-on down the path at 6 m/s: the guard must act.
    for k in range(12):
        t_ns = k * 100_000_000
        team = {1: state(0.0, 100.0 + 0.4 * k, t_ns=t_ns)}
        det = [detection(0.5, 160.0 - 0.6 * k, t_ns, oid=5)]
        out, ref = guarded.step(team, det), bare.step(team, det)
    assert out.nominal_command == ref.command and out.force_total == ref.force_total
    me = team[1]
    fx, fy = ref.force_total
    error = min(1.0, math.hypot(fx, fy) / p.heading_authority_mps2) * (
        (math.atan2(fy, fx) - me.yaw + math.pi) % (2 * math.pi) - math.pi)
    motion = bare._tracks[5].motion()
    verdict = SafetyGuard(GuardParams(), LIMITS, p.k_heading, None).check(
        me, ref.command, error, [motion])
    assert verdict.state in ('safe', 'emergency')
    assert (out.command, out.guard_state) == (verdict.command, verdict.state)


def test_a_field_that_is_not_finite_gives_a_gentle_stop_not_a_nan():
    g = make(1, 'aw')
    out = g.step({1: UsvState(0.0, 100.0, math.nan, 4.0, stamp_ns=700)}, [])
    assert out.command == Command(4.0 - LIMITS.a_max * 0.1, 0.0, 700)
    out = make(1, 'aw').step({1: UsvState(0.0, 100.0, math.nan, 0.1, stamp_ns=700)}, [])
    assert out.command == Command(0.0, 0.0, 700)
    out = make(1, 'aw').step({1: UsvState(0.0, 100.0, NORTH, math.nan, stamp_ns=700)}, [])
    # Unknown speed counts as standing still: the step accelerates from 0.
    assert 0.0 < out.command.speed <= LIMITS.a_max * 0.1 + 1e-12


def test_an_obstacle_nearly_abeam_gets_a_short_prediction():
    # The USV lies 0.8 m ahead of the obstacle along its (westward) course: Delta s is cut to
    # prediction_reach x 0.8 m, not left whole.
    eaw = make(1, 'eaw', leader=2)
    for k in range(10):
        t_ns = k * 100_000_000
        team = {1: state(5.0, 0.0, t_ns=t_ns), 2: state(5.0, 50.0, t_ns=t_ns)}
        out = eaw.step(team, [detection(13.0 - 0.8 * k, 30.0, t_ns)])
    pts = out.obstacles[0].points
    assert pts[0, 0] - pts[-1, 0] == pytest.approx(PARAMS.prediction_reach * 0.8, rel=1e-6)


def test_of_two_detections_of_one_obstacle_in_a_tick_the_newer_counts():
    g = make(1, 'aw')
    newer, older = detection(30.0, 120.0, 200, oid=4), detection(90.0, 150.0, 100, oid=4)
    out = g.step({1: state(0.0, 100.0, t_ns=200)}, [newer, older])
    term, = out.obstacles
    assert term.points[0].tolist() == [30.0, 120.0]


@pytest.mark.parametrize('model', ['cubic', 'ctr'])
def test_tracks_keep_the_window_and_model_the_parameters_ask_for(model):
    from usv_guidance.prediction import ObstacleTrack

    params = GuidanceParams(track_window=5, prediction_model=model)
    g = make(1, 'eaw', leader=2, params=params)
    track = ObstacleTrack(7, window=5)
    w = 8.0 / 60.0
    for k in range(12):
        t_ns = k * 100_000_000
        x, y = 60.0 * math.sin(w * k * 0.1), 60.0 + 60.0 * (1 - math.cos(w * k * 0.1))
        track.add(k * 0.1, x, y)
        out = g.step({1: state(0.0, 0.0, t_ns=t_ns), 2: state(0.0, -50.0, t_ns=t_ns)},
                     [detection(x, y, t_ns)])
    reach = g._reach(0.0, 0.0, 7, params.delta_s_m)
    assert np.array_equal(out.obstacles[0].points[1:],
                          track.predict(reach, params.z_points, model))


def test_k_w_cross_track_and_waypoint_index_reach_the_output():
    params = GuidanceParams(k_w=0.35)
    g = make(1, 'aw', params=params)
    out = g.step({1: state(3.0, 520.0, t_ns=0)}, [detection(3.0, 600.0, 0)])
    assert out.w_s == pytest.approx(math.exp(-0.35 * 80.0 / LIMITS.t_r_s))
    assert out.cross_track_m == pytest.approx(3.0)
    assert out.waypoint_index == g.waypoints.index == 2  # past the first leg's end


def test_a_leader_step_sums_its_terms_and_stamps_its_command():
    g = make(1, 'aw')
    out = g.step({1: UsvState(12.0, 40.0, 1.2, 3.0, 0.0, 123_400_000)},
                 [detection(40.0, 90.0, 123_400_000)])
    parts = (out.force_inter, out.force_waypoint, out.force_consensus, out.force_moving,
             out.force_static)
    assert out.force_total == pytest.approx(tuple(map(sum, zip(*parts))), rel=1e-12)
    assert out.force_waypoint[0] != 0.0 and out.force_waypoint[1] != 0.0
    assert out.command.stamp_ns == 123_400_000


@pytest.mark.parametrize('law', ['paper', 'velocity'])
def test_both_command_laws_by_hand(law):
    """One step of each law from a known field: heading error, yaw rate and speed."""
    from usv_guidance.guidance import wrap_to_pi

    p = GuidanceParams(command_law=law)
    g = make(1, 'aw', params=p)
    me = UsvState(12.0, 40.0, 1.2, 3.0, 0.0, 0)
    force = (0.03, -0.05)
    cmd, error = g._command(me, force)
    heading = (math.cos(1.2), math.sin(1.2))
    along = force[0] * heading[0] + force[1] * heading[1]
    if law == 'paper':
        mag = math.hypot(*force)
        want = min(1.0, mag / p.heading_authority_mps2) * wrap_to_pi(
            math.atan2(force[1], force[0]) - 1.2)
    else:
        vx = 3.0 * heading[0] + p.force_horizon_s * force[0]
        vy = 3.0 * heading[1] + p.force_horizon_s * force[1]
        want = wrap_to_pi(math.atan2(vy, vx) - 1.2)
    assert error == pytest.approx(want, rel=1e-12)
    rate = max(-LIMITS.w_max, min(LIMITS.w_max, p.k_heading * want))
    assert cmd.yaw_rate == pytest.approx(rate)
    accel = max(-LIMITS.a_max, min(LIMITS.a_max, along))
    assert cmd.speed == pytest.approx(3.0 + accel * 0.1, rel=1e-12)


def test_spacing_lookahead_weighs_each_mate_at_the_closest_approach_within_the_horizon():
    # t_r = 6 s and 2 t_r: a 12 s horizon. The lead closes at 4 m/s from 60 m ahead (it
    # would reach 12 m within the horizon); the mate to the east opens (present distance).
    p = GuidanceParams(spacing_lookahead_tr=2.0)
    me = state(0.0, 0.0, NORTH, 4.0)
    lead = state(0.0, 60.0, NORTH, 0.0)
    mate = state(40.0, 0.0, 0.0, 3.0)
    out = make(2, 'unweighted', params=p).step({1: lead, 2: me, 3: mate}, [])
    want = -_eq5_gradient((0.0, 0.0), [(0.0, 12.0), (40.0, 0.0)], p)
    assert out.force_inter == pytest.approx(tuple(want), rel=1e-9)
    # Pushed back harder than the paper's field on the present distance, which pulls it on.
    paper = make(2, 'unweighted').step({1: lead, 2: me, 3: mate}, []).force_inter
    assert out.force_inter[1] < 0.0 < paper[1]
    present = -_eq5_gradient((0.0, 0.0), [(0.0, 60.0), (40.0, 0.0)], p)
    assert paper == pytest.approx(tuple(present))


def test_spacing_lookahead_without_a_velocity_of_its_own_uses_the_present_distance():
    p = GuidanceParams(spacing_lookahead_tr=2.0)
    lead = state(0.0, 60.0, NORTH, 0.0)
    for me in (state(0.0, 0.0, math.nan, 4.0), state(0.0, 0.0, NORTH, math.inf)):
        out = make(2, 'unweighted', params=p).step({1: lead, 2: me}, [])
        assert out.force_inter == pytest.approx(
            tuple(-_eq5_gradient((0.0, 0.0), [(0.0, 60.0)], p)))


def test_spacing_lookahead_must_not_be_negative():
    with pytest.raises(ValueError, match='spacing_lookahead_tr'):
        GuidanceParams(spacing_lookahead_tr=-0.1)


def test_spacing_lookahead_in_any_geometry_is_the_closest_approach_by_hand():
    # Headings off the axes (every velocity component counts) and a horizon of 0.6 s, under
    # a second: 0.1 t_r of t_r = 6 s.
    from usv_guidance.potentials import closest_offset
    p = GuidanceParams(spacing_lookahead_tr=0.1)
    me = state(0.0, 0.0, 1.0, 5.0)
    lead = state(30.0, 40.0, 2.5, 6.0)
    mate = state(-20.0, 10.0, -0.7, 4.0)
    out = make(2, 'unweighted', params=p).step({1: lead, 2: me, 3: mate}, [])
    v = np.array([5.0 * math.cos(1.0), 5.0 * math.sin(1.0)])
    points = []
    for s in (lead, mate):
        off = closest_offset(-s.x, -s.y, *(v - s.speed * np.array([math.cos(s.yaw),
                                                                   math.sin(s.yaw)])), 0.6)
        points.append((-off[0], -off[1]))
    assert points[0] != (30.0, 40.0) and points[1] != (-20.0, 10.0)
    want = -_eq5_gradient((0.0, 0.0), points, p)
    assert out.force_inter == pytest.approx(tuple(want), rel=1e-9)
