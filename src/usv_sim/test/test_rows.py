"""runs.csv, runs.json and summary.md from run rows, by hand."""

import csv
import json
import math

from usv_guidance.metrics import ROW_FIELDS
from usv_sim.record.rows import json_value, KEY_FIELDS, summary_markdown, write_rows


def _row(method, trial, effort, **kw):
    row = dict.fromkeys(ROW_FIELDS, 1.0)
    row.update(scenario='s1_n3', method=method, trial=trial, seed=7, family=None, guard=False,
               collided=False, reached_goal=True, max_heading_change_rad=effort)
    row.update(kw)
    return row


def test_json_value_turns_only_non_finite_floats_to_null():
    assert json_value(math.nan) is None and json_value(math.inf) is None
    assert json_value(-math.inf) is None
    assert json_value(2.5) == 2.5 and json_value(3) == 3 and json_value('x') == 'x'
    assert json_value(None) is None and json_value(True) is True


def test_runs_csv_and_json_hold_the_key_fields_then_every_metric(tmp_path):
    rows = [_row('aw', 0, 1.0, time_to_goal_s=math.nan, extra='not written'),
            _row('eaw', 1, 0.5)]
    write_rows(str(tmp_path), rows)
    with open(tmp_path / 'runs.csv', encoding='utf-8') as f:
        table = list(csv.reader(f))
    assert table[0] == list(KEY_FIELDS) + list(ROW_FIELDS)
    assert len(table) == 3 and table[1][:3] == ['s1_n3', 'aw', '0']
    written = json.load(open(tmp_path / 'runs.json', encoding='utf-8'))
    assert list(written[0]) == list(KEY_FIELDS) + list(ROW_FIELDS)
    assert written[0]['time_to_goal_s'] is None and written[1]['time_to_goal_s'] == 1.0
    assert written[1]['max_heading_change_rad'] == 0.5 and 'extra' not in written[0]


def test_a_row_of_an_older_journal_without_a_metric_is_written_as_missing(tmp_path):
    old = {k: v for k, v in _row('aw', 0, 1.0).items() if k != 'max_goal_distance_m'}
    write_rows(str(tmp_path), [old])
    assert json.load(open(tmp_path / 'runs.json'))[0]['max_goal_distance_m'] is None
    with open(tmp_path / 'runs.csv', encoding='utf-8') as f:
        row = list(csv.DictReader(f))[0]
    assert row['max_goal_distance_m'] == 'nan' and row['method'] == 'aw'


def test_the_summary_counts_and_pairs_the_effort_reduction_by_trial():
    rows = [_row('unweighted', 0, 2.0), _row('unweighted', 1, 4.0),
            _row('eaw', 1, 1.0, collided=True), _row('eaw', 0, 1.0, reached_goal=False),
            _row('aw', 0, 2.0, scenario='s2_n3')]
    text = summary_markdown(rows)
    lines = text.splitlines()
    assert lines[0] == '# usv-batch summary' and lines[1] == ''
    assert lines.index('## s1_n3') < lines.index('## s2_n3')
    assert lines[lines.index('## s1_n3') + 1] == ''
    metrics = [f for f in ROW_FIELDS if f not in ('collided', 'reached_goal')]
    header = next(x for x in lines if x.startswith('| method |'))
    assert header == ('| method | trials | collisions | at goal | ' + ' | '.join(metrics)
                      + ' | effort reduction vs unweighted [%] |')
    assert lines[lines.index(header) + 1] == '|---' * (len(metrics) + 5) + '|'
    eaw = next(x for x in lines if x.startswith('| eaw |'))
    assert eaw.startswith('| eaw | 2 | 1 | 1 | ')
    assert len(eaw.split(' | ')) == len(metrics) + 5  # a cell per metric, then the reduction
    # Per trial against the unweighted run of the same trial: 50 % and 75 %.
    assert eaw.endswith(' | 62.5 [50.0, 75.0] |')
    assert '1.00 [1.00, 1.00]' in eaw
    unweighted = next(x for x in lines if x.startswith('| unweighted |'))
    assert unweighted.startswith('| unweighted | 2 | 0 | 2 | ') and unweighted.endswith(' | - |')
    assert '3.00 [2.00, 4.00]' in unweighted  # the effort: mean [min, max]
    # S2 has no unweighted run: no reduction.
    aw = next(x for x in lines if x.startswith('| aw |'))
    assert aw.endswith(' | - |') and text.endswith(' | - |\n')  # each section ends blank


def test_the_summary_of_an_older_journal_s_row_leaves_the_metric_it_lacks_blank():
    old = {k: v for k, v in _row('aw', 0, 1.0).items() if k != 'max_goal_distance_m'}
    row = next(x for x in summary_markdown([old]).splitlines() if x.startswith('| aw |'))
    # Four cells before the metrics; collided and reached_goal, before it, are no columns.
    assert row.split(' | ')[4 + ROW_FIELDS.index('max_goal_distance_m') - 2] == 'nan [nan, nan]'
