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
