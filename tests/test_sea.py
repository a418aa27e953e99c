"""Beyond the unicycle on the ROS graph: a hull in a varying current, a wind, noisy navigation."""

import math

import numpy as np
from usv_sim.record.bag import read_bag

from conftest import (analyze_json, assert_bit_identical, batch_row, encounter_scenario,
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
        sensing={'noise_std_m': 1.0, 'latency_s': 0.3})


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
    row = analyze_json(bag, ros_env)
    for key, v in batch_row(scenario, 'eaw').items():
        if key == 'scenario':
            continue
        got = row[key] if row[key] is not None else math.nan
        assert got == v or (got != got and v != v), (key, got, v)
