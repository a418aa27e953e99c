"""Beyond the unicycle on the ROS graph: a hull in a current and a wind, with noisy navigation."""

import math

import numpy as np
from usv_sim.record.bag import read_bag

from conftest import analyze_json, batch_row, run_demo, short_scenario


def _sea_scenario(tmp_path):
    from usv_sim.sim.scenario import resolve_scenario
    import yaml

    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    team = dict(doc['team'], vessel='otter', t_r_s=57.3, v_max_mps=3.0)
    # The erratic vessel starts 70 % down its lane, so that it is detected within the run.
    obstacle = dict(doc['obstacles'][0], start=[1851.0, 2783.0])
    obstacle.pop('region')
    return short_scenario(
        tmp_path, duration_s=40.0, team=team, obstacles=[obstacle],
        environment={'current': {'speed_mps': 0.5, 'direction_deg': 90.0},
                     'wind': {'speed_mps': 8.0, 'direction_deg': 200.0}},
        navigation={'position_noise_std_m': 1.5, 'heading_noise_std_rad': 0.02,
                    'correlation_time_s': 20.0},
        sensing={'noise_std_m': 1.0, 'latency_s': 0.3})


def test_a_hull_in_a_current_and_a_wind_with_noisy_navigation_is_its_batch_run(ros_env,
                                                                               tmp_path):
    """The bag's true states and commands equal the in-process run's exactly."""
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    scenario = _sea_scenario(tmp_path)
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, 'eaw', tag='sea',
                            extra_env={'USV_FIGURES': '0'})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    trace = run(load_scenario(scenario), 'eaw').trace.arrays()
    truth, odom, cmd, detected = {}, {}, {}, 0
    for m in read_bag(bag):
        if not m.topic.startswith('/usv_'):
            continue
        i = int(m.topic.split('/')[1][4:])
        if m.topic.endswith('/ground_truth'):
            truth.setdefault(i, []).append((m.msg.pose.pose.position.x,
                                            m.msg.pose.pose.position.y))
        elif m.topic.endswith('/odom'):
            odom.setdefault(i, []).append((m.msg.pose.pose.position.x,
                                           m.msg.pose.pose.position.y))
        elif m.topic.endswith('/cmd_vel'):
            cmd.setdefault(i, []).append((m.msg.twist.linear.x, m.msg.twist.angular.z))
        elif m.topic.endswith('/detections'):
            detected += m.msg.width
    assert detected > 0, 'the obstacle was never detected: the latency went untested'
    ticks = len(trace['times_s']) - 1
    for k, i in enumerate((1, 2, 3)):
        assert np.array_equal(np.array(truth[i]), trace['positions'][:, k, :]), i
        assert np.array_equal(np.array(cmd[i][:ticks]),
                              np.stack([trace['cmd_speed'][:ticks, k],
                                        trace['cmd_yaw_rate'][:ticks, k]], axis=1)), i
        # The odometry is the navigation's estimate: off the truth by about its noise.
        err = np.hypot(*(np.array(odom[i]) - np.array(truth[i])).T)
        assert 0.0 < np.median(err) < 6.0, i
    row = analyze_json(bag, ros_env)
    for key, v in batch_row(scenario, 'eaw').items():
        if key == 'scenario':
            continue
        got = row[key] if row[key] is not None else math.nan
        assert got == v or (got != got and v != v), (key, got, v)
