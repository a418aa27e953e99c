"""usv-batch: same arguments, same numbers; outputs and errors as documented."""

import json
import subprocess
import sys

from usv_sim.lab.batch import main, run_batch
from usv_sim.sim.scenario import resolve_scenario


def test_same_seed_gives_the_same_rows(tmp_path):
    # Cut at 130 s of its 250 (past the obstacle's first detection at about 92 s): the rows'
    # equality does not need the runs to the goal, and the ten of them were 21 s of colcon test.
    import yaml
    from usv_sim.sim.scenario import load_scenario

    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc.update(map=load_scenario('s1_n3').map_yaml, duration_s=130.0)
    path = tmp_path / 's1_n3_130s.yaml'
    path.write_text(yaml.safe_dump(doc))
    a, _ = run_batch([path], ['eaw', 'aw'], 2, 5, 2, False)
    b, _ = run_batch([path], ['eaw', 'aw'], 2, 5, 1, False)

    def text(rows):  # equal to the bit, NaN included (no run reaches the goal by 130 s)
        return json.dumps(rows, sort_keys=True)

    assert text(a) == text(b)
    assert [(r['method'], r['trial']) for r in a] == [('eaw', 0), ('eaw', 1), ('aw', 0),
                                                      ('aw', 1)]
    c, _ = run_batch([path], ['eaw'], 2, 6, 1, False)
    # The nominal trial does not depend on the seed (only its recorded seed differs).
    assert text({**c[0], 'seed': 5}) == text(a[0]) and text(c[1]) != text(a[1])


def test_outputs(tmp_path, capsys):
    assert main(['--scenario', 's1_n3', '--methods', 'aw', '--out', str(tmp_path),
                 '--json']) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]['scenario'] == 's1_n3' and rows[0]['reached_goal'] is True
    # The team arrived with its leader: no USV farther from the goal than the spacing allows.
    assert 0.0 < rows[0]['max_goal_distance_m'] < 40.0 + 2 * 50.0
    # The paper's team keeps off the harbor's land (measured: 97.8 m at the closest).
    assert rows[0]['aground_s'] == 0.0 and 50.0 < rows[0]['min_land_clearance_m'] < 500.0
    assert (tmp_path / 'runs.csv').exists() and (tmp_path / 'summary.md').exists()
    assert json.load(open(tmp_path / 'runs.json')) == rows
    figures = sorted(p.name for p in (tmp_path / 's1_n3').iterdir())
    assert figures == sorted(['w_s.png', 'cross_track.png', 'inter_usv_force.png',
                              'obstacle_force.png', 'orientation.png',
                              'obstacle_distance.png', 'timelapse.png'])
    assert all((tmp_path / 's1_n3' / f).stat().st_size > 10_000 for f in figures)


def test_the_summary_of_rows_from_before_a_field_existed_leaves_it_blank():
    from usv_guidance.metrics import ROW_FIELDS
    from usv_sim.record.rows import summary_markdown

    row = dict.fromkeys(ROW_FIELDS, 1.0)
    row.update(scenario='s1_n3', method='aw', trial=0, collided=False, reached_goal=True)
    old = {k: v for k, v in row.items() if k != 'max_goal_distance_m'}
    text = summary_markdown([row, old])
    assert '1.00 [1.00, 1.00]' in text and 'max_goal_distance_m' in text
    assert 'nan [nan, nan]' in summary_markdown([old])


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    for args in (['--scenario', 'nope'], ['--scenario', 's1_n3', '--methods', 'best'],
                 ['--scenario', 's1_n3', '--trials', '0']):
        proc = subprocess.run([sys.executable, '-m', 'usv_sim.lab.batch', '--out', str(tmp_path)]
                              + args, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def test_the_rule_aware_mode_keeps_clear_of_the_paper_s_erratic_obstacle_without_the_guard():
    # Issue 25: the nominal obstacle turns onto the starboard alteration the rules ask for;
    # the mode met it too late (0.6-5.4 m in three of the four scenarios) before the
    # close-quarters-by-time and last-resort changes of 2026-12-24.
    names = ['s1_n3', 's2_n3', 's1_n6', 's2_n6']
    rows, _ = run_batch([resolve_scenario(n) for n in names], ['unweighted', 'aw', 'eaw'], 1,
                        None, 2, False, guard=False, colregs=True)
    assert len(rows) == 12
    for r in rows:
        assert r['guard'] is False and not r['collided'] and r['reached_goal'], r
        assert r['min_obstacle_distance_m'] >= 15.0, (r['scenario'], r['method'])
