"""
The mutation harness runs: ``benchmarks/mutation.sh`` on one small core module, end to end.

A clean run of the unit tests that fails in the harness's work folder (a test reading the
repository from a path the work folder does not have, a flaky test) leaves every mutant "not
checked", and the harness then reports nothing useful: that happened once unnoticed. This test
runs the harness on ``usv_msgs_py/geometry.py`` with the unit tests that reach it, and asserts
that every mutant was checked, the module is in the table, and the last line is the figure.
"""

import os
import re
import subprocess

from conftest import ROOT


def test_the_mutation_harness_checks_every_mutant_of_a_small_module(tmp_path):
    tests = 'tests/usv_msgs_py/test_convert.py tests/usv_msgs_py/test_geometry.py'
    env = dict(os.environ, MUTATION_DIR=str(tmp_path / 'mutation'), MUTATION_TESTS=tests)
    proc = subprocess.run(['bash', os.path.join(ROOT, 'benchmarks', 'mutation.sh'),
                           'usv_msgs_py/geometry'], env=env, capture_output=True, text=True,
                          timeout=900, cwd=ROOT)
    assert proc.returncode == 0, (proc.stdout[-3000:], proc.stderr[-3000:])
    lines = proc.stdout.strip().splitlines()
    row = next(line for line in lines if line.startswith('usv_msgs_py.geometry '))
    mutants, killed = (int(v) for v in row.split()[1:3])
    assert mutants >= 10 and killed >= 1, row
    assert "'not checked'" not in proc.stdout, proc.stdout
    assert re.fullmatch(r'mutation_killed_pct=\d+\.\d', lines[-1]), lines[-1]


def test_every_module_is_in_one_group_with_test_paths_that_exist():
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        'mutation_report', os.path.join(ROOT, 'benchmarks', 'mutation_report.py'))
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    every = report.modules()
    grouped = report.groups()
    assert sorted(p for paths, _ in grouped for p in paths) == sorted(every)
    for paths, tests in grouped:
        for path in paths:  # src/<package>/... in the work folder is src/<package>/<package>/
            package = path.split('/')[1]
            assert os.path.isfile(os.path.join(ROOT, 'src', package, path[4:])), path
        for test in tests:  # tests/<package>/X in the work folder is src/<package>/test/X
            _, package, rest = test.split('/', 2)
            assert os.path.exists(os.path.join(ROOT, 'src', package, 'test', rest)), test
    # A module without test paths is checked by its own package's tests; the vessels' by theirs.
    assert (['src/usv_msgs_py/geometry.py'], ['tests/usv_msgs_py/']) in grouped
    vessels = next(tests for paths, tests in grouped if 'src/usv_sim/sim/vessels/hull.py' in paths)
    assert vessels == ['tests/usv_sim/test_vessels.py']
    # MUTATION_TESTS (the TEST arguments) make one group of every chosen module.
    assert report.groups('weights,jps', ['tests/a.py']) == [
        (['src/usv_guidance/weights.py', 'src/usv_planner/jps.py'], ['tests/a.py'])]
