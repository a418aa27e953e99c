"""AIS reports beside the radar-like detection: range, latency, noise, dropouts, scenario keys."""

import math

import numpy as np
import pytest
from usv_msgs_py.domain import UsvState
from usv_sim.sim.scenario import load_scenario, resolve_scenario, ScenarioError
from usv_sim.sim.sensing import detect, SensingConfig
import yaml

USV = UsvState(0.0, 0.0, 0.0, stamp_ns=10_000_000_000)
# Targets at 100 m (within d), 3 km (within AIS range) and 9 km (beyond it).
SHIPS = [UsvState(100.0, 0.0, 0.0, 3.0), UsvState(0.0, 3000.0, -math.pi / 2, 5.0),
         UsvState(9000.0, 0.0, math.pi, 5.0)]


def test_without_ais_only_the_radar_reports_within_d():
    assert [d.obstacle_id for d in detect(USV, SHIPS, [1, 2, 3], 150.0)] == [1]


def test_ais_reports_every_target_within_its_range_stamped_and_aged_by_its_latency():
    ais = SensingConfig(ais_range_m=5556.0, ais_latency_s=2.0)
    got = detect(USV, SHIPS, [1, 2, 3], 150.0, ais)
    assert [d.obstacle_id for d in got] == [1, 2]
    radar, report = got
    assert (radar.x, radar.y, radar.stamp_ns) == (100.0, 0.0, USV.stamp_ns)  # the radar's own
    # Where the ship was 2 s ago (5 m/s southward: 10 m further north), stamped then.
    assert report.stamp_ns == USV.stamp_ns - 2_000_000_000
    assert (report.x, report.y) == pytest.approx((0.0, 3010.0))
    at_range = SensingConfig(ais_range_m=3000.0)
    assert [d.obstacle_id for d in detect(USV, SHIPS, [1, 2, 3], 150.0, at_range)] == [1, 2]
    assert [d.obstacle_id for d in detect(USV, SHIPS, [1, 2, 3], 150.0,
                                          SensingConfig(ais_range_m=2999.0))] == [1]


def test_ais_noise_and_dropouts_are_seeded_and_leave_the_radar_alone():
    ais = SensingConfig(ais_range_m=5556.0, ais_noise_std_m=10.0, ais_drop_probability=0.3)
    with pytest.raises(ValueError, match='AIS noise or drops need a seeded'):
        detect(USV, SHIPS, [1, 2, 3], 150.0, ais)
    rngs = [np.random.default_rng(4), np.random.default_rng(4)]
    runs = [[detect(USV, SHIPS, [1, 2, 3], 150.0, ais, rng) for _ in range(200)]
            for rng in rngs]
    assert runs[0] == runs[1]
    reports = [d for tick in runs[0] for d in tick if d.obstacle_id == 2]
    assert all(d.obstacle_id != 3 for tick in runs[0] for d in tick)
    assert all(tick[0].x == 100.0 for tick in runs[0])  # the radar: exact, never dropped
    assert 0.6 < len(reports) / 200 < 0.8
    xs = np.array([d.x for d in reports])
    assert 6.0 < xs.std() < 14.0 and abs(xs.mean()) < 3.0


def short_scenario(tmp_path, **changes):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc['map'] = load_scenario('s1_n3').map_yaml
    doc.update(changes)
    path = tmp_path / 'changed.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_the_scenario_keys(tmp_path):
    ais = {'ais_range_m': 5556.0, 'ais_latency_s': 1.5}
    sc = load_scenario(short_scenario(tmp_path, sensing=ais, guidance={'colregs': True}))
    assert sc.sensing.ais_range_m == 5556.0 and sc.sensing.ais_latency_s == 1.5
    assert sc.guidance.colregs is True
    assert load_scenario('s1_n3').sensing.ais_range_m == 0.0  # the paper's d only
    assert load_scenario('s1_n3').guidance.colregs is False
    for bad, key in (({'sensing': {'ais_range_m': -1.0}}, 'sensing.ais_range_m'),
                     ({'sensing': {'ais_drop_probability': 1.0}}, 'sensing.ais_drop_probability'),
                     ({'guidance': {'colregs': 'yes'}}, 'guidance.colregs')):
        with pytest.raises(ScenarioError, match=key.replace('.', r'\.')):
            load_scenario(short_scenario(tmp_path, **bad))


def test_a_radar_range_of_its_own_detects_beyond_the_field_s_d(tmp_path):
    from usv_sim.sim.runner import scenario_path
    from usv_sim.sim.world import World

    sc = load_scenario(short_scenario(tmp_path, sensing={'radar_range_m': 5000.0}))
    assert sc.sensing.radar_range_m == 5000.0
    assert load_scenario('s1_n3').sensing.radar_range_m == 0.0  # the paper's d
    with pytest.raises(ScenarioError, match=r'sensing\.radar_range_m'):
        load_scenario(short_scenario(tmp_path, sensing={'radar_range_m': -1.0}))
    base = load_scenario('s1_n3')
    path = scenario_path(base)
    near, far = World(base, path).observe(), World(sc, path).observe()
    d = base.guidance.fov_radius_m
    for i, s in far.truth.items():
        for o_id, o in far.obstacles:
            r = math.hypot(o.x - s.x, o.y - s.y)
            seen_far = [det.obstacle_id for det in far.detections[i]]
            seen_near = [det.obstacle_id for det in near.detections[i]]
            assert (o_id in seen_far) == (r <= 5000.0)
            assert (o_id in seen_near) == (r <= d)
    # At the start every obstacle is beyond d and within 5 km: the radar alone sees them.
    assert all(near.detections[i] == [] for i in near.truth)
    assert all(len(far.detections[i]) == len(far.obstacles) for i in far.truth)
