"""The recorder's core without ROS: log times, held messages, repeats, /tf, when the run is in."""

import json

from test_bag import odometry
from usv_msgs_py import names
from usv_sim.record.bag import BagWriter, read_bag, serialize, TYPESTORE
from usv_sim.record.recording import (DONE_WAIT_S, HOLD_S, LINGER_S, Recording,
                                      run_custom_data)

T = TYPESTORE.types
START = 1_735_732_800 * 1_000_000_000
DT = 100_000_000


def status(state, ticks=1, answered=None):
    doc = {'state': state, 'start_ns': START, 'ticks': ticks, 'usv_ids': [1],
           'answered_ns': answered or {}, 'scenario': 's1_n3', 'trial': 0}
    return serialize(T['std_msgs/msg/String'](data=json.dumps(doc)), 'std_msgs/msg/String')


def command(stamp_ns):
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    msg = T['geometry_msgs/msg/TwistStamped'](
        header=T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
            sec=sec, nanosec=nsec), frame_id='usv_1/base_link'),
        twist=T['geometry_msgs/msg/Twist'](
            linear=T['geometry_msgs/msg/Vector3'](x=1.0, y=0.0, z=0.0),
            angular=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0)))
    return serialize(msg, 'geometry_msgs/msg/TwistStamped')


def map_message():
    """Return a latched message stamped before the run (by a clock that had not started)."""
    msg = T['nav_msgs/msg/Path'](header=T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=0, nanosec=5), frame_id='map'), poses=[])
    return serialize(msg, 'nav_msgs/msg/Path')


def recording(tmp_path):
    rec = Recording(BagWriter(str(tmp_path / 'bag')), tf_depth=100)
    assert rec.add_topic('/planner/path', 'nav_msgs/msg/Path', True, True, 1)
    assert rec.add_topic('/' + names.TOPIC_SIM_STATUS, 'std_msgs/msg/String', True, True, 1)
    assert rec.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry', True, False, 100)
    assert rec.add_topic('/usv_1/cmd_vel', 'geometry_msgs/msg/TwistStamped', True, False, 100)
    assert not rec.add_topic('/x', 'no_such_msgs/msg/Thing', True, False, 1)
    return rec


def test_latched_messages_wait_for_the_start_and_are_logged_at_tick_0(tmp_path):
    rec = recording(tmp_path)
    rec.message('/planner/path', map_message())
    rec.drain(0.0)
    rec.drain(0.5)
    assert rec.bag.count == 0  # held: the run's start is not known yet
    rec.message('/' + names.TOPIC_SIM_STATUS, status('running'))
    rec.message('/usv_1/odom', odometry(1.0, 2.0, 0.0, START))
    rec.drain(0.6)
    rec.close(0.7)
    got = [(m.topic, m.log_time_ns) for m in read_bag(str(tmp_path / 'bag'))]
    assert ('/planner/path', START) in got and ('/usv_1/odom', START) in got
    assert ('/tf', START) in got  # one /tf of the tick's frames, from the odometry
    assert all(t >= START for _, t in got)
    assert run_custom_data(rec.status)['usv.scenario'] == 's1_n3'


def test_without_a_start_held_messages_go_out_after_hold_s(tmp_path):
    rec = recording(tmp_path)
    rec.message('/planner/path', map_message())
    rec.drain(10.0)
    rec.drain(10.0 + HOLD_S)
    assert rec.bag.count == 0
    rec.drain(10.0 + HOLD_S + 0.01)
    assert rec.bag.count == 1


def test_repeats_are_written_once(tmp_path):
    rec = recording(tmp_path)
    rec.message('/' + names.TOPIC_SIM_STATUS, status('running'))
    for _ in range(3):
        rec.message('/usv_1/cmd_vel', command(START))
    rec.message('/usv_1/cmd_vel', command(START + DT))
    rec.drain(0.0)
    assert rec.repeats == 2 and rec.bag.count == 3


def test_the_run_is_in_once_every_answer_is_or_after_done_wait_s(tmp_path):
    rec = recording(tmp_path)
    assert rec.finished(0.0) is None and rec.missing() == []
    rec.message('/usv_1/odom', odometry(0.0, 0.0, 0.0, START))
    rec.message('/usv_1/odom', odometry(1.0, 0.0, 0.0, START + DT))
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=2, answered={'1': START}))
    rec.drain(1.0)
    assert rec.missing() == [f'/usv_1/cmd_vel @ {START} ns']
    assert rec.finished(1.0 + LINGER_S + 0.1) is None  # waits for the answer
    rec.message('/usv_1/cmd_vel', command(START))
    rec.drain(1.5)
    assert rec.missing() == [] and rec.finished(1.5) == []
    # Complete at once, it still lingers LINGER_S after done (for answers to the last tick).
    rec = recording(tmp_path / 'a')
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=0))
    rec.drain(2.0)
    assert rec.missing() == [] and rec.finished(2.0 + LINGER_S / 2) is None
    assert rec.finished(2.0 + LINGER_S + 0.01) == []
    # Never complete: in after DONE_WAIT_S, saying what is missing.
    rec = recording(tmp_path / 'b')
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=1))
    rec.drain(0.0)
    assert rec.finished(DONE_WAIT_S) is None
    assert rec.finished(DONE_WAIT_S + 0.01) == ['/usv_1/odom']
