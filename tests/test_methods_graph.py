"""The field's standard methods on the ROS graph: the bag is the batch run, bit for bit."""

import numpy as np
import pytest
from usv_sim.record.bag import read_bag

from conftest import run_demo, short_scenario


@pytest.mark.parametrize('method', ['sbmpc', 'vo'])
def test_the_method_on_the_graph_is_its_batch_run(ros_env, tmp_path, method):
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario, resolve_scenario
    import yaml

    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    # The erratic vessel starts 70 % down its lane: the methods act within the 40 s.
    obstacle = dict(doc['obstacles'][0], start=[1851.0, 2783.0])
    obstacle.pop('region')
    scenario = short_scenario(tmp_path, duration_s=40.0, obstacles=[obstacle])
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, method, tag=method,
                            extra_env={'USV_FIGURES': '0'})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = run(load_scenario(scenario), method)
    trace = result.trace.arrays()
    pos, cmd = {}, {}
    for m in read_bag(bag):
        if not m.topic.startswith('/usv_'):
            continue
        i = int(m.topic.split('/')[1][4:])
        if m.topic.endswith('/odom'):
            pos.setdefault(i, []).append((m.msg.pose.pose.position.x,
                                          m.msg.pose.pose.position.y))
        elif m.topic.endswith('/cmd_vel'):
            cmd.setdefault(i, []).append((m.msg.twist.linear.x, m.msg.twist.angular.z))
    ticks = len(trace['times_s']) - 1
    for k, i in enumerate((1, 2, 3)):
        assert np.array_equal(np.array(pos[i]), trace['positions'][:, k, :]), i
        assert np.array_equal(np.array(cmd[i][:ticks]),
                              np.stack([trace['cmd_speed'][:ticks, k],
                                        trace['cmd_yaw_rate'][:ticks, k]], axis=1)), i
    # The obstacle came within d (150 m): the method had a target to act on.
    assert result.metrics['min_obstacle_distance_m'] < 150.0
