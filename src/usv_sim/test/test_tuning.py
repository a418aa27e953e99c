"""usv-tune: the spec is checked, the search is reproducible and resumes, its file is used."""

import csv
import os

import pytest
from usv_sim.lab.batch import main as batch_main
from usv_sim.lab.tuning import scoring
from usv_sim.lab.tuning.cli import main
from usv_sim.lab.tuning.spec import load_spec, SpecError
from usv_sim.sim.scenario import load_params_file, load_scenario, resolve_scenario
import yaml

TINY = """\
parameters:
  eta_2: {low: 0.02, high: 0.1, log: true}
  z_points: {low: 3, high: 7}
train: {scenarios: [s1_n3], methods: [eaw], nominal: true, trials: 1, family_trials: 0,
        seed: 1000}
evaluate: {trials: 1, family_trials: 1, seed: 5000, family_seed: 6000}
"""


@pytest.fixture
def space(tmp_path):
    """
    Write TINY on S1 cut at 120 s (past the encounter).

    What these tests ask of a study, being reproducible, resumable and the same on Dask, does
    not need the runs to the goal.
    """
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc.update(duration_s=120.0, map=load_scenario('s1_n3').map_yaml)
    short = tmp_path / 's1_n3_120s.yaml'
    short.write_text(yaml.safe_dump(doc))
    f = tmp_path / 'tiny.yaml'
    f.write_text(TINY.replace('[s1_n3]', f'[{short}]')
                 + 'constraints: {all_at_goal: false}\n')  # none reaches it in 120 s
    return f


def _tune(space, out, *extra):
    return main([str(space), '--candidates', '3', '--seed', '4', '--jobs', '2', '--out',
                 str(out), *extra])


def _trials(out):
    with open(out / 'trials.csv') as f:
        return list(csv.reader(f))


def test_spec_errors_name_the_file_and_the_key(tmp_path):
    cases = [
        (TINY.replace('eta_2:', 'eta_9:'), "'parameters.eta_9'", 'unknown parameter'),
        (TINY.replace('low: 0.02, high: 0.1', 'low: 0.1, high: 0.1'), "'parameters.eta_2'",
         'empty range'),
        (TINY.replace('z_points: {low: 3, high: 7}', 'command_law: {low: 0, high: 1}'),
         "'parameters.command_law'", 'choices'),
        (TINY.replace('z_points: {low: 3, high: 7}', 'vo.speed_shares: {low: 0, high: 1}'),
         "'parameters.vo.speed_shares'", 'list parameter'),
        (TINY.replace('z_points: {low: 3, high: 7}', 'vo.speed_shares: {choices: [[0, 1]]}'),
         "'parameters.vo.speed_shares'", 'cannot be searched'),
        (TINY.replace('z_points: {low: 3, high: 7}', 'sbmpc.period: {low: 1, high: 9}'),
         "'parameters.sbmpc.period'", "did you mean 'sbmpc.period_s'"),
        (TINY.replace('z_points: {low: 3, high: 7}', 'z_points: {low: 3.5, high: 7}'),
         "'parameters.z_points.low'", 'integer'),
        (TINY.replace('seed: 5000', 'seed: 1000'), "'evaluate'", 'disjoint'),
        (TINY.replace('evaluate: {', 'evaluate: {nominal: true, '), "'evaluate.nominal'",
         'nominal'),
        (TINY + 'objectives: [speed]\n', "'objectives'", 'worst_cross_track_m'),
        (TINY.replace('[s1_n3]', '[nowhere]'), "'train.scenarios'", 'nowhere'),
    ]
    for k, (text, key, what) in enumerate(cases):
        f = tmp_path / f'bad{k}.yaml'
        f.write_text(text)
        with pytest.raises(SpecError) as exc:
            load_spec(str(f))
        assert str(f) in str(exc.value) and key in str(exc.value) and what in str(exc.value)


def test_training_and_evaluation_runs_are_disjoint(space):
    spec = load_spec(str(space))
    train = {(m, t, s, fam) for _, m, t, s, fam in spec.train.runs()}
    test = {(m, t, s, fam) for _, m, t, s, fam in spec.evaluate.runs()}
    assert train == {('eaw', 0, 1000, False), ('eaw', 1, 1000, False)}
    assert test == {('eaw', 1, 5000, False), ('eaw', 1, 6000, True)}
    assert not set(spec.train.draws()) & set(spec.evaluate.draws())


def test_scoring_front_and_choice():
    pts = [[1.0, 5.0], [2.0, 2.0], [3.0, 3.0], [5.0, 1.0]]
    assert scoring.pareto_front(pts) == [0, 1, 3]
    assert scoring.choose([pts[i] for i in (0, 1, 3)], [2.0, 2.0]) == 1
    assert scoring.feasible([0.0, -1.0]) and not scoring.feasible([0.0, 0.5])


def test_reproducible_from_its_seed_and_the_file_is_accepted(space, tmp_path, capsys):
    a, b = tmp_path / 'a', tmp_path / 'b'
    assert _tune(space, a) == 0
    assert _tune(space, b) == 0
    assert _trials(a) == _trials(b)
    rows = _trials(a)[1:]
    assert len(rows) == 3 and rows[0][1] == 'True'  # the defaults come first
    assert (a / 'tune.png').stat().st_size > 20_000
    summary = (a / 'summary.txt').read_text()
    assert 'chosen' in summary and 'evaluation' in summary and 'defaults' in summary
    params = load_params_file(str(a / 'params.yaml'))
    assert set(params) == {'eta_2', 'z_points'} and isinstance(params['z_points'], int)
    assert (a / 'eval' / 'chosen' / 'runs.csv').exists()
    capsys.readouterr()
    assert batch_main(['--scenario', 's1_n3', '--methods', 'eaw', '--params',
                       str(a / 'params.yaml'), '--no-figures', '--out', str(tmp_path / 'c')]
                      ) == 0


def test_resumes_an_interrupted_study_as_if_never_stopped(space, tmp_path):
    import optuna
    from usv_sim.lab.tuning import study as st

    full, cut = tmp_path / 'full', tmp_path / 'cut'
    assert _tune(space, full) == 0
    # A study stopped after two candidates, while a third was running (the process killed).
    assert main([str(space), '--candidates', '2', '--seed', '4', '--jobs', '2', '--out',
                 str(cut)]) == 0
    spec = load_spec(str(space))
    storage = st.open_storage(f'sqlite:///{cut / "study.db"}')
    study = st.open_study(storage, 'tiny', spec, 4)
    st.ask(study, spec, 4, 10)
    assert len(study.get_trials(states=(optuna.trial.TrialState.RUNNING,))) == 1
    assert _tune(space, cut) == 0
    kept = _trials(cut)
    assert [r[1:] for r in kept] == [r[1:] for r in _trials(full)]  # numbers differ by one
    assert load_params_file(str(cut / 'params.yaml')) == load_params_file(
        str(full / 'params.yaml'))


def test_bad_storage_or_other_spec_is_exit_2_and_writes_nothing(
        space, tmp_path, capsys, monkeypatch):
    from usv_sim.lab.cluster import executors

    # Nothing listens on port 1: the client waits out its timeout (10 s for a user), 1 s here.
    monkeypatch.setattr(executors, 'CONNECT_TIMEOUT_S', 1.0)
    out = tmp_path / 'never'
    assert _tune(space, out, '--storage', 'nosuchdb://x/y') == 2
    err = capsys.readouterr().err
    assert err.startswith("usv-tune: error: storage 'nosuchdb://x/y' does not open")
    assert err.count('\n') == 1 and not out.exists()
    assert _tune(space, out, '--storage', f'sqlite:///{tmp_path}/no/such/dir/s.db') == 2
    assert not out.exists()
    assert _tune(space, out, '--scheduler', 'tcp://127.0.0.1:1') == 2
    assert 'cannot reach the Dask scheduler' in capsys.readouterr().err
    assert not out.exists()
    # A study made from one spec is not continued with another.
    ok = tmp_path / 'ok'
    assert main([str(space), '--candidates', '1', '--seed', '4', '--jobs', '1', '--out',
                 str(ok)]) == 0
    space.write_text(TINY.replace('high: 7', 'high: 8'))
    capsys.readouterr()
    assert main([str(space), '--candidates', '1', '--seed', '4', '--out', str(ok)]) == 2
    assert 'another search space' in capsys.readouterr().err
    assert os.path.exists(ok / 'params.yaml')


def test_on_a_dask_cluster_the_search_is_the_local_one(space, tmp_path):
    distributed = pytest.importorskip('distributed')
    local, remote = tmp_path / 'local', tmp_path / 'dask'
    args = ['--candidates', '2', '--seed', '9']
    assert main([str(space), *args, '--jobs', '1', '--out', str(local)]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=':0') as cluster:
        assert main([str(space), *args, '--scheduler', cluster.scheduler_address, '--out',
                     str(remote)]) == 0
    assert _trials(local) == _trials(remote)
    assert (local / 'eval' / 'chosen' / 'runs.csv').read_bytes() == (
        remote / 'eval' / 'chosen' / 'runs.csv').read_bytes()


def test_the_methods_tunables_can_be_searched_and_start_from_their_defaults(tmp_path):
    f = tmp_path / 'methods.yaml'
    f.write_text(TINY.replace('z_points: {low: 3, high: 7}', 'sbmpc.period_s: {low: 1, high: 9}')
                 .replace('eta_2: {low: 0.02, high: 0.1, log: true}',
                          'vo.margin_m: {low: 20, high: 60}'))
    spec = load_spec(str(f))
    assert spec.defaults() == {'vo.margin_m': 40.0, 'sbmpc.period_s': 5.0}
