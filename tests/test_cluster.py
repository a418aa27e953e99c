"""
usv-batch on a real Dask cluster across hosts: a scheduler, two workers and the client each in
a network namespace of its own on a test bridge. The rows are bit-identical to a local run;
a worker killed at any moment (during the payload's broadcast, during a task, between tasks)
costs only its tasks; a client killed mid-batch is resumed with ``--resume`` and gives the same
rows. The moments are made, not hoped for: the worker to be killed runs with the preload
``tests/dask_stall.py``, which holds it at the moment and says so in a file, and the test kills
its host then. Skipped, saying why, where namespaces cannot be made.
"""

import json
import os
import subprocess
import sys
import time

import pytest

from hosts import Hosts, netns_available, sh

# pytest-xdist: this module runs on one worker (tests/conftest.py ONE_WORKER), and its fixtures
# are of session scope: made once for the module's tests.

PORT = 8786
DURATION_S = 120.0
"""Each run's length [s of sim]: past the first detection of the obstacle (about 92 s in S1), so
the methods' rows differ; what is tested is where the rows are made, not how a run ends (the
whole runs, to the goal at about 250 s, made the module's seven batches cost 3-4 CPU minutes)."""
RUNS = 12
"""2 scenarios x 3 methods x 2 trials: 12 tasks of one run (usv_sim.lab.cluster.runs.chunks)."""


@pytest.fixture(scope='session')
def batch_args(tmp_path_factory):
    """usv-batch's arguments: S1 with 3 and 6 USVs, cut at DURATION_S, every method, 2 trials."""
    from conftest import short_scenario

    folder = tmp_path_factory.mktemp('scenarios')
    return ['--scenario', short_scenario(folder, 's1_n3', duration_s=DURATION_S),
            '--scenario', short_scenario(folder, 's1_n6', duration_s=DURATION_S),
            '--methods', 'unweighted,aw,eaw', '--trials', '2', '--seed', '321', '--no-figures']


def _rows(out):
    try:
        with open(os.path.join(out, 'rows.jsonl'), 'rb') as f:
            return f.read().count(b'\n')
    except FileNotFoundError:
        return 0


def _wait_rows(out, n, proc, timeout_s=120.0):
    t0 = time.monotonic()
    while _rows(out) < n:
        assert proc.poll() is None, f'the batch ended before {n} rows'
        assert time.monotonic() - t0 < timeout_s, f'fewer than {n} rows after {timeout_s} s'
        time.sleep(0.05)


class Cluster:
    """A scheduler on host ``sched`` and one worker on each host ``w<k>``."""

    def __init__(self, hosts, env, logs, args):
        self.hosts, self.env, self.logs, self.args = hosts, env, logs, args
        self.address = f'tcp://{hosts.addr["sched"]}:{PORT}'
        self.procs = {}

    def start(self, name, stall=None, mark=None):
        """Start host ``name``'s scheduler or worker (held at moment ``stall``, marking ``mark``)."""
        env = self.env
        if name == 'sched':
            cmd = ['dask', 'scheduler', '--host', self.hosts.addr['sched'], '--port',
                   str(PORT), '--no-dashboard']
        else:
            cmd = ['dask', 'worker', self.address, '--nworkers', '1', '--nthreads', '1',
                   '--host', self.hosts.addr[name], '--no-dashboard', '--name', name]
            if stall:
                cmd += ['--preload', os.path.join(os.path.dirname(__file__), 'dask_stall.py')]
                env = dict(env, USV_DASK_STALL=stall, USV_DASK_STALL_MARK=str(mark))
        self.procs[name] = self.hosts.run(name, cmd, env, str(self.logs / f'{name}.log'))

    def kill(self, name):
        """Kill every process of a host at once (the worker and its nanny): a lost machine."""
        for pid in sh('ip', 'netns', 'pids', self.hosts.ns[name], check=False).stdout.split():
            subprocess.run(['kill', '-9', pid], capture_output=True)
        self.procs[name].wait(timeout=10)

    def batch(self, out, *extra):
        cmd = ['usv-batch', *self.args, '--out', str(out), '--scheduler', self.address, *extra]
        return self.hosts.run('client', cmd, self.env, str(out) + '.log')

    def wait_workers(self, n, timeout_s=60.0):
        code = ('import sys; from distributed import Client; c = Client(sys.argv[1], timeout=20); '
                f'c.wait_for_workers({n}, timeout={timeout_s}); c.close()')
        proc = self.hosts.run('client', [sys.executable, '-c', code, self.address], self.env,
                              str(self.logs / 'wait.log'))
        assert proc.wait(timeout=timeout_s + 30) == 0, (self.logs / 'wait.log').read_text()


@pytest.fixture(scope='session')
def cluster(tmp_path_factory, batch_args):
    why = netns_available()
    if why:
        pytest.skip(f'network namespaces cannot be made here: {why}')
    from conftest import acquire_domain
    env, handle = acquire_domain()
    logs = tmp_path_factory.mktemp('cluster')
    with Hosts(['sched', 'w1', 'w2', 'client'],
               f'10.212.{int(env["ROS_DOMAIN_ID"])}') as hosts:
        c = Cluster(hosts, env, logs, batch_args)
        for name in ('sched', 'w1', 'w2'):
            c.start(name)
            if name == 'sched':
                time.sleep(1.0)
        c.wait_workers(2)
        yield c
    handle.close()


@pytest.fixture(scope='session')
def local_rows(tmp_path_factory, batch_args):
    out = tmp_path_factory.mktemp('local')
    subprocess.run(['usv-batch', *batch_args, '--jobs', '2', '--out', str(out)], check=True,
                   capture_output=True)
    rows = json.loads((out / 'runs.json').read_text())
    assert len(rows) == RUNS and len({r['min_obstacle_distance_m'] for r in rows}) > 2
    return (out / 'runs.json').read_bytes(), (out / 'runs.csv').read_bytes()


def _same(out, local_rows):
    assert (out / 'runs.json').read_bytes() == local_rows[0]
    assert (out / 'runs.csv').read_bytes() == local_rows[1]


def test_cluster_rows_are_the_local_rows_bit_for_bit(cluster, local_rows, tmp_path):
    out = tmp_path / 'dask'
    proc = cluster.batch(out)
    assert proc.wait(timeout=300) == 0, open(str(out) + '.log').read()
    assert '(2 worker(s))' in open(str(out) + '.log').read()
    _same(out, local_rows)


@pytest.mark.parametrize('moment', ['broadcast', 'task', 'between'])
def test_a_worker_lost_at_any_moment_costs_only_its_tasks(cluster, local_rows, tmp_path, moment):
    """Worker w1 is held at ``moment`` (tests/dask_stall.py) and its host killed there."""
    out, mark = tmp_path / 'dask', tmp_path / 'stalled'
    cluster.kill('w1')
    cluster.start('w1', stall=moment, mark=mark)
    cluster.wait_workers(2)
    proc = cluster.batch(out)
    try:
        t0 = time.monotonic()
        while not mark.exists():
            assert proc.poll() is None, open(str(out) + '.log').read()
            assert time.monotonic() - t0 < 120, f'w1 never reached the moment {moment}'
            time.sleep(0.02)
        cluster.kill('w1')
        done_at_kill = _rows(out)
        assert proc.wait(timeout=300) == 0, open(str(out) + '.log').read()
    finally:
        cluster.start('w1')
    assert done_at_kill < RUNS
    _same(out, local_rows)
    if moment == 'broadcast':  # the kill broke the broadcast, and it was made again
        assert 'broadcasting again' in open(str(out) + '.log').read()
    cluster.wait_workers(2)


def test_a_killed_client_is_resumed_to_the_same_rows(cluster, local_rows, tmp_path):
    out = tmp_path / 'dask'
    proc = cluster.batch(out)
    _wait_rows(out, 4, proc)
    proc.kill()
    proc.wait(timeout=10)
    kept = _rows(out)
    assert 4 <= kept < RUNS
    assert not (out / 'runs.json').exists()
    log = tmp_path / 'resume.log'
    resume = cluster.hosts.run('client', ['usv-batch', '--resume', str(out), '--scheduler',
                                          cluster.address], cluster.env, str(log))
    assert resume.wait(timeout=300) == 0, log.read_text()
    assert 'rows already written' in log.read_text()
    _same(out, local_rows)
    assert _rows(out) == RUNS
