"""usv-batch past one pool: chunks, the row journal, --resume, --params, a Dask cluster."""

import json
import math
import os
import shutil

import pytest
from usv_sim.lab.batch import main
from usv_sim.lab.cluster import executors
from usv_sim.lab.cluster.executors import ClusterError, code_fingerprint, DaskExecutor
from usv_sim.lab.cluster.journal import Journal, read_rows
from usv_sim.lab.cluster.runs import chunks, RunSpec
from usv_sim.sim.scenario import (apply_params, load_params_file, load_scenario, ScenarioError,
                                  write_params_file)

ARGS = ['--scenario', 's1_n3', '--methods', 'aw,eaw', '--trials', '3', '--seed', '11',
        '--no-figures']


def _run(out, *extra):
    return main(ARGS + ['--out', str(out), *extra])


def test_chunks_cover_every_spec_in_order_within_the_size_rule():
    specs = [RunSpec(0, 'aw', t) for t in range(37)]
    for workers in (1, 2, 5, 64):
        cs = chunks(specs, workers)
        flat = [i for c in cs for i, _ in c]
        assert flat == list(range(37))
        assert max(len(c) for c in cs) <= 4
        assert len(cs) >= min(37, 8 * workers) or max(len(c) for c in cs) == 4
    assert chunks([], 2) == []


def test_journal_reads_back_rows_bit_for_bit_and_drops_a_torn_line(tmp_path):
    j = Journal(str(tmp_path))
    j.start({'x': 1})
    rows = [{'scenario': 's', 'method': 'aw', 'trial': t, 'v': 0.1 + t / 3.0, 'inf': math.inf,
             'ok': True} for t in range(3)]
    for r in rows:
        j.append(r)
    j.close()
    with open(tmp_path / 'rows.jsonl', 'a') as f:
        f.write('{"scenario": "s", "method": "aw", "tri')  # the kill came mid-line
    got = read_rows(str(tmp_path))
    assert got == rows and all(math.isinf(r['inf']) for r in got)
    j = Journal(str(tmp_path))
    assert list(j.resume().values()) == rows
    j.close()
    assert (tmp_path / 'rows.jsonl').read_text().count('\n') == 3
    assert Journal(str(tmp_path)).read_manifest()['x'] == 1


def test_resume_gives_the_uninterrupted_batch(tmp_path, capsys):
    full, part = tmp_path / 'full', tmp_path / 'part'
    assert _run(full) == 0
    assert len(read_rows(str(full))) == 6
    # An interrupted batch: its manifest, the first two rows, a third cut short.
    part.mkdir()
    shutil.copy(full / 'batch.json', part / 'batch.json')
    lines = (full / 'rows.jsonl').read_text().splitlines(keepends=True)
    (part / 'rows.jsonl').write_text(''.join(lines[:2]) + lines[2][:25])
    assert main(['--resume', str(part), '--jobs', '2', '--no-figures']) == 0
    assert 'resuming' in capsys.readouterr().err
    assert (part / 'runs.json').read_bytes() == (full / 'runs.json').read_bytes()
    assert (part / 'runs.csv').read_bytes() == (full / 'runs.csv').read_bytes()
    assert len(read_rows(str(part))) == 6


def test_resume_refuses_new_arguments_and_changed_inputs(tmp_path, capsys):
    scen = tmp_path / 'sc.yaml'
    shutil.copy(load_scenario('s1_n3').source, scen)
    text = scen.read_text()
    scen.write_text(text)
    out = tmp_path / 'b'
    assert main(['--scenario', str(scen), '--methods', 'aw', '--no-figures', '--out',
                 str(out)]) == 0
    capsys.readouterr()
    assert main(['--resume', str(out), '--trials', '2']) == 2
    assert 'drop --trials' in capsys.readouterr().err
    scen.write_text(text.replace('duration_s: 500.0', 'duration_s: 400.0'))
    assert main(['--resume', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'changed since the batch started' in err and err.count('\n') == 1
    assert main(['--resume', str(tmp_path / 'nothing')]) == 2
    assert 'batch.json: no such file' in capsys.readouterr().err


def test_params_file_round_trip_and_errors(tmp_path):
    f = tmp_path / 'p.yaml'
    write_params_file(str(f), {'eta_2': 0.03, 'z_points': 6, 'guard.radius_m': 25.0},
                      'a comment\nsecond line')
    assert f.read_text().startswith('# a comment\n# second line\n/**:\n  ros__parameters:')
    values = load_params_file(str(f))
    assert values == {'eta_2': 0.03, 'z_points': 6, 'guard.radius_m': 25.0}
    sc = apply_params(load_scenario('s1_n3'), values)
    assert sc.guidance.eta_2 == 0.03 and sc.guidance.z_points == 6
    assert sc.guard_params.radius_m == 25.0
    # The world keeps what the scenario gave it.
    assert sc.obstacles == load_scenario('s1_n3').obstacles
    for body, key in (('/**:\n  ros__parameters:\n    eta_9: 1.0\n', "'eta_9'"),
                      ('/**:\n  ros__parameters:\n    z_points: 2.5\n', "'z_points'"),
                      ('/**:\n  ros__parameters:\n    eta_2: -1.0\n', "'eta_2'"),
                      ('/**:\n  ros__parameters:\n    guard.radius_m: -3.0\n',
                       "'guard.radius_m'"),
                      ('eta_2: 1.0\n', "'/**'")):
        f.write_text(body)
        with pytest.raises(ScenarioError) as exc:
            load_params_file(str(f))
        assert str(f) in str(exc.value) and key in str(exc.value)


def test_batch_params_change_the_runs_like_the_scenario_key(tmp_path):
    p = tmp_path / 'p.yaml'
    write_params_file(str(p), {'eta_2': 0.02, 'los_lookahead_m': 80.0})
    scen = tmp_path / 'sc.yaml'
    text = open(load_scenario('s1_n3').source).read()
    scen.write_text(text + f'params: {p.name}\n')
    args = ['--methods', 'eaw', '--no-figures', '--json']
    a, b, c = tmp_path / 'a', tmp_path / 'b', tmp_path / 'c'
    assert main(['--scenario', 's1_n3', '--out', str(a)] + args) == 0
    assert main(['--scenario', 's1_n3', '--params', str(p), '--out', str(b)] + args) == 0
    assert main(['--scenario', str(scen), '--out', str(c)] + args) == 0
    ra, rb, rc = (json.load(open(d / 'runs.json')) for d in (a, b, c))
    assert ra != rb and rb == rc
    assert json.load(open(b / 'batch.json'))['params'] == str(p)


def test_bad_scheduler_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, monkeypatch):
    # Nothing listens on port 1: the client waits out its timeout (10 s for a user), 1 s here.
    monkeypatch.setattr(executors, 'CONNECT_TIMEOUT_S', 1.0)
    out = tmp_path / 'never'
    for address in ('nonsense', 'tcp://127.0.0.1:1'):
        assert _run(out, '--scheduler', address) == 2
        err = capsys.readouterr().err
        assert err.startswith('usv-batch: error: ') and err.count('\n') == 1
        assert address in err
    assert not out.exists()
    with pytest.raises(ClusterError):
        DaskExecutor('tcp://127.0.0.1:1', timeout_s=1.0)


def test_a_local_dask_cluster_gives_the_local_rows_bit_for_bit(tmp_path):
    distributed = pytest.importorskip('distributed')
    local, remote = tmp_path / 'local', tmp_path / 'dask'
    assert _run(local, '--jobs', '1') == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=':0') as cluster:
        assert _run(remote, '--scheduler', cluster.scheduler_address) == 0
        with distributed.Client(cluster) as client:
            prints = client.run(code_fingerprint)
    assert set(prints.values()) == {code_fingerprint()} and len(prints) == 2
    assert (remote / 'runs.json').read_bytes() == (local / 'runs.json').read_bytes()
    assert (remote / 'runs.csv').read_bytes() == (local / 'runs.csv').read_bytes()
    assert os.path.getsize(remote / 'rows.jsonl') > 0


def test_a_payload_lost_with_its_last_worker_is_broadcast_again(capsys):
    """
    Dask's active memory manager keeps one replica of a broadcast nothing waits on.

    Losing the worker that holds it makes the scheduler forget the payload and cancel every
    chunk that needs it ("lost dependencies"; in CI, "already forgotten" mid-batch): the
    executor broadcasts it again and sends the chunks again, and the rows are the local ones.
    """
    distributed = pytest.importorskip('distributed')
    import time

    from usv_sim.lab.cluster.runs import execute, make_payload

    payloads = [make_payload(load_scenario('s1_n3'))]
    specs = [RunSpec(0, 'aw', t, 5) for t in range(2)]
    local = [execute(payloads[0], s)[0] for s in specs]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=':0') as cluster:
        ex = DaskExecutor(cluster.scheduler_address)
        try:
            remote = ex._payloads(payloads)
            ex.client.amm.run_once()  # what the scheduler does every 2 s
            who = ex.client.who_has(remote)[remote[0].key]
            assert len(who) == 1, who
            with pytest.raises(Exception):  # noqa: B017 - the worker dies mid-answer
                ex.client.run(os._exit, 1, workers=list(who))
            t0 = time.monotonic()
            while remote[0].status == 'finished':
                assert time.monotonic() - t0 < 60, 'the scheduler never forgot the payload'
                time.sleep(0.05)
            rows = sorted(ex.run(payloads, specs), key=lambda r: r[0])
        finally:
            ex.close()
    assert [r[1] for r in rows] == local
    assert 'lost dependencies' in capsys.readouterr().err


def test_usv_params_passes_the_parameter_file_to_every_node(tmp_path):
    from usv_sim.sim.node_params import node_parameters

    p = tmp_path / 'p.yaml'
    write_params_file(str(p), {'eta_3': 0.09, 'fov_radius_m': 160.0, 'guard.radius_m': 22.0})
    sc = apply_params(load_scenario('s1_n3'), load_params_file(str(p)))
    files = node_parameters(sc, 'eaw', 0, None, params_file=str(p))
    assert files['sim']['/sim_node']['ros__parameters']['params_file'] == str(p)
    g = files['guidance_1']['/usv_1/guidance_node']['ros__parameters']
    assert g['eta_3'] == 0.09 and g['fov_radius_m'] == 160.0 and g['guard.radius_m'] == 22.0
