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


def status(state, ticks=1, answered=None, **more):
    doc = {'state': state, 'start_ns': START, 'ticks': ticks, 'usv_ids': [1],
           'answered_ns': answered or {}, 'scenario': 's1_n3', 'trial': 0, **more}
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


def without_simulator(tmp_path):
    rec = Recording(BagWriter(str(tmp_path / 'bag')), tf_depth=100)
    assert rec.add_topic('/planner/path', 'nav_msgs/msg/Path', True, True, 1)
    return rec


def test_a_simulator_that_starts_seconds_after_the_planner_still_starts_the_bag(tmp_path):
    # CI, parallel system tests on 2 cores: the simulator's status came over 2 s after the
    # planner's latched map; the map was logged at 0 and the bag spanned 55 years.
    rec = without_simulator(tmp_path)
    rec.message('/planner/path', map_message())
    for k in range(int(HOLD_S * 10)):  # the drain timer, 0.1 s apart, under HOLD_S
        rec.drain(k / 10)
    assert rec.bag.count == 0
    assert rec.add_topic('/' + names.TOPIC_SIM_STATUS, 'std_msgs/msg/String', True, True, 1)
    rec.drain(HOLD_S + 1.0)  # discovered, its latched status not in yet: still held
    assert rec.bag.count == 0
    rec.drain(10 * HOLD_S)
    assert rec.bag.count == 0
    rec.message('/' + names.TOPIC_SIM_STATUS, status('running'))
    rec.drain(10 * HOLD_S + 0.1)
    rec.close(10 * HOLD_S + 0.2)
    assert log_times(tmp_path) == [('/planner/path', START), ('/sim/status', START)]


def test_without_a_start_held_messages_go_out_after_hold_s(tmp_path):
    rec = without_simulator(tmp_path)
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


def clock(stamp_ns):
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return serialize(T['rosgraph_msgs/msg/Clock'](clock=T['builtin_interfaces/msg/Time'](
        sec=sec, nanosec=nsec)), 'rosgraph_msgs/msg/Clock')


def markers():
    """Return the CDR bytes of an empty MarkerArray: a message without a header."""
    return serialize(T['visualization_msgs/msg/MarkerArray'](markers=[]),
                     'visualization_msgs/msg/MarkerArray')


def log_times(tmp_path, name='bag'):
    return [(m.topic, m.log_time_ns) for m in read_bag(str(tmp_path / name))]


def test_the_first_clock_starts_the_run_and_headerless_messages_take_the_latest_clock(tmp_path):
    rec = recording(tmp_path)
    assert rec.add_topic('/clock', 'rosgraph_msgs/msg/Clock', False, False, 1)
    assert rec.add_topic('/obstacles/markers', 'visualization_msgs/msg/MarkerArray', True,
                         False, 100)
    rec.message('/obstacles/markers', markers())
    rec.message('/usv_1/cmd_vel', command(START - 5 * DT))  # stamped: never held
    rec.drain(0.0)
    assert rec.bag.count == 1
    rec.message('/clock', clock(START + 3 * DT))
    rec.drain(0.1)
    rec.add_topic('/note', 'std_msgs/msg/String', True, False, 10)
    rec.message('/note', serialize(T['std_msgs/msg/String'](data='x'), 'std_msgs/msg/String'))
    rec.message('/clock', clock(START + 7 * DT))
    rec.message('/usv_1/cmd_vel', command(START + 9 * DT))
    rec.drain(0.2)
    rec.close(0.3)
    got = log_times(tmp_path)
    assert ('/obstacles/markers', START + 3 * DT) in got  # held, then at the first /clock
    assert ('/note', START + 3 * DT) in got  # headerless: the latest /clock when written
    assert ('/usv_1/cmd_vel', START - 5 * DT) in got  # written before the start was known
    assert ('/usv_1/cmd_vel', START + 9 * DT) in got and ('/clock', START + 7 * DT) in got
    assert rec.bag.connections['/clock'] is not None


def test_held_headerless_messages_of_a_graph_without_a_simulator_are_logged_at_0(tmp_path):
    rec = without_simulator(tmp_path)
    rec.add_topic('/m', 'visualization_msgs/msg/MarkerArray', True, False, 10)
    rec.message('/m', markers())
    rec.drain(0.0)
    rec.drain(HOLD_S + 0.1)
    rec.close(HOLD_S + 0.2)
    assert log_times(tmp_path) == [('/m', 0)]


def test_the_bag_keeps_each_topics_qos_and_the_run_in_its_metadata(tmp_path):
    rec = recording(tmp_path)
    rec.message('/' + names.TOPIC_SIM_STATUS, status('running'))
    rec.message('/usv_1/odom', odometry(0.0, 0.0, 0.0, START))
    rec.drain(0.0)
    qos = {t: c.ext.offered_qos_profiles[0] for t, c in rec.bag.connections.items()}
    durability = {t: q.durability.name for t, q in qos.items()}
    reliability = {t: q.reliability.name for t, q in qos.items()}
    assert durability['/planner/path'] == 'TRANSIENT_LOCAL' == durability['/sim/status']
    assert durability['/usv_1/odom'] == 'VOLATILE' == durability['/tf']
    assert reliability['/tf'] == 'RELIABLE' == reliability['/usv_1/odom']
    assert qos['/tf'].depth == 100
    data = run_custom_data({'trial': 3, 'family': True, 'scenario': 's', 'other': 1})
    assert data == {'usv.trial': '3', 'usv.family': 'true', 'usv.scenario': 's'}


def test_missing_counts_odometry_per_tick_and_diagnostics_where_there_are_any(tmp_path):
    rec = recording(tmp_path)
    rec.add_topic('/usv_1/guidance/diagnostics', 'sensor_msgs/msg/JointState', True, False, 100)
    rec.message('/usv_1/odom', odometry(0.0, 0.0, 0.0, START))
    rec.message('/usv_1/cmd_vel', command(START))
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=2, answered={'1': START}))
    rec.drain(0.0)
    assert rec.missing() == ['/usv_1/odom', f'/usv_1/guidance/diagnostics @ {START} ns']
    rec.close(0.1)
    rec = recording(tmp_path / 'b')  # no diagnostics topic: a graph of a test, not ours
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=0, answered={'1': START}))
    rec.drain(0.0)
    assert rec.missing() == [f'/usv_1/cmd_vel @ {START} ns']
    assert rec.finished(LINGER_S) is None and rec.finished(DONE_WAIT_S + 1e-6) == rec.missing()


def test_the_run_is_in_once_every_message_the_simulator_sent_is(tmp_path):
    # A recorder that fell behind gets its repairs topic by topic: the odometry may be in
    # while the simulator's other topics are not. Re-sent ticks (byte for byte) count too.
    rec = recording(tmp_path)
    assert rec.add_topic('/clock', 'rosgraph_msgs/msg/Clock', True, True, 10)
    rec.message('/usv_1/odom', odometry(0.0, 0.0, 0.0, START))
    rec.message('/usv_1/odom', odometry(0.0, 0.0, 0.0, START))  # the tick sent again
    rec.message('/clock', clock(START))
    sent = {'/usv_1/odom': 2, '/clock': 2}
    rec.message('/' + names.TOPIC_SIM_STATUS, status('done', ticks=1, sent=sent))
    rec.drain(0.0)
    assert rec.missing() == ['/clock: 1 of 2']
    assert rec.finished(LINGER_S + 0.1) is None
    rec.message('/clock', clock(START + DT))
    rec.drain(1.0)
    assert rec.missing() == [] and rec.finished(1.0) == []
    rec.close(1.1)


def test_ticks_whose_frames_the_simulator_named_are_written_whole_after_a_stall(tmp_path):
    rec = recording(tmp_path)
    assert rec.add_topic('/obstacles/odom', 'nav_msgs/msg/Odometry', True, False, 100)
    rec.message('/' + names.TOPIC_SIM_STATUS, status(
        'running', odometry_frames=['usv_1/base_link', 'obstacle_1']))
    for k in range(40):  # the obstacle's odometry 40 ticks behind the vessel's
        rec.message('/usv_1/odom', odometry(float(k), 0.0, 0.0, START + k * DT))
        rec.drain(k * 0.01)
    for k in range(40):
        rec.message('/obstacles/odom',
                    odometry(0.0, float(k), 0.0, START + k * DT, 'obstacle_1'))
    rec.drain(1.0)
    rec.close(1.1)
    tf = list(read_bag(str(tmp_path / 'bag'), ['/tf']))
    assert len(tf) == 40 and all(len(m.msg.transforms) == 2 for m in tf)


def test_missing_of_a_status_without_optional_keys_and_of_topics_never_heard(tmp_path):
    from usv_sim.record.recording import missing_of

    # A status with none of the keys: nothing is asked for.
    assert missing_of({}, {}, {}, {}, {}) == []
    # A topic the simulator sent on and the recorder never heard of: all of it missing.
    assert missing_of({'sent': {'/clock': 3}}, {}, {}, {}, {}) == ['/clock: 0 of 3']
    assert missing_of({'sent': {'/clock': 1}}, {}, {}, {}, {}) == ['/clock: 0 of 1']
    # No tick count: no odometry asked for.
    assert missing_of({'usv_ids': [1]}, {}, {}, {}, {}) == []
    # An answer stamped 0 with no command written is missing; the newest stamp counts, not
    # the last one written (a command written after a later one).
    assert missing_of({'answered_ns': {'1': 0}}, {}, {}, {}, {}) == ['/usv_1/cmd_vel @ 0 ns']
    rec = recording(tmp_path)
    rec.message('/usv_1/cmd_vel', command(START + 5 * DT))
    rec.message('/usv_1/cmd_vel', command(START + 3 * DT))
    rec.message('/' + names.TOPIC_SIM_STATUS, status(
        'done', ticks=0, answered={'1': START + 5 * DT}))
    rec.drain(0.0)
    assert rec.missing() == []
    # Complete at once: still in only LINGER_S after done, not at it.
    assert rec.finished(LINGER_S) is None and rec.finished(LINGER_S + 1e-9) == []


def test_close_writes_what_came_after_the_last_drain_and_a_later_clock_times_markers(tmp_path):
    rec = recording(tmp_path)
    assert rec.add_topic('/clock', 'rosgraph_msgs/msg/Clock', True, True, 100)
    assert rec.add_topic('/m', 'visualization_msgs/msg/MarkerArray', True, False, 100)
    rec.message('/clock', clock(START))
    rec.drain(0.0)
    rec.message('/clock', clock(START + 4 * DT))
    rec.drain(0.1)
    rec.message('/usv_1/cmd_vel', command(START + 6 * DT))  # after the last drain
    rec.message('/m', markers())  # headerless: at the latest clock, not the first nor a stamp
    rec.close(0.2)
    got = log_times(tmp_path)
    assert ('/m', START + 4 * DT) in got and ('/usv_1/cmd_vel', START + 6 * DT) in got


def test_a_simulator_on_the_graph_keeps_holding_whatever_topic_came_after_it(tmp_path):
    rec = Recording(BagWriter(str(tmp_path / 'bag')), tf_depth=100)
    assert rec.add_topic('/' + names.TOPIC_SIM_STATUS, 'std_msgs/msg/String', True, True, 1)
    assert rec.add_topic('/planner/path', 'nav_msgs/msg/Path', True, True, 1)
    rec.message('/planner/path', map_message())
    rec.drain(0.0)
    rec.drain(HOLD_S + 1.0)
    assert rec.bag.count == 0  # the simulator's start will come: held, however long
    rec.close(HOLD_S + 1.1)
