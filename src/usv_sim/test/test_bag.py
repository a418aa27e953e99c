"""The bag writer and reader without ROS: /tf from odometry, one /tf per tick, round trips."""

import math
import shutil

import numpy as np
import pytest
from usv_sim.record.bag import (BagWriter, header_stamp_ns, odometry_tf_frame, qos_of, read_bag,
                                serialize, tf_message, TfBatcher, TYPESTORE)

T = TYPESTORE.types


def odometry(x, y, yaw, stamp_ns, child='usv_1/base_link', speed=2.0):
    """Return the CDR bytes of a nav_msgs/Odometry (built with rosbags, not our converter)."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    cov = [0.0] * 36
    msg = T['nav_msgs/msg/Odometry'](
        header=T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
            sec=sec, nanosec=nsec), frame_id='map'),
        child_frame_id=child,
        pose=T['geometry_msgs/msg/PoseWithCovariance'](
            pose=T['geometry_msgs/msg/Pose'](
                position=T['geometry_msgs/msg/Point'](x=x, y=y, z=0.0),
                orientation=T['geometry_msgs/msg/Quaternion'](
                    x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))),
            covariance=np.array(cov)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](
            twist=T['geometry_msgs/msg/Twist'](
                linear=T['geometry_msgs/msg/Vector3'](x=speed, y=0.0, z=0.0),
                angular=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.1)),
            covariance=np.array(cov)))
    return serialize(msg, 'nav_msgs/msg/Odometry')


@pytest.mark.parametrize('yaw', [0.0, 0.7, 2.0, -2.5, math.pi / 2])
def test_tf_frame_of_an_odometry_keeps_position_yaw_sign_and_stamp(yaw):
    parent, child, stamp, x, y, qz, qw = odometry_tf_frame(
        odometry(1961.5, -24.25, yaw, 3_200_000_000, 'obstacle_7'))
    assert (parent, child, stamp, x, y) == ('map', 'obstacle_7', 3_200_000_000, 1961.5, -24.25)
    # Counter-clockwise yaw: qz has the sign of sin(yaw / 2); the angle comes back exactly.
    assert 2.0 * math.atan2(qz, qw) == pytest.approx(yaw, abs=1e-12)
    assert qz * math.sin(yaw / 2) >= 0.0 and qz ** 2 + qw ** 2 == pytest.approx(1.0)


def test_header_stamp_of_stamped_types_only():
    data = odometry(0.0, 0.0, 0.0, 5_123_456_789)
    assert header_stamp_ns('nav_msgs/msg/Odometry', data) == 5_123_456_789
    assert header_stamp_ns('std_msgs/msg/String', data) is None
    assert header_stamp_ns('nav_msgs/msg/Odometry', data[:8]) is None


def frame(child, stamp, x=0.0):
    return ('map', child, stamp, x, 0.0, 0.0, 1.0)


def test_tf_batcher_gives_one_message_per_tick_with_every_frame():
    batcher = TfBatcher(open_ticks=1)
    assert batcher.add(frame('usv_2/base_link', 0)) == []
    assert batcher.add(frame('usv_1/base_link', 0)) == []
    assert batcher.add(frame('usv_1/base_link', 0, x=5.0)) == []   # same child: replaced
    out = batcher.add(frame('obstacle_1', 100))
    assert out == [(0, [frame('usv_1/base_link', 0, x=5.0), frame('usv_2/base_link', 0)])]
    late = batcher.add(frame('usv_3/base_link', 0))               # a late frame of tick 0
    assert late == [(0, [frame('usv_3/base_link', 0)])]
    assert batcher.add(frame('usv_1/base_link', 100)) == []
    assert batcher.flush() == [(100, [frame('obstacle_1', 100), frame('usv_1/base_link', 100)])]
    assert batcher.flush() == []


def test_tf_batcher_writes_a_tick_whole_when_the_vessels_odometry_comes_interleaved():
    # The order a loaded subscriber took them in: usv_1 and usv_2 run a tick ahead of usv_3.
    batcher, out = TfBatcher(), []
    order = [('usv_1', 0), ('usv_2', 0), ('usv_1', 1), ('usv_2', 1), ('usv_3', 0),
             ('usv_1', 2), ('usv_3', 1), ('usv_2', 2), ('usv_3', 2), ('usv_1', 3),
             ('usv_2', 3), ('usv_3', 3), ('usv_1', 4), ('usv_2', 4), ('usv_3', 4)]
    for name, tick in order:
        out += batcher.add(frame(f'{name}/base_link', tick * 100))
    assert [s for s, _ in out] == [0, 100]  # three ticks stay open
    out += batcher.flush()
    assert [s for s, _ in out] == [0, 100, 200, 300, 400]
    assert all(len(frames) == 3 for _, frames in out)  # every tick whole
    assert batcher.add(frame('usv_1/base_link', 400)) == [(400, [frame('usv_1/base_link', 400)])]
    with pytest.raises(ValueError, match='open_ticks'):
        TfBatcher(open_ticks=0)


def test_tf_batcher_with_known_frames_writes_every_tick_whole_after_a_stall():
    # A recorder stopped for 50 ticks catches up topic by topic (DDS repairs each writer's
    # samples on its own): usv_1 and usv_2 come whole, then the obstacle's 50 ticks late.
    batcher, out = TfBatcher(), []
    assert batcher.add(frame('usv_1/base_link', 0)) == []
    out += batcher.expect(['usv_1/base_link', 'usv_2/base_link', 'obstacle_1'], open_ticks=100)
    assert out == []
    for tick in range(50):
        for name in ('usv_1/base_link', 'usv_2/base_link'):
            out += batcher.add(frame(name, tick * 100))
    assert out == []  # no tick whole yet, none closed: fewer than 100 newer ticks
    for tick in range(50):
        out += batcher.add(frame('obstacle_1', tick * 100))
        assert [s for s, _ in out] == list(range(0, (tick + 1) * 100, 100))  # closed at once
    assert all(len(frames) == 3 for _, frames in out)
    assert batcher.add(frame('obstacle_1', 0)) == [(0, [frame('obstacle_1', 0)])]  # closed
    # A tick that never completes closes after open_ticks newer ones, whole ticks meanwhile.
    batcher = TfBatcher()
    batcher.expect(['a', 'b'], open_ticks=3)
    batcher.add(frame('a', 0))
    for tick in (1, 2):
        batcher.add(frame('a', tick))
        batcher.add(frame('b', tick))
    assert batcher.add(frame('a', 3)) == [(0, [frame('a', 0)])]  # three newer ticks seen
    assert batcher.add(frame('b', 0)) == [(0, [frame('b', 0)])]  # a late frame: alone
    assert batcher.add(frame('b', 3)) == [(3, [frame('a', 3), frame('b', 3)])]
    assert batcher.flush() == []
    # A tick whole before its frames were known closes when they are.
    batcher = TfBatcher()
    batcher.add(frame('a', 0))
    batcher.add(frame('b', 0))
    assert batcher.expect(['a', 'b'], open_ticks=3) == [(0, [frame('a', 0), frame('b', 0)])]
    # A long run keeps a bounded memory of the ticks it closed, and closes each once.
    batcher, out = TfBatcher(), []
    batcher.expect(['a', 'b'], open_ticks=3)
    for tick in range(1000):
        out += batcher.add(frame('b', tick)) + batcher.add(frame('a', tick))
    assert [s for s, _ in out] == list(range(1000))
    assert len(batcher._closed) <= 3


def test_bag_round_trip_with_tf_qos_and_log_times(tmp_path):
    path = str(tmp_path / 'bag')
    bag = BagWriter(path, flush_period_s=0.0)
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry', [qos_of(True, False, 100)])
    bag.add_topic('/tf', 'tf2_msgs/msg/TFMessage', [qos_of(True, False, 100)])
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry')  # again: ignored
    for k in range(3):
        data = odometry(10.0 * k, 1.0, 0.3 * k, k * 100_000_000)
        bag.write('/usv_1/odom', k * 100_000_000, data)
        bag.write('/tf', k * 100_000_000, tf_message([odometry_tf_frame(data)]))
    bag.close()
    bag.close()  # twice: harmless
    assert bag.count == 6 and bag.mcap_path.endswith('bag/bag.mcap')
    got = list(read_bag(path))
    assert [m.topic for m in got] == ['/usv_1/odom', '/tf'] * 3
    assert [m.log_time_ns for m in got] == [0, 0, 1e8, 1e8, 2e8, 2e8]
    tf = [m.msg.transforms[0] for m in got if m.topic == '/tf']
    assert [t.transform.translation.x for t in tf] == [0.0, 10.0, 20.0]
    assert [2 * math.atan2(t.transform.rotation.z, t.transform.rotation.w) for t in tf] == \
        pytest.approx([0.0, 0.3, 0.6])
    assert {t.child_frame_id for t in tf} == {'usv_1/base_link'}
    assert [m.msg.pose.pose.position.x for m in read_bag(path, ['/usv_1/odom'])] == \
        [0.0, 10.0, 20.0]
    with pytest.raises(FileExistsError):
        BagWriter(path)


def test_a_bag_without_summary_is_read_as_far_as_it_goes(tmp_path):
    path = str(tmp_path / 'bag')
    bag = BagWriter(path, flush_period_s=0.0)
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry')
    for k in range(5):
        bag.write('/usv_1/odom', k, odometry(float(k), 0.0, 0.0, k))
    bag.flush()
    cut = str(tmp_path / 'cut.mcap')
    shutil.copy(bag.mcap_path, cut)  # the file as a SIGKILL leaves it: no summary
    bag.close()
    assert [m.msg.pose.pose.position.x for m in read_bag(cut)] == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_header_stamps_of_either_byte_order_and_negative_seconds():
    import struct

    little = b'\x00\x01\x00\x00' + struct.pack('<iI', -5, 7)
    big = b'\x00\x00\x00\x00' + struct.pack('>iI', 3, 999_999_999)
    assert header_stamp_ns('rosgraph_msgs/msg/Clock', little) == -5 * 10 ** 9 + 7
    assert header_stamp_ns('rosgraph_msgs/msg/Clock', big) == 3_999_999_999
    big_negative = b'\x00\x00\x00\x00' + struct.pack('>iI', -2, 10)
    assert header_stamp_ns('rosgraph_msgs/msg/Clock', big_negative) == -2 * 10 ** 9 + 10
    assert header_stamp_ns('rosgraph_msgs/msg/Clock', big[:11]) is None


def test_qos_records_say_what_was_offered():
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability

    latched, lossy = qos_of(True, True, 1), qos_of(False, False, 100)
    assert (latched.reliability, latched.durability, latched.depth) == (
        QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, 1)
    assert (lossy.reliability, lossy.durability, lossy.depth) == (
        QosReliability.BEST_EFFORT, QosDurability.VOLATILE, 100)
    for q in (latched, lossy):
        assert q.history == QosHistory.KEEP_LAST and q.avoid_ros_namespace_conventions is False
        for t in (q.deadline, q.lifespan, q.liveliness_lease_duration):
            assert (t.sec, t.nsec) == (2147483647, 4294967295)  # rosbag2's "infinite"


def test_writer_registers_types_closes_once_and_writes_a_summary(tmp_path):
    from mcap.reader import make_reader

    path = str(tmp_path / 'bag')
    bag = BagWriter(path, flush_period_s=3600.0)
    bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    assert bag.types == {'/clock': 'rosgraph_msgs/msg/Clock'} and bag.closed is False
    clock = serialize(T['rosgraph_msgs/msg/Clock'](clock=T['builtin_interfaces/msg/Time'](
        sec=1, nanosec=5)), 'rosgraph_msgs/msg/Clock')
    bag.write('/clock', 1_000_000_005, clock)
    bag.close()
    assert bag.closed is True
    with open(bag.mcap_path, 'rb') as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count == 1
    assert [c.metadata['offered_qos_profiles'] for c in summary.channels.values()] == ['[]']
    with pytest.raises(FileExistsError, match='exists already'):
        BagWriter(path)
    bag.flush()  # after close: harmless


def test_offered_qos_is_stored_per_channel(tmp_path):
    from mcap.reader import make_reader

    bag = BagWriter(str(tmp_path / 'bag'))
    assert bag.flush_period_s == 0.5  # the default: a SIGKILL loses at most about that
    bag.add_topic('/map', 'nav_msgs/msg/OccupancyGrid', [qos_of(True, True, 1)])
    bag.close()
    with open(bag.mcap_path, 'rb') as f:
        meta, = [c.metadata['offered_qos_profiles']
                 for c in make_reader(f).get_summary().channels.values()]
    assert 'transient_local' in meta and 'reliable' in meta and 'depth: 1' in meta


def test_chunks_are_flushed_every_flush_period_only(tmp_path):
    import os
    import time

    path = str(tmp_path / 'bag')
    bag = BagWriter(path, flush_period_s=0.2)
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry')
    data = odometry(0.0, 0.0, 0.0, 0)
    size0 = os.path.getsize(bag.mcap_path)
    bag.write('/usv_1/odom', 0, data)
    assert os.path.getsize(bag.mcap_path) == size0  # pending in the open chunk
    time.sleep(0.25)
    bag.write('/usv_1/odom', 1, data)
    assert os.path.getsize(bag.mcap_path) > size0   # the period passed: chunk written
    bag.close()


def test_tf_message_is_planar_with_split_stamps_and_frames_sorted_by_child():
    frames = [('a', 'z_child', 3_200_000_001, 1.0, 2.0, 0.6, 0.8),
              ('b', 'a_child', 2_000_000_000, 3.0, 4.0, 0.0, 1.0)]
    msg = TYPESTORE.deserialize_cdr(tf_message(frames), 'tf2_msgs/msg/TFMessage')
    t = msg.transforms[0]
    assert (t.header.stamp.sec, t.header.stamp.nanosec) == (3, 200_000_001)
    stamp = msg.transforms[1].header.stamp
    assert (stamp.sec, stamp.nanosec) == (2, 0)
    assert (t.header.frame_id, t.child_frame_id) == ('a', 'z_child')
    assert (t.transform.translation.z, t.transform.rotation.x, t.transform.rotation.y) == (
        0.0, 0.0, 0.0)
    assert (t.transform.rotation.z, t.transform.rotation.w) == (0.6, 0.8)
    batcher = TfBatcher()
    for f in frames:
        batcher.add(f[:2] + (7,) + f[3:])
    assert [f[1] for f in batcher.flush()[0][1]] == ['a_child', 'z_child']


def test_reading_a_folder_without_mcap_or_a_file_without_summary_by_topic(tmp_path):
    with pytest.raises(FileNotFoundError, match='no .mcap file there'):
        list(read_bag(str(tmp_path)))
    path = str(tmp_path / 'bag')
    bag = BagWriter(path, flush_period_s=0.0)
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry')
    bag.add_topic('/usv_2/odom', 'nav_msgs/msg/Odometry')
    for k in range(3):
        bag.write('/usv_1/odom', k, odometry(float(k), 0.0, 0.0, k))
        bag.write('/usv_2/odom', k, odometry(-float(k), 0.0, 0.0, k, 'usv_2/base_link'))
    bag.flush()
    cut = str(tmp_path / 'cut.mcap')
    shutil.copy(bag.mcap_path, cut)
    bag.close()
    for source in (cut, path):
        got = list(read_bag(source, ['/usv_2/odom']))
        assert [(m.topic, m.msgtype, m.log_time_ns) for m in got] == [
            ('/usv_2/odom', 'nav_msgs/msg/Odometry', k) for k in range(3)]
        assert [m.msg.pose.pose.position.x for m in got] == [0.0, -1.0, -2.0]


def test_a_finished_bag_reads_in_log_time_order_and_a_lone_file_in_file_order(tmp_path):
    import os

    # The recorder writes a tick's /tf after the next tick's odometry: out of log-time order.
    path = str(tmp_path / 'bag')
    bag = BagWriter(path)
    bag.add_topic('/usv_1/odom', 'nav_msgs/msg/Odometry')
    for k in (0, 2, 1):
        bag.write('/usv_1/odom', k, odometry(float(k), 0.0, 0.0, k))
    bag.close()
    assert [m.log_time_ns for m in read_bag(path)] == [0, 1, 2]
    # The same finished file alone in a folder without metadata.yaml: the streaming pass.
    lone = tmp_path / 'lone'
    lone.mkdir()
    shutil.copy(bag.mcap_path, lone / 'lone.mcap')
    assert not os.path.exists(lone / 'metadata.yaml')
    assert [m.log_time_ns for m in read_bag(str(lone))] == [0, 2, 1]
    assert [m.log_time_ns for m in read_bag(str(lone / 'lone.mcap'))] == [0, 2, 1]
