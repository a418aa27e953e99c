"""
Helper of ``benchmarks/mutation.sh``: groups the modules, writes mutmut's configuration, reports.

``groups [FILTER [TEST ...]]`` prints one line per group of the core modules of
``benchmarks/mutation.cfg`` (only those whose path contains FILTER, or one of FILTER's
comma-separated parts, if not empty) that share their unit test files: the modules, comma-
separated, a tab, and the test paths. A module's tests are the paths after it in mutation.cfg,
or its own package's unit tests (``tests/<package>/``); the TEST files, if given, replace them
all (one group). Each group runs in a work folder of its own, so a module's mutants run only
its own tests: a guidance mutant that survives pays the guidance tests, not the simulator's
batches as well (in one run of every test, a surviving guidance mutant cost 67 s of tests).
``config MODULES TEST ...`` prints the ``[mutmut]`` section of setup.cfg for the comma-separated
MODULES, their mutants checked by the TEST paths.
``report EQUIVALENT DIR ...`` reads ``mutmut results --all true`` in each group's work folder
DIR and prints the killed share per module, the survivors' diffs into ``survivors.txt``, and
last the line ``mutation_killed_pct=..``. Mutants mutmut has not checked yet (a run stopped with
Ctrl-C, to be resumed with ``MUTATION_RESUME=1``) are counted apart, not as survivors: such a
run's last line is ``mutation_partial_killed_pct=.. checked=N of=M`` (the share over the N
checked), and the exit status 3. Mutants listed in EQUIVALENT (one name per line, then
`` # reason``) are left out of the share and reported as equivalent; a listed name that no
longer survives is reported as stale.
"""

import collections
import json
import os
import subprocess
import sys
from typing import Sequence

HERE = os.path.dirname(os.path.abspath(__file__))
KILLED = {'killed', 'timeout', 'segfault', 'caught by type check'}


def entries(filter_text: str = '') -> list:
    """
    Return [(module path, test paths)] of mutation.cfg, in its order.

    A line is the module's path (``src/<package>/<module>.py``), then the test paths in the
    work folder that check it, if any; without them, its package's ``tests/<package>/``.
    """
    found = []
    with open(os.path.join(HERE, 'mutation.cfg'), encoding='utf-8') as f:
        for line in f:
            words = line.split('#')[0].split()
            if words:
                default = ('tests/' + words[0].split('/')[1] + '/',)
                found.append((words[0], tuple(words[1:]) or default))
    wanted = [f for f in filter_text.split(',') if f] or ['']
    return [(p, t) for p, t in found if any(f in p for f in wanted)]


def modules(filter_text: str = '') -> list:
    """Return the module paths (``src/<package>/<module>.py``) of mutation.cfg."""
    return [p for p, _ in entries(filter_text)]


def groups(filter_text: str = '', tests: Sequence[str] = ()) -> list:
    """Return [(modules, test paths)]: the chosen modules grouped by their tests (or ``tests``)."""
    chosen = entries(filter_text)
    if not chosen:
        sys.exit(f'mutation.sh: no module of benchmarks/mutation.cfg matches {filter_text!r}')
    grouped = {}
    for path, own in chosen:
        grouped.setdefault(tuple(tests) or own, []).append(path)
    return [(paths, list(key)) for key, paths in grouped.items()]


def config(chosen: Sequence[str], tests: Sequence[str]) -> str:
    """Return the setup.cfg text for mutmut: the modules ``chosen``, checked by ``tests``."""
    lines = ['[mutmut]', 'source_paths=src', 'only_mutate=']
    lines += [f'    {p}' for p in chosen]
    # A mutant that loops forever (the A* loop) is killed after 3 x its tests' clean time
    # plus 10 s, not mutmut's default 15 x: that default made the planner take an hour.
    lines += ['timeout_multiplier=3.0', 'timeout_constant=10.0']
    lines += ['pytest_add_cli_args_test_selection='] + [f'    {t}' for t in tests]
    lines += ['pytest_add_cli_args=', '    -p', '    no:cacheprovider', '    -q']
    return '\n'.join(lines) + '\n'


def results() -> dict:
    """Return {mutant name: status} from ``mutmut results --all true`` (this folder's run)."""
    out = subprocess.run(['mutmut', 'results', '--all', 'true'], capture_output=True,
                         text=True, check=True).stdout
    status = {}
    for line in out.splitlines():
        name, sep, state = line.strip().rpartition(': ')
        if sep and '__mutmut_' in name:
            status[name] = state.strip()
    return status


def diff_of(name: str) -> str:
    """
    Return a mutant's diff.

    In this process (mutmut's own function, about 1 ms), or by ``mutmut show`` where that
    function is not there (about a second a mutant: 10 minutes for a full run's survivors).
    """
    try:
        from mutmut.mutation.diff_apply import get_diff_for_mutant
        return get_diff_for_mutant(name) + '\n'
    except Exception:  # another mutmut version: its command line
        return subprocess.run(['mutmut', 'show', name], capture_output=True, text=True).stdout


def equivalent(path: str) -> dict:
    """Return {mutant name: reason} of the equivalent-mutant list."""
    found = {}
    if os.path.exists(path):
        with open(path, encoding='utf-8') as f:
            for line in f:
                name, _, reason = line.partition('#')
                if name.strip():
                    found[name.strip()] = reason.strip()
    return found


def states(equivalent_path: str) -> None:
    """
    Print {mutant name: [status, diff]} of this folder's run as JSON (diff of survivors only).

    Run in each group's folder by ``report``, in a process of its own: mutmut reads its
    configuration and mutants from the current folder.
    """
    same = equivalent(equivalent_path)
    found = {}
    for name, state in results().items():
        survived = state != 'not checked' and state not in KILLED and name not in same
        found[name] = [state, diff_of(name) if survived else '']
    json.dump(found, sys.stdout)


def report(equivalent_path: str, folders: Sequence[str]) -> None:
    """Print the killed share per module and overall over the folders' runs; survivors.txt."""
    status, diffs = {}, {}
    for folder in folders:
        out = subprocess.run([sys.executable, os.path.abspath(__file__), 'states',
                              os.path.abspath(equivalent_path)], capture_output=True,
                             text=True, check=True, cwd=folder).stdout
        for name, (state, diff) in json.loads(out).items():
            status[name], diffs[name] = state, diff
    if not status:
        sys.exit('mutation.sh: mutmut produced no results (see its output above)')
    unchecked = sum(s == 'not checked' for s in status.values())
    if unchecked == len(status):
        sys.exit(f'mutation.sh: all {unchecked} mutants are "not checked": mutmut never ran '
                 'them (its clean run of the tests failed? see mutmut.txt in the work folder)')
    same = equivalent(equivalent_path)
    per_module = collections.defaultdict(collections.Counter)
    survivors = []
    for name, state in sorted(status.items()):
        module = name.rsplit('.', 1)[0]
        if state == 'not checked':
            per_module[module]['unchecked'] += 1
        elif state in KILLED:
            per_module[module]['killed'] += 1
        elif name in same:
            per_module[module]['equivalent'] += 1
        else:
            per_module[module]['survived'] += 1
            survivors.append((name, state))
    with open('survivors.txt', 'w', encoding='utf-8') as f:
        for name, state in survivors:
            f.write(f'## {name}: {state}\n{diffs[name]}\n')
    stale = sorted(n for n in same if status.get(n) in KILLED)
    print(f'{"module":40s} {"mutants":>8s} {"killed":>7s} {"equiv":>6s} {"surv":>5s} '
          f'{"killed %":>9s}' + (f' {"unchecked":>9s}' if unchecked else ''))
    total = killed = 0
    for module in sorted(per_module):
        c = per_module[module]
        counted = c['killed'] + c['survived']
        total += counted
        killed += c['killed']
        pct = 100.0 * c['killed'] / counted if counted else 100.0
        print(f'{module:40s} {counted + c["equivalent"] + c["unchecked"]:8d} '
              f'{c["killed"]:7d} {c["equivalent"]:6d} {c["survived"]:5d} {pct:9.1f}'
              + (f' {c["unchecked"]:9d}' if unchecked else ''))
    by_state = collections.Counter(s for _, s in survivors)
    print(f'survivors by state: {dict(by_state)}; diffs in {os.path.abspath("survivors.txt")}')
    if stale:
        print(f'listed as equivalent but killed now (remove from the list): {stale}')
    pct = 100.0 * killed / total if total else 100.0
    if unchecked:
        print(f'{unchecked} of {len(status)} mutants not checked yet: the run was stopped; '
              'MUTATION_RESUME=1 bash benchmarks/mutation.sh (same arguments) continues it')
        print(f'mutation_partial_killed_pct={pct:.1f} checked={len(status) - unchecked} '
              f'of={len(status)}')
        sys.exit(3)
    print(f'mutation_killed_pct={pct:.1f}')


if __name__ == '__main__':
    if len(sys.argv) >= 2 and sys.argv[1] == 'groups':
        for paths, tests in groups(sys.argv[2] if len(sys.argv) > 2 else '', sys.argv[3:]):
            print(','.join(paths) + '\t' + ' '.join(tests))
    elif len(sys.argv) >= 4 and sys.argv[1] == 'config':
        print(config(sys.argv[2].split(','), sys.argv[3:]), end='')
    elif len(sys.argv) == 3 and sys.argv[1] == 'states':
        states(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == 'report':
        report(sys.argv[2], sys.argv[3:])
    else:
        sys.exit(__doc__)
