#!/usr/bin/env python3
"""
Benchmark: the full robustness set with ``usv-batch --jobs 2``.

S1 and S2, n = 3 and n = 6, three methods, 20 trials: 240 runs, timed as one command (start-up,
planning and figures included). Not a test: it measures and prints.
Last line: ``batch_240_runs_s=<seconds>``.
"""

import os
import subprocess
import sys
import tempfile
import time


def main() -> None:
    out = tempfile.mkdtemp(prefix='bench-batch-')
    cmd = ['usv-batch', '--scenario', 's1_n3', '--scenario', 's2_n3', '--scenario', 's1_n6',
           '--scenario', 's2_n6', '--methods', 'unweighted,aw,eaw', '--trials', '20',
           '--jobs', '2', '--out', out]
    print(' '.join(cmd), file=sys.stderr)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    print(f'240 runs in {wall:.1f} s wall ({os.cpu_count()} cores); goal <= 60 s; '
          f'summary: {out}/summary.md')
    print(f'batch_240_runs_s={wall:.1f}')


if __name__ == '__main__':
    main()
