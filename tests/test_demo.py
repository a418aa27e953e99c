"""The README's main command, end to end: the bag it writes and the metrics it agrees with."""

import json
import math
import os

import numpy as np
import pytest
from usv_sim.record.bag import read_bag

from conftest import analyze_json, batch_row, processes_of, run_demo


@pytest.fixture
def demo(fresh_demo):
    """The session's one full ``scripts/demo.sh s1_n3 eaw`` run (conftest.fresh_demo)."""
    return fresh_demo


def test_demo_succeeds_and_prints_bag_and_metrics(demo):
    proc, bag, _, _ = demo
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f'bag: {bag}' in proc.stdout
    assert 'max_cross_track_m' in proc.stdout and 'reached_goal' in proc.stdout
    # The run's figures in the bag's folder, the time-lapse among them, named in the output.
    figures = os.path.join(bag, 'figures', 's1_n3')
    assert f'time-lapse: {os.path.join(figures, "timelapse.png")}' in proc.stdout
    assert len([f for f in os.listdir(figures) if f.endswith('.png')]) >= 7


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
    assert counts['/tf'] == ticks  # one message per tick holding all four transforms
    assert counts['/planner/path'] == 1 and counts['/map'] == 1
    # Sim time strictly increases, tick by tick, by dt.
    assert np.all(np.diff(clock) == 100_000_000)
    for stamps in odom_stamps.values():
        assert np.all(np.diff(stamps) > 0)


def test_no_process_is_left_after_the_demo(demo):
    _, _, logs, _ = demo
    assert processes_of(logs) == []


def test_tf_of_each_tick_holds_every_frame_with_the_odometry_pose(demo):
    _, bag, _, _ = demo
    odom, tf = {}, []
    for m in read_bag(bag):
        if m.topic.endswith('/odom'):
            for_frame = m.msg.child_frame_id
            q = m.msg.pose.pose.orientation
            odom[(m.log_time_ns, for_frame)] = (m.msg.pose.pose.position.x,
                                               m.msg.pose.pose.position.y,
                                               math.atan2(q.z, q.w) * 2.0)
        elif m.topic == '/tf':
            tf.append(m)
    frames = ['obstacle_1', 'usv_1/base_link', 'usv_2/base_link', 'usv_3/base_link']
    for m in tf:
        assert sorted(t.child_frame_id for t in m.msg.transforms) == frames
        for t in m.msg.transforms:
            stamp = t.header.stamp.sec * 10 ** 9 + t.header.stamp.nanosec
            assert stamp == m.log_time_ns and t.header.frame_id == 'map'
            x, y, yaw = odom[(stamp, t.child_frame_id)]
            r = t.transform.rotation
            assert (t.transform.translation.x, t.transform.translation.y) == (x, y)
            # The same yaw, with its sign: counter-clockwise from east in both.
            assert math.atan2(r.z, r.w) * 2.0 == pytest.approx(yaw, abs=1e-12)


def test_bag_trace_equals_the_batch_trace_bit_for_bit(demo):
    """Every tick's pose and every command of the ROS run equal the in-process run's exactly."""
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    _, bag, _, _ = demo
    trace = run(load_scenario('s1_n3'), 'eaw').trace.arrays()
    pos, cmd = {}, {}
    for m in read_bag(bag):
        if m.topic.startswith('/usv_') and m.topic.endswith('/odom'):
            i = int(m.topic.split('/')[1][4:])
            pos.setdefault(i, []).append((m.msg.pose.pose.position.x,
                                          m.msg.pose.pose.position.y))
        elif m.topic.startswith('/usv_') and m.topic.endswith('/cmd_vel'):
            i = int(m.topic.split('/')[1][4:])
            cmd.setdefault(i, []).append((m.msg.twist.linear.x, m.msg.twist.angular.z))
    for k, i in enumerate((1, 2, 3)):
        assert np.array_equal(np.array(pos[i]), trace['positions'][:, k, :]), i
        ticks = len(trace['times_s']) - 1  # the final state is not answered by the run
        assert np.array_equal(np.array(cmd[i][:ticks]),
                              np.stack([trace['cmd_speed'][:ticks, k],
                                        trace['cmd_yaw_rate'][:ticks, k]], axis=1)), i


def test_bag_metrics_equal_the_batch_run(demo):
    _, bag, _, env = demo
    row = analyze_json(bag, env)
    expected = batch_row('s1_n3', 'eaw')
    for k, v in expected.items():
        got = row[k] if row[k] is not None else math.nan
        assert got == v or (got != got and v != v), (k, got, v)  # exactly equal (NaN: both)


def test_paced_mode_runs_at_the_asked_real_time_factor(ros_env, tmp_path):
    from conftest import short_scenario

    scenario = short_scenario(tmp_path, duration_s=20.0)
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, 'eaw', tag='paced',
                            extra_env={'USV_LOCKSTEP': 'false', 'USV_RTF': '10'})
    assert proc.returncode == 0, proc.stderr[-2000:]
    status = [json.loads(m.msg.data) for m in read_bag(bag) if m.topic == '/sim/status'][-1]
    assert status['state'] == 'done' and status['ticks'] == 201 and not status['lockstep']
    # The pacing timer fires every dt / RTF of wall time: (ticks - 1) steps take at least that
    # (5 % for timer jitter); a loaded machine may be slower (a step late, tests running
    # beside it), but not four times slower.
    nominal = (status['ticks'] - 1) * 0.1 / 10.0
    assert 0.95 * nominal <= status['loop_wall_s'] <= 4.0 * nominal, status['loop_wall_s']
