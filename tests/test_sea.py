"""Beyond the unicycle on the ROS graph: a hull in a varying current, a wind, noisy navigation."""

import json
import math
import os

import numpy as np
from usv_sim.record.bag import read_bag

from conftest import (analyze_json, assert_bit_identical, batch_row, encounter_scenario, ROOT,
                      run_demo, trace_of)


def _sea_scenario(tmp_path):
    from usv_sim.sim.scenario import resolve_scenario
    import yaml

    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    # A hull circle of 1 m: the guidance counts the distance between the hulls (the nodes
    # get it as clearance_m).
    team = dict(doc['team'], vessel='otter', t_r_s=57.3, v_max_mps=3.0, hull_radius_m=1.0)
    # The erratic vessel starts 70 % down its lane, so that it is detected within the run.
    return encounter_scenario(
        tmp_path, 40.0, share=0.7, team=team,
        # A slowly varying current (its period short enough to vary within the 40 s run).
        environment={'current': {'speed_mps': 0.5, 'direction_deg': 90.0, 'swing_mps': 0.2,
                                 'veer_deg': 20.0, 'period_s': 60.0},
                     'wind': {'speed_mps': 8.0, 'direction_deg': 200.0}},
        navigation={'position_noise_std_m': 1.5, 'heading_noise_std_rad': 0.02,
                    'correlation_time_s': 20.0},
        sensing={'noise_std_m': 1.0, 'latency_s': 0.3},
        # The guard on, counting team mates: 40 m between hull circles is inside the team's
        # 50 m spacing, so it acts on them too (the nodes get the mates' hulls as
        # team_clearance_m).
        guard=True, guard_params={'team_radius_m': TEAM_RADIUS_M},
        # The followers' spacing term looks ahead (usv-sea's 0.1 t_r on a hull; here 0.5 t_r,
        # 29 s, so that the look-ahead moves the team within the 40 s run), and the guidance
        # estimates its drift (usv-sea's 60 s window; here 10 s, so that the guard rolls out
        # with it for most of the run).
        guidance={'spacing_lookahead_tr': 0.5, 'drift_window_s': 10.0})


TEAM_RADIUS_M = 40.0


def rewritten(tmp_path, scenario, key, value):
    """Return ``scenario`` written again with its top-level ``key`` set to ``value``."""
    import yaml

    with open(scenario, encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc[key] = value
    path = tmp_path / f'without_{key}.yaml'
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump(doc, f)
    return str(path)


def test_a_hull_in_a_current_and_a_wind_with_noisy_navigation_is_its_batch_run(ros_env,
                                                                               tmp_path):
    """The bag's true states and commands equal the in-process run's exactly."""
    scenario = _sea_scenario(tmp_path)
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, 'eaw', tag='sea',
                            extra_env={'USV_FIGURES': '0'})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    ids = [1, 2, 3]
    assert_bit_identical(bag, scenario, ids, 'eaw', '/ground_truth')  # the true states
    truth, _ = trace_of(bag, ids, '/ground_truth')
    odom, _ = trace_of(bag, ids)
    detected = sum(m.msg.width for m in read_bag(bag) if m.topic.endswith('/detections'))
    assert detected > 0, 'the obstacle was never detected: the latency went untested'
    for i in ids:
        # The odometry is the navigation's estimate: off the truth by about its noise.
        err = np.hypot(*(np.array(odom[i]) - np.array(truth[i])).T)
        assert 0.0 < np.median(err) < 6.0, i
    # /usv_<i>/nav_error is the estimate less the truth, tick by tick (the sea layout's plot).
    errors = {i: {} for i in ids}  # the first per stamp (a tick's inputs may be sent again)
    for m in read_bag(bag):
        if m.topic.endswith('/nav_error'):
            stamp = m.msg.header.stamp.sec * 10 ** 9 + m.msg.header.stamp.nanosec
            errors[int(m.topic.split('/')[1][4:])].setdefault(stamp, list(m.msg.position))
    for i in ids:
        assert len(errors[i]) == len(truth[i]) > 0
        e = np.array([errors[i][s] for s in sorted(errors[i])])
        d = np.array(odom[i])[:, :2] - np.array(truth[i])[:, :2]
        assert np.array_equal(e[:, 1:3], d)
        assert list(e[:, 0]) == [math.hypot(*r) for r in d]  # as the simulator computes it
        assert np.all(np.abs(e[:, 3]) < 0.2)  # the heading's error: its noise (0.02 rad)
    # Every topic the sea layout plots is in such a bag.
    layout = json.load(open(os.path.join(ROOT, 'src', 'usv_sim', 'usv_sim', 'foxglove',
                                         'usv_sea_layout.json')))
    topics = {m.topic for m in read_bag(bag)}
    for panel in layout['configById'].values():
        for path in panel.get('paths', []):
            assert path['value'].split('.')[0] in topics
    # The team check acted: without it the guard acts in fewer ticks.
    ours = batch_row(scenario, 'eaw')
    alone = rewritten(tmp_path, scenario, 'guard_params', {'team_radius_m': 0.0})
    assert ours['guard_acted_ticks'] > batch_row(alone, 'eaw')['guard_acted_ticks']
    # The look-ahead moved the team: the bag's equality above covers the nodes' parameter.
    paper = batch_row(rewritten(tmp_path, scenario, 'guidance', {}), 'eaw')
    assert paper['distance_travelled_m'] != ours['distance_travelled_m']
    # So did the drift estimate (in the guard's rollout): the bag's equality covers it too.
    still = batch_row(rewritten(tmp_path, scenario, 'guidance', {'spacing_lookahead_tr': 0.5}),
                      'eaw')
    assert still['distance_travelled_m'] != ours['distance_travelled_m']
    row = analyze_json(bag, ros_env)
    for key, v in ours.items():
        if key == 'scenario':
            continue
        got = row[key] if row[key] is not None else math.nan
        assert got == v or (got != got and v != v), (key, got, v)
