"""
The recorded bag is a real rosbag2 MCAP bag that independent readers decode.

The analyzer recomputes its metrics and figures and refuses what it cannot analyze.
"""

import json
import os
import subprocess

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest

from conftest import bag_mcap, ROOT

SAMPLE = os.path.join(ROOT, 'bags', 'sample', 's1_n3_eaw_125s')
MCAP = os.path.join(SAMPLE, 's1_n3_eaw_125s.mcap')
VISUAL = ('nav_msgs/msg/OccupancyGrid', 'nav_msgs/msg/Path', 'geometry_msgs/msg/PoseStamped',
          'visualization_msgs/msg/MarkerArray', 'sensor_msgs/msg/PointCloud2')


@pytest.fixture
def bag(bag_folder):
    """The committed sample bag and a bag the current recorder has just written."""
    return bag_folder


def test_every_message_decodes_with_mcap_ros2_and_visuals_are_in_map(bag):
    seen, frames = {}, set()
    with open(bag_mcap(bag), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 0
        assert all(s.encoding == 'ros2msg' and len(s.data) > 0
                   for s in summary.schemas.values())
        assert all(c.message_encoding == 'cdr' and 'offered_qos_profiles' in c.metadata
                   for c in summary.channels.values())
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            if schema.name in VISUAL:
                if schema.name == 'visualization_msgs/msg/MarkerArray':
                    frames |= {m.header.frame_id for m in decoded.markers}
                else:
                    frames.add(decoded.header.frame_id)
        assert summary.statistics.message_count == sum(seen.values())
        names = {m.name for m in reader.iter_metadata()}
    assert 'rosbag2' in names
    assert frames == {'map'}
    for topic in ('/map', '/planner/path', '/usv_1/pose', '/obstacles/markers', '/tf',
                  '/usv_2/markers', '/usv_3/guidance/diagnostics', '/clock'):
        assert seen.get(topic, 0) > 0, topic


def test_every_message_decodes_with_rosbags(bag):
    from rosbags.highlevel import AnyReader
    from pathlib import Path

    with AnyReader([Path(bag)]) as reader:
        n = 0
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            n += 1
        assert n == reader.message_count


def test_analyze_plots_every_figure(tmp_path):
    out = tmp_path / 'plots'
    proc = subprocess.run(['usv-analyze', SAMPLE, '--plots', str(out), '--json', '--csv',
                           str(tmp_path / 'rows.csv')], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)[0]
    assert row['scenario'] == 's1_n3' and row['method'] == 'eaw'
    assert row['reached_goal'] is False and row['collided'] is False
    files = sorted(p.name for p in (out / 's1_n3').iterdir())
    assert files == sorted(['w_s.png', 'cross_track.png', 'inter_usv_force.png',
                            'obstacle_force.png', 'orientation.png', 'obstacle_distance.png',
                            'timelapse.png'])
    assert all((out / 's1_n3' / f).stat().st_size > 10_000 for f in files)
    assert (tmp_path / 'rows.csv').read_text().startswith('scenario,method,trial,seed,')


def test_analyze_refuses_what_it_cannot_read(tmp_path):
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'this is not an mcap file at all' * 10)
    for path in (str(junk), str(tmp_path / 'missing')):
        proc = subprocess.run(['usv-analyze', path], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('usv-analyze: error:'), proc.stderr


def test_analyze_names_missing_topics(tmp_path):
    from usv_sim.record.bag import BagWriter, serialize, TYPESTORE

    bag = BagWriter(str(tmp_path / 'clock_only'))
    bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    t = TYPESTORE.types
    msg = t['rosgraph_msgs/msg/Clock'](clock=t['builtin_interfaces/msg/Time'](sec=1, nanosec=0))
    bag.write('/clock', 1_000_000_000, serialize(msg, 'rosgraph_msgs/msg/Clock'))
    bag.close()
    proc = subprocess.run(['usv-analyze', str(tmp_path / 'clock_only')], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and '/planner/path' in proc.stderr and 'odom' in proc.stderr


def test_truncated_bag_is_analyzed_up_to_its_end_with_a_warning(tmp_path):
    cut = tmp_path / 'cut.mcap'
    data = open(MCAP, 'rb').read()
    cut.write_bytes(data[:len(data) // 2])  # no summary, no footer: as after a SIGKILL
    proc = subprocess.run(['usv-analyze', str(cut), '--json'], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert 'warning' in proc.stderr and 'truncated' in proc.stderr
    row = json.loads(proc.stdout)[0]
    assert row['distance_travelled_m'] > 0


@pytest.mark.parametrize('name', ['usv_layout.json'])
def test_foxglove_layout_names_the_bag_topics(name):
    from usv_msgs_py import display

    layout = json.load(open(os.path.join(ROOT, 'src', 'usv_sim', 'usv_sim', 'foxglove', name)))
    three_d = next(v for k, v in layout['configById'].items() if k.startswith('3D!'))
    assert three_d['followTf'] == 'map'
    with open(MCAP, 'rb') as f:
        topics = {c.topic for c in make_reader(f).get_summary().channels.values()}
    # The sample has 3 USVs; the layout also serves teams of up to 6 (s1_n6).
    extra = {t for t in three_d['topics'] if t.split('/')[1] in ('usv_4', 'usv_5', 'usv_6')}
    assert set(three_d['topics']) - extra <= topics
    assert {t.replace('usv_4', 'usv_1') for t in extra if 'usv_4' in t} == {
        t for t in topics if t.startswith('/usv_1/') and t in three_d['topics']}
    for key, panel in layout['configById'].items():
        for path in panel.get('paths', []):
            assert path['value'].split('.')[0] in topics
    # North up, on the scene: a top-down camera centred (targetOffset, which the viewer uses)
    # between the shipped scenarios' start and goal, unrotated.
    cam = three_d['cameraState']
    assert (cam['phi'], cam['thetaOffset'], cam['perspective']) == (0, 0, False)
    assert cam['targetOffset'][:2] == pytest.approx([(1961 + 1664) / 2, (2490 + 3859) / 2],
                                                    abs=5)
    # Colours as the publishers draw them (one place: usv_msgs_py.display).
    for k in range(6):
        assert three_d['topics'][f'/usv_{k + 1}/pose']['color'] == display.css(
            display.usv_color(k))
    # Titles for both viewers, distinct axis labels.
    plots = [v for k, v in layout['configById'].items() if k.startswith('Plot!')]
    for panel in layout['configById'].values():
        assert panel['foxglovePanelTitle'] == panel['lichtblickPanelTitle'] != ''
    assert len({p['yAxisLabel'] for p in plots}) == len(plots) == 3


def test_the_sea_layout_is_the_shipped_one_with_a_navigation_error_plot():
    """usv_sea_layout.json (runs with navigation noise) cannot drift from usv_layout.json."""
    folder = os.path.join(ROOT, 'src', 'usv_sim', 'usv_sim', 'foxglove')
    main = json.load(open(os.path.join(folder, 'usv_layout.json')))
    sea = json.load(open(os.path.join(folder, 'usv_sea_layout.json')))
    nav = sea['configById'].pop('Plot!nav')
    assert sea['configById'] == main['configById']
    xte = main['configById']['Plot!xte']
    assert [p['value'] for p in nav['paths']] == [
        f'/usv_{k}/nav_error.position[0]' for k in (1, 2, 3)]
    assert [p['color'] for p in nav['paths']] == [p['color'] for p in xte['paths']]
    assert nav['foxglovePanelTitle'] == nav['lichtblickPanelTitle'] != ''

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node['first']) + leaves(
            node['second'])
    assert sorted(leaves(sea['layout'])) == sorted(list(main['configById']) + ['Plot!nav'])


def test_bag_spans_the_run_from_its_start_time(bag):
    """Every log time lies in [start_time, end]; the start is in the bag's metadata."""
    import yaml

    with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as f:
        meta = yaml.safe_load(f)['rosbag2_bagfile_information']
    custom = meta['custom_data']
    start = int(custom['usv.start_ns'])
    assert custom['usv.start_time'] == '2025-01-01T12:00:00Z'
    assert start == 1_735_732_800 * 1_000_000_000
    assert custom['usv.scenario'] == 's1_n3' and custom['usv.method'] == 'eaw'
    assert meta['starting_time']['nanoseconds_since_epoch'] == start
    ticks = int(custom['usv.ticks'])
    assert meta['duration']['nanoseconds'] == (ticks - 1) * 100_000_000
    with open(bag_mcap(bag), 'rb') as f:
        reader = make_reader(f)
        stats = reader.get_summary().statistics
        assert stats.message_start_time == start
        assert stats.message_end_time == start + (ticks - 1) * 100_000_000
        rosbag2 = next(m for m in reader.iter_metadata() if m.name == 'rosbag2')
    assert 'usv.start_time' in rosbag2.metadata['serialized_metadata']


def test_the_latest_trail_message_holds_the_whole_track(bag):
    """A viewer that keeps only the latest message per topic after a seek draws every trail."""
    trails, odom = {}, {}
    with open(bag_mcap(bag), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, msg in reader.iter_decoded_messages(
                topics=['/usv_1/trail', '/usv_1/odom']):
            if channel.topic == '/usv_1/trail':
                trails[message.log_time] = msg.markers
            else:
                odom[message.log_time] = (msg.pose.pose.position.x, msg.pose.pose.position.y)
    stamps = sorted(odom)
    for t, markers in trails.items():
        assert len(markers) == 1 and markers[0].id == 0 and markers[0].type == 4  # LINE_STRIP
        points = [(p.x, p.y) for p in markers[0].points]
        # Every 10th tick up to this one (a lone first point is doubled: a line of one point).
        expected = [odom[s] for s in stamps[:stamps.index(t) + 1:10]]
        if len(expected) == 1:
            expected *= 2
        assert points[:len(expected)] == expected, t  # exact: float64 end to end
    assert len(trails) >= len(stamps) // 10

def test_the_sample_bag_is_what_the_viewer_test_replays_in_structure(fresh_demo):
    """
    The committed sample has the fresh bag's topics, types, schemas, QoS and cadence.

    tests/test_viewer.py replays the fresh bag only (a real-viewer replay costs two minutes of
    software WebGL); what a viewer draws depends on the channels, their schemas and the
    messages' rates, so the sample, with all of these the fresh bag's, draws as that one does.
    Both decode with Foxglove's own libraries (tests/test_foxglove_decode.py).
    """
    from conftest import SAMPLE_BAG

    proc, fresh, _, _ = fresh_demo
    assert proc.returncode == 0, proc.stderr[-2000:]

    def structure(folder):
        with open(bag_mcap(folder), 'rb') as f:
            summary = make_reader(f).get_summary()
        schemas = {s.id: (s.name, s.encoding, s.data) for s in summary.schemas.values()}
        stats = summary.statistics
        span_s = (stats.message_end_time - stats.message_start_time) / 1e9
        counts = stats.channel_message_counts
        return {c.topic: (schemas[c.schema_id], c.message_encoding,
                          c.metadata.get('offered_qos_profiles'),
                          round(counts.get(c.id, 0) / span_s, 1))
                for c in summary.channels.values()}

    sample, new = structure(SAMPLE_BAG), structure(fresh)
    assert sample.keys() == new.keys()
    for topic in sample:
        *s_kind, s_rate = sample[topic]
        *n_kind, n_rate = new[topic]
        assert s_kind == n_kind, topic
        # Messages per second of the run (latched topics: one message over either span).
        assert s_rate == pytest.approx(n_rate, rel=0.05, abs=0.05), topic
