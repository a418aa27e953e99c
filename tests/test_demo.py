"""The README's main command, end to end: the bag it writes and the metrics it agrees with."""

import json
import math

import numpy as np
import pytest
from usv_sim.bag import read_bag

from conftest import acquire_domain, analyze_json, batch_row, run_demo


def _close(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b or abs(a - b) <= 1e-9 * max(
            1.0, abs(b))
    return a == b


@pytest.fixture(scope='module')
def demo(tmp_path_factory):
    """One full ``scripts/demo.sh s1_n3 eaw`` run, shared by the tests of this module."""
    env, handle = acquire_domain()
    proc, bag, logs = run_demo(env, tmp_path_factory.mktemp('demo'), 's1_n3', 'eaw')
    yield proc, bag, logs, env
    handle.close()


def test_demo_succeeds_and_prints_bag_and_metrics(demo):
    proc, bag, _, _ = demo
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f'bag: {bag}' in proc.stdout
    assert 'max_cross_track_m' in proc.stdout and 'reached_goal' in proc.stdout


def test_bag_has_every_topic_with_the_expected_counts(demo):
    _, bag, _, _ = demo
    counts, clock, odom_stamps, status = {}, [], {}, None
    for m in read_bag(bag):
        counts[m.topic] = counts.get(m.topic, 0) + 1
        if m.topic == '/clock':
            clock.append(m.msg.clock.sec * 10 ** 9 + m.msg.clock.nanosec)
        elif m.topic.endswith('/odom') and m.topic.startswith('/usv_'):
            odom_stamps.setdefault(m.topic, []).append(m.log_time_ns)
        elif m.topic == '/sim/status':
            status = json.loads(m.msg.data)
    assert status is not None and status['state'] == 'done'
    ticks = status['ticks']
    assert ticks > 2000  # the leader needs about 244 s at dt = 0.1 s
    assert counts['/clock'] == ticks
    for i in (1, 2, 3):
        assert counts[f'/usv_{i}/odom'] == ticks
        assert counts[f'/usv_{i}/pose'] == ticks
        assert counts[f'/usv_{i}/detections'] == ticks
        assert counts[f'/usv_{i}/cmd_applied'] == ticks - 1
        # Every tick but the last is answered; the last may be answered before the bag closes.
        assert ticks - 1 <= counts[f'/usv_{i}/cmd_vel'] <= ticks
        assert ticks - 1 <= counts[f'/usv_{i}/guidance/diagnostics'] <= ticks
        assert counts[f'/usv_{i}/markers'] > 0
    assert counts['/obstacles/odom'] == ticks
    assert counts['/tf'] == 4 * ticks
    assert counts['/planner/path'] == 1 and counts['/map'] == 1
    # Sim time strictly increases, tick by tick, by dt.
    assert np.all(np.diff(clock) == 100_000_000)
    for stamps in odom_stamps.values():
        assert np.all(np.diff(stamps) > 0)


def test_bag_metrics_equal_the_batch_run(demo):
    _, bag, _, env = demo
    row = analyze_json(bag, env)
    expected = batch_row('s1_n3', 'eaw')
    for k, v in expected.items():
        got = row[k] if row[k] is not None else math.nan
        assert _close(got, v), (k, got, v)


def test_paced_mode_runs_at_the_asked_real_time_factor(ros_env, tmp_path):
    from conftest import short_scenario

    scenario = short_scenario(tmp_path, duration_s=20.0)
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, 'eaw', tag='paced',
                            extra_env={'USV_LOCKSTEP': 'false', 'USV_RTF': '10'})
    assert proc.returncode == 0, proc.stderr[-2000:]
    status = [json.loads(m.msg.data) for m in read_bag(bag) if m.topic == '/sim/status'][-1]
    assert status['state'] == 'done' and status['ticks'] == 201 and not status['lockstep']
    # 20 s of sim time at 10x: about 2 s of wall time for the run loop.
    assert 1.5 < status['loop_wall_s'] < 4.0
