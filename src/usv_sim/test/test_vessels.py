"""The vessel models: the hull's physics, the thrusters, the autopilot, the maneuvers, the keys."""

import json
import math
import os

import numpy as np
import pytest
from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_sim.lab.experiments.characterize import main as characterize_main
from usv_sim.sim import dynamics
from usv_sim.sim.scenario import load_scenario, resolve_scenario, ScenarioError
from usv_sim.sim.vessels import catalog, maneuvers
from usv_sim.sim.vessels.actuators import GeneralizedForces, lag, TwinPropellers
from usv_sim.sim.vessels.hull import hoerner_cd, Hull
from usv_sim.sim.vessels.vessel import HullVessel, make, Unicycle
import yaml

LIMITS = UsvLimits(6.0, 7.0)


def _sail(vessel, commands, state=None, dt=0.1, current=(0.0, 0.0)):
    s = state or UsvState(0.0, 0.0, 0.0)
    out = []
    for c in commands:
        s = vessel.step(s, c, LIMITS, dt, current)
        out.append(s)
    return out


def test_the_unicycle_is_the_papers_step_bit_for_bit_and_a_current_drifts_it():
    s = UsvState(10.0, -5.0, 0.3, 2.0, 0.0, 0)
    for c in (Command(5.0, 0.4), Command(0.0, -2.0), Command(math.nan, math.inf)):
        assert Unicycle().step(s, c, LIMITS, 0.1) == dynamics.step(s, c, LIMITS, 0.1)
        drifted = Unicycle().step(s, c, LIMITS, 0.1, (0.5, -1.0))
        plain = dynamics.step(s, c, LIMITS, 0.1)
        assert drifted.x == plain.x + 0.05 and drifted.y == plain.y - 0.1
        assert (drifted.yaw, drifted.speed) == (plain.yaw, plain.speed)
    assert isinstance(make('unicycle'), Unicycle)
    with pytest.raises(ValueError, match='unknown vessel .*otter'):
        make('titanic')


@pytest.mark.parametrize('name', sorted(catalog.CATALOG))
def test_a_hull_at_rest_stays_at_rest_and_coasting_only_loses_speed(name):
    v = HullVessel(catalog.spec_of(name))
    rest = _sail(v, [Command(0.0, 0.0)] * 50)[-1]
    assert (rest.x, rest.y, rest.yaw, rest.speed) == (0.0, 0.0, 0.0, 0.0)
    v = HullVessel(catalog.spec_of(name))
    s = UsvState(0.0, 0.0, 0.0, v.spec.v_max_mps * 0.8)
    v.nu[:] = (s.speed, 0.0, 0.0)
    hull = Hull(v.spec.hull)
    nu, pose, speeds = v.nu.copy(), np.zeros(3), []
    for _ in range(200):  # no thrust: the damping only takes energy out
        pose, nu = hull.step(pose, nu, np.zeros(3), 0.1)
        speeds.append(nu[0])
    assert all(b < a for a, b in zip(speeds, speeds[1:])) and speeds[-1] > 0.0
    assert pose[1] == 0.0 and pose[2] == 0.0  # straight ahead, no sway, no yaw


@pytest.mark.parametrize('name', sorted(catalog.CATALOG))
def test_full_thrust_reaches_the_top_speed_and_the_autopilot_holds_a_speed(name):
    spec = catalog.spec_of(name)
    v = HullVessel(spec)
    settle = int(15 * spec.length_m ** 0.5 / 0.1) + 600
    states = _sail(v, [Command(spec.v_max_mps, 0.0)] * settle)
    assert states[-1].speed == pytest.approx(spec.v_max_mps, rel=0.02)
    v = HullVessel(spec)
    states = _sail(v, [Command(0.5 * spec.v_max_mps, 0.0)] * settle)
    assert states[-1].speed == pytest.approx(0.5 * spec.v_max_mps, rel=0.01)
    assert abs(states[-1].yaw) < 1e-9 and abs(states[-1].y) < 1e-6


@pytest.mark.parametrize('name', sorted(catalog.CATALOG))
def test_port_and_starboard_turns_are_mirror_images(name):
    spec = catalog.spec_of(name)
    cmds = [Command(0.8 * spec.v_max_mps, 0.0)] * 100 + [Command(0.8 * spec.v_max_mps, 1.0)] * 300
    port = _sail(HullVessel(spec), cmds)
    star = _sail(HullVessel(spec), [Command(c.speed, -c.yaw_rate) for c in cmds])
    for a, b in zip(port, star):
        assert b.x == pytest.approx(a.x, abs=1e-9) and b.y == pytest.approx(-a.y, abs=1e-9)
        assert b.yaw == pytest.approx(-a.yaw, abs=1e-12)
    assert port[-1].y > 0.0 and port[-1].yaw_rate > 0.0  # REP 103: a positive rate is to port


def test_a_turn_is_the_same_turn_from_any_start_heading_and_place():
    spec = catalog.spec_of('otter')
    cmds = [Command(2.0, 0.0)] * 50 + [Command(2.0, 0.3)] * 200
    a = _sail(HullVessel(spec), cmds)
    psi0, x0, y0 = 2.0, 500.0, -300.0
    b = _sail(HullVessel(spec), cmds, UsvState(x0, y0, psi0))
    c, s = math.cos(psi0), math.sin(psi0)
    for p, q in zip(a, b):
        assert q.x == pytest.approx(x0 + c * p.x - s * p.y, abs=1e-6)
        assert q.y == pytest.approx(y0 + s * p.x + c * p.y, abs=1e-6)
        assert math.remainder(q.yaw - p.yaw - psi0, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize('name', ['otter', 'cybership2'])
def test_a_hull_left_in_a_current_comes_to_drift_with_it(name):
    # Without thrust (the hull alone) and told to stop (the autopilot holds no speed through
    # the water, and a heading): either way it comes to move with the water.
    spec = catalog.spec_of(name)
    current = (0.3 * spec.v_max_mps, -0.1 * spec.v_max_mps)
    hull, pose, nu = Hull(spec.hull), np.array([0.0, 0.0, 0.7]), np.zeros(3)
    for _ in range(3000):
        pose, nu = hull.step(pose, nu, np.zeros(3), 0.1, current)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    assert c * nu[0] - s * nu[1] == pytest.approx(current[0], abs=0.01 * spec.v_max_mps)
    assert s * nu[0] + c * nu[1] == pytest.approx(current[1], abs=0.01 * spec.v_max_mps)
    v, st = HullVessel(spec), UsvState(0.0, 0.0, 0.7)
    for _ in range(3000):
        prev, st = st, v.step(st, Command(0.0, 0.0), LIMITS, 0.1, current)
    assert (st.x - prev.x) / 0.1 == pytest.approx(current[0], abs=0.01 * spec.v_max_mps)
    assert (st.y - prev.y) / 0.1 == pytest.approx(current[1], abs=0.01 * spec.v_max_mps)
    assert abs(st.speed) < 0.01 * spec.v_max_mps and st.yaw == pytest.approx(0.7, abs=1e-3)


@pytest.mark.parametrize('current, wind', [((1.0, 0.0), (0.0, 0.0)), ((0.0, 1.0), (0.0, 0.0)),
                                           ((0.0, 0.0), (1.0, 0.0)), ((0.0, 0.0), (0.0, 1.0)),
                                           ((0.3, -0.2), (5.0, 10.0))])
def test_the_unicycle_drifts_with_the_current_and_at_its_leeway_downwind(current, wind):
    from usv_sim.sim.vessels.vessel import LEEWAY

    me, cmd = UsvState(1.0, 2.0, 0.4, 3.0, 0.1, 5_000), Command(3.5, 0.2)
    still = dynamics.step(me, cmd, LIMITS, 0.1)
    got = Unicycle().step(me, cmd, LIMITS, 0.1, current, wind)
    assert got.x == pytest.approx(still.x + 0.1 * (current[0] + LEEWAY * wind[0]), abs=1e-12)
    assert got.y == pytest.approx(still.y + 0.1 * (current[1] + LEEWAY * wind[1]), abs=1e-12)
    assert (got.yaw, got.speed, got.yaw_rate, got.stamp_ns) == (
        still.yaw, still.speed, still.yaw_rate, still.stamp_ns)


@pytest.mark.parametrize('name, speed', [('otter', 2.0), ('cybership2', 0.5)])
def test_a_hull_placed_under_way_keeps_its_speed_through_the_water(name, speed):
    # Heading north in a current of 0.4 m/s to the north (and 0.3 m/s to the east): placed at
    # `speed` through the water, ordered to hold it. Its thrusters start stopped, so it loses
    # some speed in the first tick (the Otter 9 %), but it is under way: it has moved north by
    # about (speed + 0.4) x 0.1 s, and its clock is one tick on.
    v = HullVessel(catalog.spec_of(name))
    assert v.name == name
    me = UsvState(0.0, 0.0, math.pi / 2.0, speed, 0.0, 1_000_000_000)
    nxt = v.step(me, Command(speed, 0.0), LIMITS, 0.1, (0.3, 0.4))
    assert 0.85 * speed < nxt.speed <= speed
    assert 0.9 * (speed + 0.4) * 0.1 < nxt.y < (speed + 0.4) * 0.1
    assert nxt.stamp_ns == 1_100_000_000


@pytest.mark.parametrize('wind', [(1.0, 0.0), (0.0, 1.0)])
def test_a_hull_feels_even_a_light_wind_and_none_it_sails_with(wind):
    spec = catalog.spec_of('otter')

    def run(wind, speed=0.0, steps=300):
        v, s = HullVessel(spec), UsvState(0.0, 0.0, 0.0, speed)
        for _ in range(steps):
            s = v.step(s, Command(speed, 0.0), LIMITS, 0.1, (0.0, 0.0), wind)
        return s
    calm, windy = run((0.0, 0.0)), run(wind)
    assert math.hypot(windy.x - calm.x, windy.y - calm.y) > 1e-3  # 1 m/s for 30 s
    # Sailing east at about 2 m/s with the air moving east at 2 m/s: next to no relative wind,
    # so next to no effect beside a head wind of the same speed.
    calm, along, against = (run(w, 2.0, 50) for w in ((0.0, 0.0), (2.0, 0.0), (-2.0, 0.0)))
    assert abs(along.x - calm.x) < 0.1 * abs(against.x - calm.x)


@pytest.mark.parametrize('name', ['otter', 'cybership2'])
def test_the_autopilots_first_step_by_hand(name):
    from usv_sim.sim.vessels.autopilot import Autopilot

    spec = catalog.spec_of(name)
    ap, h, g = Autopilot(spec), spec.hull, spec.gains
    big = (-1e9, 1e9, 1e9)
    psi, u, r, v_cmd, r_cmd, dt = 0.2, 0.2, 0.05, 0.5, 0.5 * g.r_max, 0.1
    tau_x, tau_n = ap.control(psi, u, r, v_cmd, r_cmd, dt, big)
    # Heading: the reference turns at the ordered rate from the present heading (psi_d =
    # psi + r_cmd dt, so e = -r_cmd dt), feedforward of the reference's acceleration and
    # damping, PD on the errors, no integral yet.
    e = -r_cmd * dt
    assert tau_n == pytest.approx(ap.m_r * r_cmd / dt + ap.d_r * r_cmd - ap.kp * e
                                  - ap.kd * (r - r_cmd), rel=1e-9)
    assert ap.z_psi == pytest.approx(e * dt, rel=1e-9)
    # Surge: the reference speed moves a_ref dt toward the order (or reaches it); feedforward
    # of its acceleration and of the hull's damping at that speed, P on the speed error.
    u_d = min(v_cmd, ap.a_ref * dt)
    damping = h.x_u * u_d + (h.nonlinear(u_d, 0.0, 0.0)[0] if h.nonlinear else 0.0)
    want = ap.m_u * u_d / dt - damping + ap.m_u * 2.0 * g.surge_zeta * g.surge_wn * (u_d - u)
    assert ap.u_d == pytest.approx(u_d) and tau_x == pytest.approx(want, rel=1e-9)
    assert ap.z_u == pytest.approx((u_d - u) * dt, rel=1e-9)
    # Orders that are not numbers: no turn, and the present speed.
    ap2 = Autopilot(spec)
    ap2.control(psi, u, r, v_cmd, r_cmd, dt, big)
    ap2.control(psi, u, r, math.nan, math.nan, dt, big)
    step = min(max(u - u_d, -ap.a_ref * dt), ap.a_ref * dt)  # toward u, at most a_ref dt
    assert ap2.r_d == 0.0 and ap2.u_d == pytest.approx(u_d + step)


def test_twin_propellers_allocate_the_force_and_moment_asked_within_their_limits():
    p = catalog.otter().actuators
    assert isinstance(p, TwinPropellers)
    for tx, tn in ((100.0, 0.0), (50.0, 10.0), (0.0, -20.0), (-40.0, 5.0)):
        f = p.forces(np.array(p.allocate(tx, tn)))
        assert f[0] == pytest.approx(tx, abs=1e-9) and f[2] == pytest.approx(tn, abs=1e-9)
        assert f[1] == 0.0
    # More than they give: the shafts at their limits, the moment kept before the force.
    shafts = p.allocate(1e6, 0.0)
    assert shafts == (p.n_max, p.n_max)
    f = p.forces(np.array(p.allocate(200.0, 60.0)))
    assert f[2] == pytest.approx(60.0, abs=1e-9) and f[0] < 200.0
    assert p.thrust(1e9) == p.thrust(p.n_max) and p.thrust(-1e9) == p.thrust(p.n_min)
    assert p.surge_range_n == pytest.approx((-13.6 * 9.81, 24.4 * 9.81))  # the bollard pulls
    g = GeneralizedForces(-1.0, 2.0, 0.5, 0.3)
    assert list(g.command(5.0, -3.0)) == [2.0, -0.5] and list(g.command(-5.0, 0.1)) == [-1.0, 0.1]
    x = lag(np.zeros(2), np.array([1.0, -2.0]), 0.5, 0.5)
    assert x == pytest.approx([1 - math.exp(-1), -2 * (1 - math.exp(-1))])
    assert list(lag(np.zeros(2), np.ones(2), 0.0, 0.1)) == [1.0, 1.0]


def test_the_otter_is_the_python_vehicle_simulators_in_three_degrees_of_freedom():
    spec = catalog.otter()
    m = spec.hull.mass_matrix()
    # Its autopilot's own figure for the yaw inertia with added mass (otter.py: 41.4).
    assert m[2, 2] == pytest.approx(41.4, abs=0.05)
    assert m[0, 0] == pytest.approx(80.0 + 5.5) and m[1, 1] == pytest.approx(80.0 + 82.5)
    assert spec.v_max_mps == pytest.approx(6 * 0.5144)
    assert hoerner_cd(0.988, 0.5) == pytest.approx(0.8284)  # a point of the table
    assert hoerner_cd(100.0, 1.0) == pytest.approx(0.5593)  # held past the table


def test_froude_scaling_keeps_every_motion_at_its_scale():
    small, big = maneuvers.characterize('cybership2'), maneuvers.characterize('cybership2_25m')
    lam = 25.0 / 1.255
    assert big['speed_step']['a_max_mps2'] == pytest.approx(
        small['speed_step']['a_max_mps2'], rel=0.03)
    assert big['turning_circle']['turn_rate_rps'] == pytest.approx(
        small['turning_circle']['turn_rate_rps'] / math.sqrt(lam), rel=0.03)
    assert big['turning_circle']['tactical_diameter_m'] == pytest.approx(
        small['turning_circle']['tactical_diameter_m'] * lam, rel=0.05)
    assert big['zigzag_10_10']['first_overshoot_deg'] == pytest.approx(
        small['zigzag_10_10']['first_overshoot_deg'], abs=1.0)


def test_the_maneuvers_of_the_otter_and_the_t_r_they_give():
    r = maneuvers.characterize('otter')
    tc, st = r['turning_circle'], r['speed_step']
    assert tc['turn_rate_rps'] == pytest.approx(math.radians(10.0), rel=0.02)  # its reference
    assert 0.0 < tc['advance_m'] and 0.0 < tc['tactical_diameter_m'] < 40.0
    assert 0.0 < st['a_max_mps2'] < 24.4 * 9.81 / 85.5  # less than full thrust from rest
    assert r['t_r_s'] == max(r['t_r_accel_s'], r['t_r_turn_s'])
    assert r['t_r_turn_s'] == pytest.approx(10.0 / tc['turn_rate_rps'])
    assert 0.0 < r['zigzag_10_10']['first_overshoot_deg'] < 10.0
    assert maneuvers.measured_t_r('otter') == r['t_r_s']


def test_the_maneuvers_docs_vessels_md_prints_are_what_the_models_do(capsys):
    # docs/VESSELS.md shows usv-characterize's output for every hull: it must stay true.
    root = os.environ.get('USV_ROOT') or os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.dirname(os.path.abspath(__file__)))))
    with open(os.path.join(root, 'docs', 'VESSELS.md'), encoding='utf-8') as f:
        doc = f.read().split('Its output:\n\n```\n', 1)[1].split('```', 1)[0]
    printed = ''
    for name in ('otter', 'cybership2', 'cybership2_25m'):
        assert characterize_main([name]) == 0
        printed += capsys.readouterr().out
    assert printed == doc
    assert characterize_main(['otter', '--json']) == 0
    r = json.loads(capsys.readouterr().out)
    assert set(r['speed_step']) == {'a_max_mps2', 't90_s', 'v_max_mps', 'final_mps'}
    assert r['t_r_accel_s'] == 20.0 / r['speed_step']['a_max_mps2']
    assert r['speed_step']['final_mps'] == pytest.approx(3.09, abs=0.005)  # at top speed


def test_a_zig_zag_cut_short_reports_the_overshoots_it_did_not_reach_as_nan():
    # The Otter's first overshoot is over within 3 s of the start, its second within 8 s.
    none = maneuvers.zigzag('otter', duration_s=1.0)
    one = maneuvers.zigzag('otter', duration_s=5.0)
    assert math.isnan(none['first_overshoot_deg']) and math.isnan(none['second_overshoot_deg'])
    assert one['first_overshoot_deg'] > 0.0 and math.isnan(one['second_overshoot_deg'])
    two = maneuvers.zigzag('otter', duration_s=8.0)
    assert two['second_overshoot_deg'] > two['first_overshoot_deg'] > 0.0


def test_usv_characterize_lists_prints_and_refuses(capsys):
    assert characterize_main(['--list']) == 0
    assert capsys.readouterr().out.split() == ['unicycle'] + sorted(catalog.CATALOG)
    assert characterize_main(['otter']) == 0
    out = capsys.readouterr().out
    assert 'turning circle' in out and 'zig-zag 10/10' in out and 't_r = ' in out
    for bad in (['titanic'], ['unicycle'], []):
        assert characterize_main(bad) == 2
        err = capsys.readouterr().err
        assert err.count('\n') == 1 and err.startswith('usv-characterize: '), err


def _scenario(tmp_path, team=None, usvs=None, environment=None):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc['map'] = load_scenario('s1_n3').map_yaml
    doc['team'].update(team or {})
    if usvs is not None:
        doc['team']['usvs'] = usvs
    if environment is not None:
        doc['environment'] = environment
    path = tmp_path / 'v.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_the_scenario_keys_vessel_measured_t_r_and_the_current(tmp_path):
    sc = load_scenario(_scenario(tmp_path))
    assert {u.vessel for u in sc.usvs} == {'unicycle'} and sc.current_mps == (0.0, 0.0)
    sc = load_scenario(_scenario(tmp_path, {'vessel': 'otter', 't_r_s': 'measured'},
                                 [{'id': 2, 'vessel': 'cybership2'}, {'id': 3, 't_r_s': 9.0}],
                                 {'current': {'speed_mps': 0.5, 'direction_deg': 90.0}}))
    by = {u.usv_id: u for u in sc.usvs}
    assert [by[i].vessel for i in (1, 2, 3)] == ['otter', 'cybership2', 'otter']
    assert by[1].limits.t_r_s == maneuvers.measured_t_r('otter')
    assert by[2].limits.t_r_s == maneuvers.measured_t_r('cybership2')
    assert by[3].limits.t_r_s == 9.0
    assert sc.current_mps == pytest.approx((0.5, 0.0), abs=1e-12)  # toward the east
    north = load_scenario(_scenario(tmp_path, environment={'current': {'speed_mps': 1.0}}))
    assert north.current_mps == pytest.approx((0.0, 1.0), abs=1e-12)
    for team, usvs, env, key in (
            ({'vessel': 'titanic'}, None, None, 'team.vessel'),
            ({'t_r_s': 'measured'}, None, None, 'team.t_r_s'),
            ({'t_r_s': 'soon'}, None, None, 'team.t_r_s'),
            (None, [{'id': 1, 'vessel': 'raft'}], None, 'team.usvs[0].vessel'),
            (None, None, {'current': {'speed_mps': -1.0}}, 'environment.current.speed_mps'),
            (None, None, {'wind': {'gust_mps': 3}}, 'environment.wind.gust_mps'),
            (None, None, {'wind': {'speed_mps': -2}}, 'environment.wind.speed_mps'),
            (None, None, {'current': {'knots': 2}}, 'environment.current.knots')):
        with pytest.raises(ScenarioError, match=key.replace('[', r'\[').replace(']', r'\]')):
            load_scenario(_scenario(tmp_path, team, usvs, env))


def test_a_slowly_varying_current_swings_its_speed_and_direction_by_hand():
    from usv_sim.sim.scenario.schema import CurrentVariation

    v = CurrentVariation(swing_mps=0.2, veer_rad=math.radians(30.0), period_s=400.0)
    east = (0.5, 0.0)  # the mean: 0.5 m/s toward the east (90 deg clockwise from north)
    assert v.at(0.0, east) == pytest.approx(east, abs=1e-12)
    flood = math.radians(120.0)  # a quarter period: speed and direction at their largest
    assert v.at(100.0, east) == pytest.approx((0.7 * math.sin(flood), 0.7 * math.cos(flood)))
    slack = math.radians(60.0)
    assert v.at(300.0, east) == pytest.approx((0.3 * math.sin(slack), 0.3 * math.cos(slack)))
    assert v.at(400.0, east) == pytest.approx(east, abs=1e-12)
    # About no mean current the stream flows along direction_rad and reverses (ebb, flood).
    tide = CurrentVariation(swing_mps=0.3, period_s=400.0, direction_rad=math.pi / 2)
    assert tide.at(100.0, (0.0, 0.0)) == pytest.approx((0.3, 0.0), abs=1e-12)
    assert tide.at(300.0, (0.0, 0.0)) == pytest.approx((-0.3, 0.0), abs=1e-12)


def test_the_varying_current_keys_and_what_the_world_feels(tmp_path):
    from dataclasses import replace
    from usv_sim.sim.runner import scenario_path
    from usv_sim.sim.world import FAILSAFE, World

    constant = load_scenario(_scenario(tmp_path, environment={
        'current': {'speed_mps': 0.5, 'direction_deg': 90.0}}))
    assert constant.current_variation is None  # the constant current, exactly as before
    assert constant.current_at(123.4) is constant.current_mps
    sc = load_scenario(_scenario(tmp_path, environment={'current': {
        'speed_mps': 0.5, 'direction_deg': 90.0, 'swing_mps': 0.2, 'veer_deg': 30.0,
        'period_s': 400.0}}))
    v = sc.current_variation
    assert (v.swing_mps, v.period_s) == (0.2, 400.0)
    assert v.veer_rad == pytest.approx(math.radians(30.0))
    assert sc.current_at(100.0) == v.at(100.0, sc.current_mps)
    # A stopped unicycle drifts by the current of each tick's start time.
    world = World(replace(sc, duration_s=20.0), scenario_path(sc))
    world.states = {i: replace(s, speed=0.0) for i, s in world.states.items()}
    x0, y0 = world.states[1].x, world.states[1].y
    drift = [0.0, 0.0]
    for k in range(50):
        e, n = sc.current_at(world.time_s)
        drift[0] += e * sc.dt_s
        drift[1] += n * sc.dt_s
        world.step({i: FAILSAFE for i in world.states})
    assert (world.states[1].x - x0, world.states[1].y - y0) == pytest.approx(drift, abs=1e-9)
    for current, key in (({'period_s': 0.0}, 'period_s'), ({'veer_deg': 200.0}, 'veer_deg'),
                         ({'swing_mps': -0.1}, 'swing_mps')):
        with pytest.raises(ScenarioError, match=f'environment.current.{key}'):
            load_scenario(_scenario(tmp_path, environment={'current': current}))


def test_a_run_with_hulls_and_a_current_is_reproducible_and_drifts(tmp_path):
    from usv_sim.sim.runner import run
    from dataclasses import replace

    sc = replace(load_scenario(_scenario(tmp_path, {'vessel': 'otter', 'v_max_mps': 3.0})),
                 duration_s=30.0)
    a, b = run(sc, 'eaw'), run(sc, 'eaw')
    assert a.trace.positions == b.trace.positions
    drifting = run(replace(sc, current_mps=(0.0, 0.5)), 'eaw')
    assert drifting.trace.positions != a.trace.positions
    assert all(math.isfinite(v) for p in a.trace.positions for xy in p for v in xy)


def test_the_wind_coefficients_by_hand():
    from usv_sim.sim.vessels.wind import RHO_AIR, wind_forces

    p = catalog.spec_of('otter').wind
    q = 0.5 * RHO_AIR * 10.0 ** 2
    # A head wind of 10 m/s on a hull at rest heading east (the air moves west).
    x, y, n = wind_forces(p, 0.0, 0.0, 0.0, (-10.0, 0.0))
    assert x == pytest.approx(-q * p.cd_l_bow * p.frontal_area_m2)
    assert y == pytest.approx(0.0, abs=1e-9) and n == pytest.approx(0.0, abs=1e-9)
    # From astern: pushed ahead by the stern coefficient.
    x, _, _ = wind_forces(p, 0.0, 0.0, 0.0, (10.0, 0.0))
    assert x == pytest.approx(q * p.cd_l_stern * p.frontal_area_m2)
    # On the starboard beam (heading east, the air moving north): to port, by CD_t.
    s2 = catalog.spec_of('cybership2').wind
    x, y, n = wind_forces(s2, 0.0, 0.0, 0.0, (0.0, 10.0))
    assert x == pytest.approx(0.0, abs=1e-9)
    assert y == pytest.approx(q * s2.cd_t * s2.lateral_area_m2)
    # The windage ahead of amidships: the bow falls off downwind (to port: counter-clockwise).
    assert n == pytest.approx(q * s2.cd_t * s2.lateral_area_m2 * s2.centroid_m)
    # Port beam: the mirror image, exactly.
    xp, yp, np_ = wind_forces(s2, 0.0, 0.0, 0.0, (0.0, -10.0))
    assert (xp, yp, np_) == pytest.approx((x, -y, -n), abs=1e-12)
    # Any quartering angle: the mirror image too (C_N odd in the angle).
    a = wind_forces(s2, 0.0, 0.0, 0.0, (6.0, 8.0))
    b = wind_forces(s2, 0.0, 0.0, 0.0, (6.0, -8.0))
    assert b == pytest.approx((a[0], -a[1], -a[2]), abs=1e-12)
    # Sailing at the wind's own velocity: no relative wind, no force.
    assert wind_forces(p, 0.0, 3.0, 0.0, (3.0, 0.0)) == (0.0, 0.0, 0.0)
    # Froude scaling: areas lambda^2, lengths lambda.
    big = catalog.spec_of('cybership2_25m').wind
    lam = 25.0 / 1.255
    assert big.lateral_area_m2 == pytest.approx(s2.lateral_area_m2 * lam ** 2)
    assert big.centroid_m == pytest.approx(s2.centroid_m * lam)


def test_blendermanns_coefficients_at_oblique_angles_by_hand():
    from usv_sim.sim.vessels.wind import coefficients, WindParams

    # A_Fw 10, A_Lw 40 m^2, L_oa 20 m, s_L 1 m, CD_t 0.9, CD_l,AF 0.55 (bow) / 0.6 (stern),
    # delta 0.6. At 30 deg: CD_l = 0.55 x 10 / 40 = 0.1375, sin^2(60 deg) = 0.75,
    # den = 1 - 0.3 (1 - 0.1375 / 0.9) 0.75 = 0.809375, C_X = -0.55 cos 30 / den,
    # C_Y = 0.9 sin 30 / den, C_N = (1 / 20 - 0.18 (pi / 6 - pi / 2)) C_Y.
    p = WindParams(10.0, 40.0, 20.0, 1.0, 0.9, 0.55, 0.6, 0.6, 'test')
    for deg, want in [(30, (-0.588496, 0.555985, 0.132600)),
                      (70, (-0.210184, 0.944959, 0.106621)),     # still the bow's CD_l,AF
                      (120, (0.369231, 0.959290, -0.042446)),    # abaft the beam: the stern's
                      (-150, (0.639526, -0.553846, 0.076705))]:  # port side: C_N odd
        assert coefficients(p, math.radians(deg)) == pytest.approx(want, abs=1e-6), deg
    big = p.scaled(2.0)
    assert (big.frontal_area_m2, big.lateral_area_m2, big.length_m, big.centroid_m) == (
        40.0, 160.0, 40.0, 2.0)
    assert (big.cd_t, big.cd_l_bow, big.cd_l_stern, big.delta) == (0.9, 0.55, 0.6, 0.6)


def test_the_wind_in_body_axes_on_a_hull_heading_north():
    from usv_sim.sim.vessels.wind import RHO_AIR, wind_forces, WindParams

    p = WindParams(10.0, 40.0, 20.0, 1.0, 0.9, 0.55, 0.6, 0.6, 'test')
    # Heading north, the air moving west at 10 m/s: a beam wind from starboard, the air
    # moving to port in body axes. Sway force q CD_t A_Lw to port (den = 1 at the beam).
    x, y, n = wind_forces(p, math.pi / 2.0, 0.0, 0.0, (-10.0, 0.0))
    q = 0.5 * RHO_AIR * 100.0
    assert x == pytest.approx(0.0, abs=1e-9) and y == pytest.approx(q * 0.9 * 40.0)
    # C_N = (s_L / L_oa) C_Y at the beam: the bow falls off to port (counter-clockwise).
    assert n == pytest.approx(q * 0.05 * 0.9 * 40.0 * 20.0)
    # No wind: no force, however the hull moves (its air drag is in its damping).
    assert wind_forces(p, 0.3, 5.0, 0.5, (0.0, 0.0)) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('name', sorted(catalog.CATALOG))
def test_a_hull_left_in_a_wind_drifts_downwind(name):
    v = HullVessel(catalog.spec_of(name))
    still = HullVessel(catalog.spec_of(name))
    s = t = UsvState(0.0, 0.0, 0.0)
    for _ in range(300):  # 30 s, a 10 m/s wind blowing from the south (toward the north)
        s = v.step(s, Command(0.0, 0.0), LIMITS, 0.1, (0.0, 0.0), (0.0, 10.0))
        t = still.step(t, Command(0.0, 0.0), LIMITS, 0.1)
    assert s.y > 0.01 and abs(s.x) < s.y  # downwind, mostly across
    assert (t.x, t.y) == (0.0, 0.0)
    # No wind: the same step, bit for bit.
    a, b = HullVessel(catalog.spec_of(name)), HullVessel(catalog.spec_of(name))
    u = UsvState(0.0, 0.0, 0.0)
    w = u
    for _ in range(50):
        u = a.step(u, Command(1.0, 0.1), LIMITS, 0.1)
        w = b.step(w, Command(1.0, 0.1), LIMITS, 0.1, (0.0, 0.0), (0.0, 0.0))
    assert u == w


def test_the_unicycle_drifts_at_its_leeway_and_the_wind_key(tmp_path):
    from usv_sim.sim.vessels.vessel import LEEWAY

    s = UsvState(10.0, -5.0, 0.3, 2.0, 0.0, 0)
    c = Command(5.0, 0.4)
    plain = dynamics.step(s, c, LIMITS, 0.1)
    blown = Unicycle().step(s, c, LIMITS, 0.1, (0.0, 0.0), (0.0, -10.0))
    assert blown.x == plain.x and blown.y == plain.y - LEEWAY * 10.0 * 0.1
    sc = load_scenario(_scenario(tmp_path, environment={
        'wind': {'speed_mps': 8.0, 'direction_deg': 0.0}}))
    assert sc.wind_mps == pytest.approx((0.0, -8.0), abs=1e-12)  # from the north: southward
    sc = load_scenario(_scenario(tmp_path, environment={
        'wind': {'speed_mps': 8.0, 'direction_deg': 270.0}}))
    assert sc.wind_mps == pytest.approx((8.0, 0.0), abs=1e-12)  # a westerly blows east


@pytest.mark.parametrize('name', ['unicycle', 'otter', 'cybership2_25m'])
def test_the_guidance_s_drift_estimate_from_a_vessel_s_own_states_is_the_current(name):
    # What a vessel reports (position over ground; heading and speed through the water) is
    # what usv_guidance.drift needs: held on a heading across a 0.5 m/s current, every model's
    # estimate settles on the current (a hull's steady sway and the chords aside).
    from usv_guidance.drift import DriftEstimator

    spec = None if name == 'unicycle' else catalog.spec_of(name)
    limits = LIMITS if spec is None else UsvLimits(60.0, 0.9 * spec.v_max_mps)
    v, st = make(name), UsvState(0.0, 0.0, 0.0, 0.0)
    est, current = DriftEstimator(60.0), (0.0, 0.5)
    for k in range(6000):  # 600 s, a heading of east at 90 % of the top speed
        st = v.step(st, Command(limits.v_max_mps, -st.yaw), limits, 0.1, current)
        d = est.update(0.1 * (k + 1), st.x, st.y, st.yaw, st.speed)
    assert d == pytest.approx(current, abs=0.02)
