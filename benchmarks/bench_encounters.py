#!/usr/bin/env python3
"""
Benchmark: DNV's 55 baseline situations (data/encounters/dnv_baseline/situations, 140 target
ships) through ``usv-encounters run`` with the three methods on ``--jobs 2``: import, 165 runs,
the scorecard, the summary and 55 figures, timed as one command. Not a test: it measures.
Last line: ``encounters_55_s=<seconds>`` (goal <= 120 s on this 2-core machine).
"""

import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> None:
    out = tempfile.mkdtemp(prefix='bench-encounters-')
    cmd = ['usv-encounters', 'run', os.path.join(ROOT, 'data/encounters/dnv_baseline/situations'),
           '--methods', 'unweighted,aw,eaw', '--jobs', '2', '--out', out] + sys.argv[1:]
    print(' '.join(cmd), file=sys.stderr)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    print(f'55 situations x 3 methods in {wall:.1f} s wall ({os.cpu_count()} cores); goal <= '
          f'120 s; summary: {out}/summary.md')
    print(f'encounters_55_s={wall:.1f}')


if __name__ == '__main__':
    main()
