"""
Puts each deliberate bug of the test review (issue 17) into a copy of the cores and runs the
unit tests: every bug must make at least one test fail.

Not part of CI (a minute or two); run ``python benchmarks/review_bugs.py`` in a shell that
sourced scripts/env.sh. Prints one line per bug (caught by which test, or PASSED THE SUITE)
and last ``review_bugs_caught=N/M``. The system-level bugs of the review (the lockstep stamp
check, re-admission, the /tf yaw sign) live in the ROS-free cores now, so the unit tests see
them; the system tests (tests/test_demo.py, tests/test_faults.py) check the same properties
end to end.
"""

import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ('usv_guidance', 'usv_sim', 'usv_msgs_py', 'usv_planner')

# (name, module path under src/<package>/<package>/, text, replacement)
BUGS = (
    ('EAW series reversed: the actual position last', 'usv_guidance/guidance.py',
     'points = np.vstack([m[None, :], predicted])',
     'points = np.vstack([predicted, m[None, :]])'),
    ('Eq. (7) without its 1/2 (U and gradient kept consistent)', 'usv_guidance/potentials.py',
     'u += 0.5 * w * eta_3 * gap * gap\n        k = -w * eta_3 * gap / rho',
     'u += w * eta_3 * gap * gap\n        k = -2.0 * w * eta_3 * gap / rho'),
    ('collision at d < 20 m instead of 10 m', 'usv_guidance/metrics.py',
     "'collided': bool(d_obs < collision_distance_m)",
     "'collided': bool(d_obs < 2.0 * collision_distance_m)"),
    ('closest approach of the first USV only', 'usv_guidance/metrics.py',
     "d_obs = min(u['min_obstacle_distance_m'] for u in per)",
     "d_obs = per[0]['min_obstacle_distance_m']"),
    ('lockstep stamp check removed (any command accepted)', 'usv_sim/sim/lockstep.py',
     'if cmd.stamp_ns == self.stamp_ns and usv_id not in self._commands:',
     'if usv_id not in self._commands:'),
    ('/tf yaw sign flipped', 'usv_sim/record/bag.py',
     '_, _, qz, qw = yaw_to_quaternion(state.yaw)',
     '_, _, qz, qw = yaw_to_quaternion(-state.yaw)'),
    ('a silent node never re-admitted', 'usv_sim/sim/lockstep.py',
     'self.live[usv_id] = True', 'self.live[usv_id] = was_live'),
    ('(1 - w_s) from the smallest w_s,k', 'usv_guidance/guidance.py',
     'w_s = max((t.w_s for t in terms), default=0.0)',
     'w_s = min((t.w_s for t in terms), default=0.0)'),
)
SKIP = ('test_flake8.py', 'test_pep257.py', 'test_core_is_ros_free.py', 'test_planner_node.py')


def copy_tree(work: str) -> None:
    """Copy each package's module folder and unit tests into ``work``."""
    for pkg in PACKAGES:
        shutil.copytree(os.path.join(ROOT, 'src', pkg, pkg), os.path.join(work, 'src', pkg),
                        ignore=shutil.ignore_patterns('__pycache__'))
        os.makedirs(os.path.join(work, 'tests', pkg))
        for name in os.listdir(os.path.join(ROOT, 'src', pkg, 'test')):
            if name.startswith('test_') and name.endswith('.py') and name not in SKIP:
                shutil.copy(os.path.join(ROOT, 'src', pkg, 'test', name),
                            os.path.join(work, 'tests', pkg, name))


def run_tests(work: str) -> subprocess.CompletedProcess:
    """Run the copied unit tests against the copied cores; stop at the first failure."""
    env = dict(os.environ, PYTHONPATH=os.path.join(work, 'src'))
    return subprocess.run(
        [sys.executable, '-m', 'pytest', '-q', '-x', '-p', 'no:cacheprovider',
         '--hypothesis-seed=0', '-o', 'addopts=', 'tests'],
        cwd=work, env=env, capture_output=True, text=True)


def main() -> int:
    """Apply each bug alone, run the tests, report."""
    caught = 0
    with tempfile.TemporaryDirectory() as work:
        copy_tree(work)
        clean = run_tests(work)
        if clean.returncode != 0:
            print(clean.stdout[-2000:])
            sys.exit('review_bugs: the unit tests fail without any bug')
        for name, module, text, bug in BUGS:
            path = os.path.join(work, 'src', module)
            original = open(path, encoding='utf-8').read()
            if original.count(text) != 1:
                sys.exit(f'review_bugs: {module} no longer holds {text!r}: update the bug')
            with open(path, 'w', encoding='utf-8') as f:
                f.write(original.replace(text, bug))
            proc = run_tests(work)
            with open(path, 'w', encoding='utf-8') as f:
                f.write(original)
            failed = [line.split(' ')[1] for line in proc.stdout.splitlines()
                      if line.startswith('FAILED ')]
            if proc.returncode != 0:
                caught += 1
                print(f'caught  {name}: {failed[0] if failed else proc.stdout[-200:]}')
            else:
                print(f'PASSED THE SUITE  {name}')
    print(f'review_bugs_caught={caught}/{len(BUGS)}')
    return 0 if caught == len(BUGS) else 1


if __name__ == '__main__':
    sys.exit(main())
