#!/usr/bin/env python3
"""
Benchmark: DNV's 55 baseline situations through ``usv-encounters``, without and with the mode.

The set (data/encounters/dnv_baseline/situations, 140 target ships) through ``usv-encounters
run`` with the three methods on ``--jobs 2``: import, 165 runs, the scorecard, the summary and
55 figures, timed as one command; then the same with the
rule-aware mode (``--colregs``, issue 25), in the same run on the same machine, for its cost.
Not a test: it measures. Lines: ``encounters_55_s=<seconds>`` (goal <= 120 s on this 2-core
machine), ``encounters_55_colregs_s=<seconds>``, and last
``encounters_55_colregs_ratio=<with the mode / without>``. ``--no-mode``: the first only.
Other arguments go to both commands.
"""

import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def timed(extra: list) -> tuple:
    """Run usv-encounters on the set with ``extra``; return (wall seconds, output folder)."""
    out = tempfile.mkdtemp(prefix='bench-encounters-')
    cmd = ['usv-encounters', 'run', os.path.join(ROOT, 'data/encounters/dnv_baseline/situations'),
           '--methods', 'unweighted,aw,eaw', '--jobs', '2', '--out', out] + extra
    print(' '.join(cmd), file=sys.stderr)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0, out


def main() -> None:
    args = [a for a in sys.argv[1:] if a != '--no-mode']
    wall, out = timed(args)
    print(f'55 situations x 3 methods in {wall:.1f} s wall ({os.cpu_count()} cores); goal <= '
          f'120 s; summary: {out}/summary.md')
    print(f'encounters_55_s={wall:.1f}')
    if '--no-mode' in sys.argv[1:]:
        return
    mode, out = timed(args + ['--colregs'])
    print(f'the same with the rule-aware mode (--colregs) in {mode:.1f} s wall; summary: '
          f'{out}/summary.md')
    print(f'encounters_55_colregs_s={mode:.1f}')
    print(f'encounters_55_colregs_ratio={mode / wall:.2f}')


if __name__ == '__main__':
    main()
