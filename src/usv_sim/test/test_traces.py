"""Run traces: CSV and JSON written as documented, read back bit for bit, from both CLIs."""

import json
import math
import os

import numpy as np
import pytest
from usv_sim.lab.batch import main as batch_main
from usv_sim.record.traces import (FIELDS, heading_to_course_deg, read_trace, scenario_meta,
                                   trace_name, write_trace)
from usv_sim.sim.runner import run
from usv_sim.sim.scenario import load_scenario, resolve_scenario


def _arrays(ticks=3):
    t = 100.0 + 0.1 * np.arange(ticks)  # a run's clock need not start at 0
    rng = np.random.default_rng(3)
    return {'times_s': t, 'positions': rng.normal(0.0, 1e3, (ticks, 2, 2)),
            'yaws': rng.normal(0.0, 2.0, (ticks, 2)), 'speeds': rng.random((ticks, 2)) / 3.0,
            'obstacles': rng.normal(0.0, 1e3, (ticks, 1, 2)),
            'obstacle_yaws': np.full((ticks, 1), math.pi), 'obstacle_speeds': np.full(
                (ticks, 1), 8.0)}


def test_a_trace_reads_back_bit_for_bit_in_the_documented_layout(tmp_path):
    a = _arrays()
    a['positions'][1, 0, 0] = 1e-300
    a['speeds'][2, 1] = math.nan
    csv_path, json_path = write_trace(str(tmp_path / 'traces'), 'x-aw-0', a, (1, 5), (9,),
                                      {'scenario': 'x'})
    assert csv_path.endswith('traces/x-aw-0.csv') and json_path.endswith('traces/x-aw-0.json')
    lines = open(csv_path).read().splitlines()
    assert lines[0] == ','.join(FIELDS) == 't_s,kind,id,x_m,y_m,heading_rad,speed_mps'
    assert len(lines) == 1 + 3 * 3  # a row per tick and vessel
    assert [ln.split(',')[1:3] for ln in lines[1:4]] == [['usv', '1'], ['usv', '5'],
                                                         ['target', '9']]
    assert lines[1].split(',')[0] == '0.0'  # time since the run's start
    back = read_trace(csv_path)
    assert np.array_equal(back['times_s'], a['times_s'] - a['times_s'][0])
    assert back['usv']['ids'] == [1, 5] and back['target']['ids'] == [9]
    assert np.array_equal(back['usv']['positions'], a['positions'])
    assert np.array_equal(back['usv']['headings'], a['yaws'])
    assert np.array_equal(back['usv']['speeds'], a['speeds'], equal_nan=True)
    assert np.array_equal(back['target']['positions'], a['obstacles'])
    assert np.array_equal(back['target']['headings'], a['obstacle_yaws'])
    doc = json.load(open(json_path))
    assert doc['scenario'] == 'x' and doc['usv_ids'] == [1, 5] and doc['target_ids'] == [9]
    assert doc['ticks'] == 3 and doc['frame']['x'].startswith('east')
    assert 'counter-clockwise' in doc['frame']['heading']


def test_names_are_safe_file_names_and_headings_convert_to_courses():
    assert trace_name('s1_n3', 'eaw', 4) == 's1_n3-eaw-4'
    assert trace_name('traffic situation/01', 'aw') == 'traffic_situation_01-aw'
    assert heading_to_course_deg(0.0) == 90.0  # east
    assert heading_to_course_deg(math.pi / 2) == 0.0  # north
    assert heading_to_course_deg(-math.pi / 2) == 180.0
    assert heading_to_course_deg(math.pi) == pytest.approx(270.0)


def test_what_is_not_a_trace_is_refused_naming_the_file_and_line(tmp_path):
    bad = tmp_path / 'runs.csv'
    bad.write_text('scenario,method\ns1_n3,aw\n')
    with pytest.raises(ValueError, match='runs.csv: not a trace'):
        read_trace(str(bad))
    bad.write_text(','.join(FIELDS) + '\n0.0,boat,1,0,0,0,0\n')
    with pytest.raises(ValueError, match='line 2: not a trace row'):
        read_trace(str(bad))


def test_the_meta_of_a_harbor_run_and_of_an_encounter():
    sc = load_scenario(resolve_scenario('s1_n3'))
    meta = scenario_meta(sc, 'eaw', 2, seed=7)
    assert (meta['scenario'], meta['method'], meta['trial'], meta['seed']) == ('s1_n3', 'eaw',
                                                                               2, 7)
    assert meta['origin'] is None and meta['leader_id'] == sc.leader_id
    assert [u['id'] for u in meta['usvs']] == list(sc.usv_ids)
    assert [t['encounter_type'] for t in meta['targets']] == [None] * len(sc.obstacles)
    meta = scenario_meta(sc, 'aw', None, (58.5, 10.25), ['head-on'] * len(sc.obstacles))
    assert meta['origin'] == {'lat': 58.5, 'lon': 10.25}
    assert meta['targets'][0]['encounter_type'] == 'head-on'


def test_the_meta_names_every_documented_key_with_its_value():
    sc = load_scenario(resolve_scenario('s1_n3'))
    meta = scenario_meta(sc, 'eaw', 0)
    assert meta['dt_s'] == sc.dt_s
    assert meta['usvs'] == [{'id': u.usv_id, 'hull_radius_m': u.hull_radius_m}
                            for u in sc.usvs]
    assert meta['targets'] == [{'id': o.config.obstacle_id, 'hull_radius_m': o.hull_radius_m,
                                'encounter_type': None} for o in sc.obstacles]


def test_names_keep_capitals_and_the_json_is_strict_and_takes_numpy_numbers(tmp_path):
    assert trace_name('S1_N3', 'EAW') == 'S1_N3-EAW'
    assert trace_name('Traffic Situation 07', 'aw', 3) == 'Traffic_Situation_07-aw-3'
    a = _arrays()
    _, json_path = write_trace(str(tmp_path), 'n', a, (1, 2), (3,),
                               {'seed': np.int64(7), 'rate': np.float32(0.5)})
    text = open(json_path, encoding='utf-8').read()
    doc = json.loads(text)
    assert doc['seed'] == 7 and doc['rate'] == 0.5
    assert text.startswith('{\n "') and '\n "ticks": 3' in text  # indent 1, as documented
    with pytest.raises(ValueError):  # NaN is not JSON: refused, not written as NaN
        write_trace(str(tmp_path), 'bad', a, (1, 2), (3,), {'x': math.nan})
    with pytest.raises(TypeError, match='not JSON'):
        write_trace(str(tmp_path), 'bad2', a, (1, 2), (3,), {'x': object()})


def test_an_empty_run_and_an_empty_file(tmp_path):
    a = _arrays(0)
    csv_path, json_path = write_trace(str(tmp_path), 'empty', a, (1, 2), (3,), {})
    assert open(csv_path).read().splitlines() == [','.join(FIELDS)]
    assert json.load(open(json_path))['ticks'] == 0
    back = read_trace(csv_path)
    assert back['times_s'].shape == (0,) and back['usv']['ids'] == []
    empty = tmp_path / 'nothing.csv'
    empty.write_text('')
    with pytest.raises(ValueError, match="nothing.csv: not a trace \\(header ''\\)"):
        read_trace(str(empty))
    bad = tmp_path / 'other.csv'
    bad.write_text('a,b\n')
    with pytest.raises(ValueError, match="header 'a,b'"):
        read_trace(str(bad))


def test_the_csv_has_one_line_end_per_row_and_reads_back_as_floats(tmp_path):
    a = _arrays(2)
    csv_path, _ = write_trace(str(tmp_path), 'u', a, (1, 2), (3,), {})
    raw = open(csv_path, 'rb').read()
    assert raw.count(b'\r\n') == 1 + 2 * 3 and b'\r\r' not in raw  # csv's own line ends
    back = read_trace(csv_path)
    assert back['usv']['positions'].dtype == np.float64
    assert np.array_equal(back['usv']['positions'], a['positions'])


def test_batch_traces_are_the_runs_and_leave_the_rows_unchanged(tmp_path):
    args = ['--scenario', 's1_n3', '--methods', 'aw', '--trials', '2', '--jobs', '1',
            '--no-figures']
    assert batch_main(args + ['--out', str(tmp_path / 'plain')]) == 0
    assert batch_main(args + ['--out', str(tmp_path / 'traced'), '--traces']) == 0
    assert (tmp_path / 'plain' / 'runs.json').read_bytes() == \
        (tmp_path / 'traced' / 'runs.json').read_bytes()
    folder = tmp_path / 'traced' / 'traces'
    assert sorted(os.listdir(folder)) == ['s1_n3-aw-0.csv', 's1_n3-aw-0.json',
                                          's1_n3-aw-1.csv', 's1_n3-aw-1.json']
    sc = load_scenario(resolve_scenario('s1_n3'))
    ref = run(sc, 'aw', 1).trace.arrays()
    back = read_trace(str(folder / 's1_n3-aw-1.csv'))
    assert np.array_equal(back['usv']['positions'], ref['positions'])
    assert np.array_equal(back['usv']['headings'], ref['yaws'])
    assert np.array_equal(back['target']['positions'], ref['obstacles'])
    assert np.array_equal(back['target']['speeds'], ref['obstacle_speeds'])
    doc = json.load(open(folder / 's1_n3-aw-1.json'))
    assert (doc['trial'], doc['method'], doc['guard']) == (1, 'aw', False)
    assert json.load(open(tmp_path / 'traced' / 'batch.json'))['traces'] is True


def test_resume_writes_the_traces_of_the_runs_it_runs(tmp_path):
    out = tmp_path / 'b'
    assert batch_main(['--scenario', 's1_n3', '--methods', 'aw', '--trials', '2', '--jobs', '1',
                       '--no-figures', '--traces', '--out', str(out)]) == 0
    full = (out / 'traces' / 's1_n3-aw-1.csv').read_bytes()
    # As if killed after the first run: its row and trace kept, the second's lost.
    lines = (out / 'rows.jsonl').read_text().splitlines(keepends=True)
    (out / 'rows.jsonl').write_text(lines[0])
    for ext in ('csv', 'json'):
        os.remove(out / 'traces' / f's1_n3-aw-1.{ext}')
    assert batch_main(['--resume', str(out), '--jobs', '1', '--no-figures']) == 0
    assert (out / 'traces' / 's1_n3-aw-1.csv').read_bytes() == full
