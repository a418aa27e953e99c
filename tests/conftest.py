"""
Shared fixtures of the system tests: real processes, real DDS, real files.

``scripts/test.sh`` runs these after ``colcon build``, in a shell that sourced
``scripts/env.sh``; every test that starts nodes takes a ROS domain of its own (held by a
lock file, as ``scripts/domain.sh`` does) with localhost-only discovery.
"""

import fcntl
import json
import os
import pathlib
import random
import shutil
import socket
import subprocess
import time

import numpy as np
import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

LOADED_S = 1.5
"""
Scheduling delay a loaded 2-core machine may add to one wall-time bound of a node [s]: a timer
fired late, a message delivered late, the test's own spin. Bounds are the parameters they bound
plus this; chosen so: CI here has seen 0.55 s over a bound of 0.3 s for delays.
"""


def _need_workspace():
    if shutil.which('sim_node') is None:
        pytest.exit('the workspace is not on PATH: run the system tests through '
                    'scripts/test.sh (or source scripts/env.sh first)', returncode=2)


# The demos of the system tests make no figures (3.5 s of CPU each, looked at by no test but
# the session's fresh demo, which makes them as a user's run does: conftest.fresh_demo).
os.environ.setdefault('USV_FIGURES', '0')


def acquire_domain():
    """Return (environment with a free ROS domain of its own, lock handle to close after)."""
    _need_workspace()
    start = random.randrange(100)
    for k in range(100):
        domain = (start + k) % 100 + 1
        handle = open(f'/tmp/usv-ros-domain-{domain}.lock', 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        # The DDS transport is the environment's: scripts/env.sh (required, _need_workspace)
        # sets the loopback-only one of scripts/transport.sh unless the user chose another.
        return dict(os.environ, ROS_DOMAIN_ID=str(domain)), handle
    pytest.fail('no free ROS domain id')


@pytest.fixture
def ros_env():
    """Return an environment with a ROS domain of this test's own, held until it ends."""
    env, handle = acquire_domain()
    yield env
    handle.close()


def short_scenario(tmp_path, base='s1_n3', **changes):
    """Write a copy of a shipped scenario with some top-level keys changed; return its path."""
    from usv_sim.sim.scenario import resolve_scenario

    with open(resolve_scenario(base), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc.update(changes)
    doc['map'] = os.path.join(os.path.dirname(__import__('usv_planner.maps').maps.__file__),
                              doc['map'])
    path = tmp_path / f'{base}_test.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return str(path)


def encounter_scenario(tmp_path, duration_s, share=0.75, **changes):
    """
    Write s1_n3 with the obstacle started ``share`` down its lane (0.75: the encounter within
    25 s) and other top-level keys ``changes``; return its path.
    """
    from usv_sim.sim.scenario import resolve_scenario

    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        obstacle = yaml.safe_load(f)['obstacles'][0]
    start = np.array(obstacle['start']) + share * (np.array(obstacle['goal'])
                                                   - np.array(obstacle['start']))
    start = [round(float(x), 1) for x in start]
    obstacle = dict(obstacle, start=start, region=dict(obstacle['region'], center=start))
    return short_scenario(tmp_path, duration_s=duration_s, obstacles=[obstacle], **changes)


def trace_of(bag, ids, pose_topic='/odom'):
    """
    Return each USV's (x, y) per tick and its answer (speed, yaw rate) per tick, the first one
    recorded for each stamp, as the simulator applies it (a tick sent again is answered again;
    a guidance node's own stop, stamped STOP_STAMP_NS, answers no tick). The positions are of
    ``pose_topic`` (``/ground_truth``: the truth, with navigation noise).
    """
    from usv_msgs_py.domain import STOP_STAMP_NS
    from usv_sim.record.bag import read_bag

    pos, cmd = {i: {} for i in ids}, {i: {} for i in ids}
    for m in read_bag(bag):
        if not m.topic.startswith('/usv_'):
            continue
        i = int(m.topic.split('/')[1][4:])
        st = m.msg.header.stamp if hasattr(m.msg, 'header') else None
        stamp = None if st is None else st.sec * 10 ** 9 + st.nanosec
        if m.topic.endswith(pose_topic):
            pos[i].setdefault(stamp, (m.msg.pose.pose.position.x, m.msg.pose.pose.position.y))
        elif m.topic.endswith('/cmd_vel') and stamp != STOP_STAMP_NS:
            cmd[i].setdefault(stamp, (m.msg.twist.linear.x, m.msg.twist.angular.z))
    return ({i: [p[s] for s in sorted(p)] for i, p in pos.items()},
            {i: [c[s] for s in sorted(c)] for i, c in cmd.items()})


def assert_bit_identical(bag, scenario, ids, method='eaw', pose_topic='/odom'):
    """Every pose and every command of the bag equal the in-process run's, exactly."""
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    trace = run(load_scenario(scenario), method).trace.arrays()
    pos, cmd = trace_of(bag, ids, pose_topic)
    ticks = len(trace['times_s']) - 1
    for k, i in enumerate(ids):
        _assert_same_rows(f'usv_{i} poses', np.array(pos[i]), trace['positions'][:, k, :])
        _assert_same_rows(f'usv_{i} commands', np.array(cmd[i][:ticks]),
                          np.stack([trace['cmd_speed'][:ticks, k],
                                    trace['cmd_yaw_rate'][:ticks, k]], axis=1))


def _assert_same_rows(what, bag, run):
    """Assert the bag's rows (one per tick) are the run's, saying where they first differ."""
    # A bag short of the run's last ticks and a run that diverged look alike in numpy's
    # abbreviated print (CI's test_methods_graph failure of bb0aedc): say which it is.
    assert len(bag) == len(run), f'{what}: the bag holds {len(bag)} ticks, the run {len(run)}'
    differ = np.flatnonzero(np.any(bag != run, axis=1)) if len(run) else []
    assert len(differ) == 0, (f'{what}: {len(differ)} ticks differ, the first at tick '
                              f'{differ[0]}: bag {bag[differ[0]]}, run {run[differ[0]]}')


def run_demo(env, tmp_path, scenario='s1_n3', method='eaw', tag='run', timeout=240,
             extra_env=None):
    """Run scripts/demo.sh to completion; return (process, bag folder, log folder)."""
    bag = str(tmp_path / f'bag-{tag}')
    logs = str(tmp_path / f'logs-{tag}')
    e = dict(env, USV_BAG=bag, USV_LOG_DIR=logs, **(extra_env or {}))
    proc = subprocess.run(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, method],
                          env=e, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    return proc, bag, logs


def make_fresh_demo(common):
    """
    Run the session's fresh demo into folder ``common`` unless it is there; return its record.

    Holding a lock, so every process that asks at once gets the one run: the first runs it, the
    others wait and read its record (``fresh_demo.json``: return code, output, bag, logs,
    environment). ``scripts/test.sh`` starts it beside the colcon tests (``python
    tests/conftest.py --fresh-demo DIR``), whose last half-minute leaves a core idle.
    """
    common = pathlib.Path(common)
    record = common / 'fresh_demo.json'
    with open(common / 'fresh_demo.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not record.exists():
            env, handle = acquire_domain()
            try:
                folder = common / 'fresh_demo'
                folder.mkdir(exist_ok=True)
                proc, bag, logs = run_demo(env, folder, 's1_n3', 'eaw',
                                           extra_env={'USV_FIGURES': '1'})
            finally:
                handle.close()  # the run is over: nothing uses its domain any more
            record.write_text(json.dumps({'returncode': proc.returncode, 'stdout': proc.stdout,
                                          'stderr': proc.stderr, 'args': proc.args,
                                          'bag': bag, 'logs': logs, 'env': env}))
    return json.loads(record.read_text())


@pytest.fixture(scope='session')
def fresh_demo(tmp_path_factory, worker_id):
    """
    One full ``scripts/demo.sh s1_n3 eaw`` run of the current code, shared by every test of
    the session that needs a fresh bag: (process, bag folder, log folder, environment).

    Shared across pytest-xdist's workers too (:func:`make_fresh_demo`): with
    ``USV_SHARED_DIR`` set (``scripts/test.sh`` sets it for its two pytest runs) that folder
    is the common one, so the viewer's run and the parallel one use the same bag; else the
    session's.
    """
    common = tmp_path_factory.getbasetemp()
    if os.environ.get('USV_SHARED_DIR'):
        common = pathlib.Path(os.environ['USV_SHARED_DIR'])
    elif worker_id != 'master':
        common = common.parent  # the folder every worker's own basetemp is in
    done = make_fresh_demo(common)
    proc = subprocess.CompletedProcess(done['args'], done['returncode'], done['stdout'],
                                       done['stderr'])
    return proc, done['bag'], done['logs'], done['env']


SAMPLE_BAG = os.path.join(ROOT, 'bags', 'sample', 's1_n3_eaw_125s')
"""The committed sample bag (folder)."""


@pytest.fixture(params=['sample', 'fresh'])
def bag_folder(request):
    """The committed sample bag and a bag the current recorder has just written (folders)."""
    if request.param == 'sample':
        return SAMPLE_BAG
    proc, fresh, _, _ = request.getfixturevalue('fresh_demo')
    assert proc.returncode == 0, proc.stderr[-2000:]
    return fresh


def bag_mcap(bag):
    """Return the .mcap file of a bag folder."""
    return os.path.join(bag, os.path.basename(os.path.normpath(bag)) + '.mcap')


def processes_of(logs):
    """Return the ``pgrep -af`` lines of processes whose command line names ``logs``."""
    out = subprocess.run(['pgrep', '-af', str(logs)], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line.strip()]


def batch_row(scenario, method, trial=0, seed=None, family=False, guard=None):
    """Return the usv-batch row of one run (in-process, the same core objects)."""
    from usv_guidance.metrics import ROW_FIELDS
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    sc = load_scenario(scenario)
    result = run(sc, method, trial, seed, family=family, guard=guard)
    row = {'scenario': sc.name, 'method': method, 'trial': trial, 'seed': result.seed,
           'family': family, 'guard': bool(sc.guard if guard is None else guard)}
    row.update({k: result.metrics[k] for k in ROW_FIELDS})
    return row


def analyze_json(bag, env=None):
    """Return ``usv-analyze --json`` of a bag (one row)."""
    out = subprocess.run(['usv-analyze', bag, '--json'], capture_output=True, text=True,
                         env=env, timeout=120, check=True).stdout
    return json.loads(out)[0]


def record_measurement(name, row):
    """Append one measured figure (a dict) to log/<name>.jsonl in the checkout (for the README)."""
    os.makedirs(os.path.join(ROOT, 'log'), exist_ok=True)
    with open(os.path.join(ROOT, 'log', f'{name}.jsonl'), 'a', encoding='utf-8') as f:
        f.write(json.dumps(row) + '\n')


def record_fault(fault, **values):
    """Append one measured fault figure to log/fault_measurements.jsonl (for the README)."""
    record_measurement('fault_measurements', {'fault': fault, **values})


def free_port():
    """Return a TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def start_live_demo(env, tmp_path, scenario, rtf, port, tag='live'):
    """Start ``USV_LIVE=1 scripts/demo.sh`` (paced); return (process, bag folder, logs)."""
    bag, logs = str(tmp_path / f'bag-{tag}'), str(tmp_path / f'logs-{tag}')
    e = dict(env, USV_LIVE='1', USV_LIVE_PORT=str(port), USV_RTF=str(rtf), USV_BAG=bag,
             USV_LOG_DIR=logs)
    proc = subprocess.Popen(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, 'eaw'],
                            env=e, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    return proc, bag, logs


def wait_for_tick0(logs, proc, timeout_s=120.0):
    """Block until the simulator has started the run (its log says so)."""
    sim_log = os.path.join(logs, 'sim.log')
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        if os.path.isfile(sim_log) and 'run started at tick 0' in open(sim_log).read():
            return
        time.sleep(0.2)
    pytest.fail(f'the run did not start: {proc.poll()}')


LONG_FIRST = ('test_cluster', 'test_links', 'test_faults', 'test_safety', 'test_paper_results',
              'test_node_faults', 'test_encounters')
"""Modules whose tests take longest (measured: pytest --durations), handed out first; the
cluster tests first: one unit of about 250 s of wall time on one worker (ONE_WORKER), the
longest of the stage, which must not start behind other tests."""


ONE_WORKER = ('test_safety', 'test_cluster', 'test_paper_results', 'test_foxglove_decode',
              'test_viewer')
"""Modules whose tests share session fixtures (a batch, a cluster, a decoder): one worker each."""


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """
    Schedule a module of :data:`ONE_WORKER` as one unit, every other test on its own.

    xdist's ``--dist loadgroup`` cannot do it under pytest 9: it marks a group by rewriting
    ``item._nodeid``, which pytest 9 no longer reads (``Node.nodeid`` is ``str(item._id)``),
    so the groups were silently ignored and each worker made the family batch again
    (3 x 250 s in a fresh-clone run).
    """
    from xdist.scheduler import LoadScopeScheduling

    class ModuleUnits(LoadScopeScheduling):
        def _split_scope(self, nodeid):
            path = nodeid.split('::', 1)[0]
            module = os.path.splitext(os.path.basename(path))[0]
            return path if module in ONE_WORKER else nodeid

    return ModuleUnits(config, log)


def pytest_configure(config):
    """Register the markers of the system tests."""
    config.addinivalue_line('markers', 'viewer: a real-viewer run (Chromium, software WebGL); '
                            'scripts/test.sh runs these alone, after the others')


def pytest_collection_modifyitems(config, items):
    """Order the tests longest modules first, so parallel workers do not end on a long tail."""
    def rank(item):
        module = item.module.__name__ if item.module is not None else ''
        return LONG_FIRST.index(module) if module in LONG_FIRST else len(LONG_FIRST)
    items.sort(key=rank)


CPU_LOG = os.environ.get('USV_TEST_CPU')
"""A file to append each test's CPU seconds to (USV_TEST_CPU=path; unset: not measured)."""


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """
    With USV_TEST_CPU set, record a test's CPU time (its own and its waited-for children's).

    With its wall time, its start (epoch seconds) and its xdist worker: the stage's timeline.
    """
    if not CPU_LOG:
        yield
        return
    import resource

    def cpu():
        own = resource.getrusage(resource.RUSAGE_SELF)
        kids = resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime
    (own0, kids0), t0 = cpu(), time.monotonic()
    yield
    (own1, kids1), t1 = cpu(), time.monotonic()
    with open(CPU_LOG, 'a', encoding='utf-8') as f:
        f.write(json.dumps({'test': item.nodeid, 'wall_s': round(t1 - t0, 1),
                            'start': round(time.time() - (t1 - t0), 1),
                            'worker': os.environ.get('PYTEST_XDIST_WORKER', ''),
                            'cpu_s': round(own1 - own0 + kids1 - kids0, 1),
                            'children_s': round(kids1 - kids0, 1)}) + '\n')


if __name__ == '__main__':
    import sys

    if sys.argv[1:2] != ['--fresh-demo'] or len(sys.argv) != 3:
        sys.exit('usage: python tests/conftest.py --fresh-demo DIR')
    sys.exit(make_fresh_demo(sys.argv[2])['returncode'])
