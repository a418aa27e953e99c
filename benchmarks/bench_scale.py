#!/usr/bin/env python3
"""
Benchmark: the 240-run set (S1, S2 x n = 3, 6 x three methods x 20 trials, figures included)
with ``usv-batch --jobs 2`` and on a local Dask cluster of two single-threaded workers
(``dask scheduler`` and two ``dask worker`` processes started here, before the clock starts).
Checks that both give the same rows, prints runs/s per worker (to size a cluster) and, last,
``dask_overhead_ratio=<cluster wall time / local wall time>``. Not a test: it measures.
"""

import os
import socket
import subprocess
import sys
import tempfile
import time

SET = ['--scenario', 's1_n3', '--scenario', 's2_n3', '--scenario', 's1_n6', '--scenario',
       's2_n6', '--methods', 'unweighted,aw,eaw', '--trials', '20']
RUNS = 240


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _timed(cmd) -> float:
    print(' '.join(cmd), file=sys.stderr)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0


def main() -> None:
    base = tempfile.mkdtemp(prefix='bench-scale-')
    local = _timed(['usv-batch', *SET, '--jobs', '2', '--out', f'{base}/local'])
    port = _free_port()
    address = f'tcp://127.0.0.1:{port}'
    logs = open(f'{base}/cluster.log', 'w')
    procs = [subprocess.Popen(['dask', 'scheduler', '--host', '127.0.0.1', '--port', str(port),
                               '--no-dashboard'], stdout=logs, stderr=subprocess.STDOUT)]
    try:
        time.sleep(1.0)
        procs += [subprocess.Popen(['dask', 'worker', address, '--nworkers', '1', '--nthreads',
                                    '1', '--no-dashboard'], stdout=logs, stderr=subprocess.STDOUT)
                  for _ in range(2)]
        subprocess.run([sys.executable, '-c', 'import sys; from distributed import Client; '
                        'c = Client(sys.argv[1], timeout=30); c.wait_for_workers(2, timeout=60)',
                        address], check=True)
        dask = _timed(['usv-batch', *SET, '--scheduler', address, '--out', f'{base}/dask'])
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
    same = all(open(f'{base}/local/{f}', 'rb').read() == open(f'{base}/dask/{f}', 'rb').read()
               for f in ('runs.json', 'runs.csv'))
    print(f'{RUNS} runs: local --jobs 2 {local:.1f} s, Dask 2 workers {dask:.1f} s '
          f'({os.cpu_count()} cores); rows identical: {same}; outputs in {base}')
    print(f'runs_per_s_per_worker local={RUNS / local / 2:.2f} dask={RUNS / dask / 2:.2f}')
    print(f'dask_overhead_ratio={dask / local:.3f}')


if __name__ == '__main__':
    main()
