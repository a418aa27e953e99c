"""Behaviour of one guidance step: leader/follower roles, weights, limits, no NaN ever."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from usv_guidance.guidance import UsvGuidance
from usv_guidance.params import GuidanceParams
from usv_guidance.weights import series_weights
from usv_msgs_py.domain import ObstacleObservation, UsvLimits, UsvState, WaypointPath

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


coord = st.floats(-1e6, 1e6, allow_nan=False)
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=300, deadline=None)
@given(me=st.tuples(coord, coord, finite, st.floats(-50, 50)),
       peers=st.lists(st.tuples(coord, coord, finite, st.floats(-50, 50)), max_size=4),
       obstacles=st.lists(st.tuples(st.integers(0, 5), coord, coord), max_size=4),
       method=st.sampled_from(['unweighted', 'aw', 'eaw']), leader=st.booleans())
def test_no_finite_input_gives_nan_or_inf(me, peers, obstacles, method, leader):
    g = make(1, method, leader=1 if leader else 2)
    for k in range(6):
        t_ns = k * 100_000_000
        team = {1: UsvState(me[0], me[1] + k, me[2], me[3], 0.0, t_ns)}
        for j, p in enumerate(peers, start=2):
            team[j] = UsvState(p[0], p[1], p[2], p[3], 0.0, t_ns)
        dets = [ObstacleObservation(o, x + k, y, t_ns) for o, x, y in obstacles]
        out = g.step(team, dets)
        assert math.isfinite(out.command.speed) and math.isfinite(out.command.yaw_rate)
        assert 0.0 <= out.command.speed <= LIMITS.v_max_mps
        assert abs(out.command.yaw_rate) <= LIMITS.w_max
        assert math.isfinite(out.w_s) and math.isfinite(out.cross_track_m)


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
