"""
usv-encounters end to end on DNV's standard set: a head-on, a crossing give-way and an
overtaking situation (trafficgen 0.9.1 files, committed) imported and run with every method
and the safety guard: every method keeps the hulls clear of every target ship, and the
outputs (rows, scorecard, summary, figures) are written. The same three with the rule-aware
mode on and the guard off: every rule kept, no hull within 10 m, no swing over 90 degrees.
The same three with the field's standard methods (sbmpc, vo), no guard: clear, and the
head-on and crossing give-way alterations to starboard. Bad input: one line and exit 2.
"""

import csv
import json
import os
import subprocess

import pytest

from conftest import ROOT

SET = os.path.join(ROOT, 'data', 'encounters', 'dnv_baseline', 'situations')
PICK = ('traffic_situation_01.json', 'traffic_situation_02.json', 'traffic_situation_04.json')


def run_picked(tmp_path, *options):
    """Run usv-encounters on the three picked situations; return (process, output folder)."""
    pytest.importorskip('trafficgen')
    src = tmp_path / 'situations'
    src.mkdir()
    for name in PICK:
        (src / name).write_bytes(open(os.path.join(SET, name), 'rb').read())
    out = tmp_path / 'out'
    proc = subprocess.run(['usv-encounters', 'run', str(src), *options, '--jobs', '2',
                           '--out', str(out)], capture_output=True, text=True, timeout=600)
    return proc, out


def test_head_on_crossing_and_overtaking_with_the_guard_stay_clear(tmp_path):
    proc, out = run_picked(tmp_path, '--guard')
    assert proc.returncode == 0, proc.stderr
    cards = json.load(open(out / 'scorecard.json'))
    assert {c['type'] for c in cards} == {'head-on', 'crossing-give-way',
                                           'overtaking-give-way'}
    assert len(cards) == 3 * 3
    for c in cards:
        assert c['clear'] and c['cpa_m'] >= 10.0, c
        assert c['guard'] is True
    rows = list(csv.DictReader(open(out / 'runs.csv')))
    assert len(rows) == 9 and all(r['collided'] == 'False' for r in rows)
    assert all(float(r['distance_lost_m']) > -5.0 for r in rows)
    summary = (out / 'summary.md').read_text()
    assert '| head-on | eaw | 1 | 0 |' in summary
    for name in PICK:
        png = out / 'figures' / name.replace('.json', '.png')
        assert png.stat().st_size > 20_000
    # The imported scenarios are ordinary scenarios: usv-batch runs them to the same rows.
    yaml_02 = out / 'scenarios' / 'traffic_situation_02.yaml'
    b = tmp_path / 'batch'
    subprocess.run(['usv-batch', '--scenario', str(yaml_02), '--methods', 'eaw', '--guard',
                    '--no-figures', '--out', str(b)], check=True, capture_output=True)
    batch = json.load(open(b / 'runs.json'))[0]
    ours = [r for r in json.load(open(out / 'runs.json'))
            if r['scenario'] == 'traffic_situation_02' and r['method'] == 'eaw'][0]
    assert {k: batch[k] for k in batch} == {k: ours[k] for k in batch}


def test_with_the_rule_aware_mode_every_rule_is_kept_without_the_guard(tmp_path):
    proc, out = run_picked(tmp_path, '--colregs', '--no-figures')
    assert proc.returncode == 0, proc.stderr
    cards = json.load(open(out / 'scorecard.json'))
    assert len(cards) == 3 * 3
    for c in cards:
        assert c['colregs'] is True and c['guard'] is False
        # Rules 8, 13-16: readable, early, to starboard (head-on, crossing), astern of the
        # crossing target, clear; and the leader back on its route afterwards.
        assert c['gave_way'] and c['cpa_m'] >= 10.0 and c['returned_s'] is not None, c
        assert c['max_swing_deg'] <= 90.0, c
    assert 'rule-aware mode on' in (out / 'summary.md').read_text()


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    pytest.importorskip('trafficgen')
    f = tmp_path / 'scenario.json'
    f.write_text('{"name": "not a situation"}')
    proc = subprocess.run(['usv-encounters', 'run', str(f), '--out', str(tmp_path / 'o')],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count('\n') == 1 and str(f) in proc.stderr and 'ownShip' in proc.stderr
    assert not (tmp_path / 'o').exists()


def test_the_fields_methods_on_the_three_end_to_end(tmp_path):
    """SB-MPC and the COLREGs velocity obstacle, no guard: run, scored, clear, to starboard."""
    proc, out = run_picked(tmp_path, '--methods', 'sbmpc,vo', '--no-figures')
    assert proc.returncode == 0, proc.stderr
    cards = json.load(open(out / 'scorecard.json'))
    assert sorted({c['method'] for c in cards}) == ['sbmpc', 'vo'] and len(cards) == 3 * 2
    for c in cards:
        assert c['clear'] and c['cpa_m'] >= 10.0, c
        if c['type'] in ('head-on', 'crossing-give-way'):
            assert c['onset_s'] is not None and c['alteration_deg'] < 0.0, c  # to starboard
    assert '| head-on | sbmpc | 1 | 0 |' in (out / 'summary.md').read_text()
