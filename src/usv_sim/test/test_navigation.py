"""Own-navigation noise, the radar seen through it, and detection latency."""

from dataclasses import replace
import math

import numpy as np
import pytest
from usv_msgs_py.domain import UsvState
from usv_msgs_py.geometry import wire_yaw
from usv_sim.sim.runner import run, scenario_path
from usv_sim.sim.scenario import load_scenario, resolve_scenario, ScenarioError
from usv_sim.sim.sensing import detect, NavigationConfig, NavigationErrors, SensingConfig
from usv_sim.sim.world import World
import yaml


def _scenario(**changes):
    sc = load_scenario('s1_n3')
    return replace(sc, **changes)


def test_without_navigation_noise_the_guidance_reads_the_truth_itself():
    sc = _scenario()
    obs = World(sc, scenario_path(sc)).observe()
    assert obs.estimates is obs.truth and obs.true_team is obs.team
    assert not obs.noisy_navigation


@pytest.mark.parametrize('tau', [0.0, 20.0])
def test_the_errors_have_their_standard_deviation_and_correlation_time(tau):
    dt, sigma, heading = 0.1, 2.0, 0.02
    nav = NavigationErrors(NavigationConfig(sigma, heading, tau), [1, 2], dt,
                           np.random.default_rng(7))
    xs = []
    for _ in range(40000):
        xs.append(nav.errors[1])
        nav.advance()
    e = np.array(xs)
    # Stationary from tick 0: the std is sigma over the whole run (Gauss-Markov, 400 tau of
    # samples at most 2000 independent ones: within 10 %).
    assert e[:, 0].std() == pytest.approx(sigma, rel=0.1)
    assert e[:, 2].std() == pytest.approx(heading, rel=0.1)
    lag1 = np.corrcoef(e[:-1, 1], e[1:, 1])[0, 1]
    expected = math.exp(-dt / tau) if tau else 0.0
    assert lag1 == pytest.approx(expected, abs=0.02)
    assert nav.errors[1] != nav.errors[2]  # each USV its own


def test_noisy_navigation_moves_what_the_guidance_sees_not_the_truth():
    nav = NavigationConfig(position_noise_std_m=3.0, heading_noise_std_rad=0.05)
    sc = _scenario(navigation=nav)
    path = scenario_path(sc)
    world, clean = World(sc, path), World(_scenario(), path)
    obs, ref = world.observe(), clean.observe()
    assert obs.truth == ref.truth and obs.true_team == ref.team  # the truth is untouched
    assert obs.noisy_navigation
    err = world._nav.errors
    for i, s in obs.truth.items():
        est = obs.team[i]
        assert est.x == s.x + err[i][0] and est.y == s.y + err[i][1]
        assert est.yaw == wire_yaw(math.remainder(s.yaw + err[i][2], 2 * math.pi))
        assert (est.speed, est.yaw_rate) == (s.speed, s.yaw_rate)
        assert obs.estimates[i].x == est.x
    assert world.observe() is obs  # one observation per tick
    # The run's trace and metrics are of the true states; two runs are the same run.
    sc = replace(sc, duration_s=20.0)
    a, b = run(sc, 'eaw'), run(sc, 'eaw')
    assert a.trace.positions == b.trace.positions
    plain = run(replace(sc, navigation=NavigationConfig()), 'eaw')
    assert a.trace.positions[0] == plain.trace.positions[0]  # tick 0: the true start
    assert a.trace.positions[-1] != plain.trace.positions[-1]  # noisy commands, other path


def test_the_radar_reports_targets_relative_to_where_the_usv_believes_it_is():
    usv = UsvState(10.0, 20.0, 0.3, stamp_ns=5)
    ob = UsvState(110.0, 20.0, 0.0)
    dx, dy, dpsi = 4.0, -3.0, math.radians(10.0)
    (det,) = detect(usv, [ob], [1], 150.0, nav_error=(dx, dy, dpsi))
    # The relative position (100, 0) turned by the heading error, from the estimated own.
    assert det.x == pytest.approx(10.0 + dx + 100.0 * math.cos(dpsi), abs=1e-9)
    assert det.y == pytest.approx(20.0 + dy + 100.0 * math.sin(dpsi), abs=1e-9)
    # AIS (the target's own fix) does not depend on the receiver's error.
    far = UsvState(1010.0, 20.0, 0.0)
    cfg = SensingConfig(ais_range_m=5000.0)
    (ais,) = detect(usv, [far], [1], 150.0, cfg, nav_error=(dx, dy, dpsi))
    assert (ais.x, ais.y) == (1010.0, 20.0)


def test_a_detection_latency_delivers_each_detection_late_stamped_when_made():
    sc = _scenario()
    path = scenario_path(sc)
    on_time = World(sc, path)
    late = World(replace(sc, sensing=SensingConfig(latency_s=0.5)), path)
    made, got = [], []
    for _ in range(2000):  # the obstacle comes within d after about 150 s
        made.append(on_time.observe().detections)
        got.append(late.observe().detections)
        cmd = {}
        on_time.step(cmd)
        late.step(cmd)
    assert any(made[k][1] for k in range(2000)), 'the obstacle is never seen: no test'
    for k in range(2000):
        expected = made[k - 5] if k >= 5 else {i: [] for i in made[k]}
        assert got[k] == expected  # 5 ticks (0.5 s) late, the same detections and stamps


def test_the_scenario_keys(tmp_path):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc['map'] = load_scenario('s1_n3').map_yaml

    def load(**changes):
        path = tmp_path / 'n.yaml'
        path.write_text(yaml.safe_dump({**doc, **changes}))
        return load_scenario(str(path))
    sc = load(navigation={'position_noise_std_m': 1.5, 'heading_noise_std_rad': 0.01,
                          'correlation_time_s': 30.0}, sensing={'latency_s': 0.3})
    assert sc.navigation == NavigationConfig(1.5, 0.01, 30.0) and sc.sensing.latency_s == 0.3
    assert load_scenario('s1_n3').navigation == NavigationConfig()
    assert not load_scenario('s1_n3').navigation.enabled
    for bad, key in (({'navigation': {'position_noise_std_m': -1.0}},
                      'navigation.position_noise_std_m'),
                     ({'navigation': {'gnss': 'rtk'}}, 'navigation.gnss'),
                     ({'navigation': {'heading_noise_std_rad': 4.0}},
                      'navigation.heading_noise_std_rad'),
                     ({'sensing': {'latency_s': -0.1}}, 'sensing.latency_s')):
        with pytest.raises(ScenarioError, match=key.replace('.', r'\.')):
            load(**bad)


def test_the_tracker_key_is_the_prediction_model(tmp_path):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc['map'] = load_scenario('s1_n3').map_yaml

    def load(guidance):
        path = tmp_path / 't.yaml'
        path.write_text(yaml.safe_dump({**doc, 'guidance': guidance}))
        return load_scenario(str(path))
    for name in ('cubic', 'kf', 'imm'):
        assert load({'tracker': name}).guidance.prediction_model == name
    assert load({'tracker': 'kf', 'prediction_model': 'kf'}).guidance.prediction_model == 'kf'
    with pytest.raises(ScenarioError, match=r"'guidance\.tracker'.*give one of them"):
        load({'tracker': 'kf', 'prediction_model': 'imm'})
    with pytest.raises(ScenarioError, match=r"'guidance\.tracker'"):
        load({'tracker': 'kalman'})
