"""The Optuna study: RDB storage, and seeded ask/tell that resumes as if never stopped."""

from typing import Any, Dict, List, Optional
import warnings

from usv_sim.lab.tuning.spec import TuneSpec

BASELINE = 'baseline'
"""User attribute of the enqueued candidate that holds the defaults (the scale of the choice)."""
ERROR = 'error'
"""User attribute of a candidate that could not be run (a failed, finished candidate)."""


class StudyError(ValueError):
    """A storage that does not open or a study that does not fit the spec; one line."""


def _optuna():
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def open_storage(url: str) -> Any:
    """
    Open an Optuna RDB storage (any SQLAlchemy URL; ``sqlite:///FILE`` by default).

    :raises StudyError: the URL does not open (bad URL, missing driver, unreachable server,
        unwritable file), in one line.
    """
    optuna = _optuna()
    try:
        return optuna.storages.RDBStorage(url)
    except Exception as exc:  # noqa: B902 - SQLAlchemy, driver and OS errors alike
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise StudyError(f'storage {url!r} does not open: {first}') from None


def open_study(storage: Any, name: str, spec: TuneSpec, seed: int) -> Any:
    """
    Load the study ``name`` from ``storage``, or create it (minimizing every objective).

    :raises StudyError: the study exists but was made from another spec or seed (its trials
        would not belong to this search).
    """
    optuna = _optuna()
    try:
        study = optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        study = optuna.create_study(storage=storage, study_name=name,
                                    directions=['minimize'] * len(spec.objectives))
        study.set_user_attr('spec_digest', spec.digest)
        study.set_user_attr('seed', seed)
        study.set_user_attr('objectives', list(spec.objectives))
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')  # experimental since 3.2; names the dashboard's axes
            study.set_metric_names(list(spec.objectives))
        return study
    attrs = study.user_attrs
    if attrs.get('spec_digest') != spec.digest:
        raise StudyError(f"study '{name}' was made from another search space or trial set "
                         f"(digest {attrs.get('spec_digest')} != {spec.digest}): name a new "
                         'one with --study')
    if attrs.get('seed') != seed:
        raise StudyError(f"study '{name}' was made with --seed {attrs.get('seed')}, not "
                         f'{seed}: name a new one with --study')
    return study


def distributions(spec: TuneSpec) -> Dict[str, Any]:
    """Return Optuna's distribution of every searched parameter."""
    optuna = _optuna()
    d = optuna.distributions
    out = {}
    for dim in spec.dimensions:
        if dim.kind == 'choice':
            out[dim.name] = d.CategoricalDistribution(list(dim.choices))
        elif dim.kind == 'int':
            out[dim.name] = d.IntDistribution(int(dim.low), int(dim.high), log=dim.log)
        else:
            out[dim.name] = d.FloatDistribution(dim.low, dim.high, log=dim.log)
    return out


def recover(study: Any) -> int:
    """
    Mark candidates left running by a stopped ``usv-tune`` (Ctrl-C, a crash) as failed.

    They did not finish, so they do not count: the search asks again with the same sampler
    seed and history, hence the same candidate. One ``usv-tune`` per study at a time.
    """
    optuna = _optuna()
    n = 0
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        n += 1
    return n


def finished(study: Any) -> List[Any]:
    """Return the candidates that count: complete ones and ones that could not be run."""
    optuna = _optuna()
    states = optuna.trial.TrialState
    return [t for t in study.get_trials(deepcopy=False)
            if t.state == states.COMPLETE
            or (t.state == states.FAIL and ERROR in t.user_attrs)]


def ask(study: Any, spec: TuneSpec, seed: int, startup: int) -> Any:
    """
    Return the next candidate of the search.

    Reproducible, and the same after a resume: the sampler (TPE, with the constraints set on
    each candidate by :func:`tell`; its
    multi-objective form for several objectives) is made afresh for each candidate with seed
    ``seed + k``, k the number of finished candidates, so candidate k depends only on the
    seed and the k candidates before it. The first candidate is the defaults when they lie in
    the space (a known point, and the baseline of the choice).
    """
    optuna = _optuna()
    done = finished(study)
    study.sampler = optuna.samplers.TPESampler(seed=seed + len(done), n_startup_trials=startup)
    defaults = spec.defaults()
    waiting = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.WAITING,))
    if (defaults is not None and not waiting
            and not any(t.user_attrs.get(BASELINE) for t in done)):
        study.enqueue_trial(defaults, user_attrs={BASELINE: True})
    return study.ask(distributions(spec))


def tell(study: Any, trial: Any, values: List[float], constraints: List[float],
         attrs: Optional[Dict[str, Any]] = None) -> None:
    """Record a finished candidate: its objectives, constraints and figures."""
    trial.set_user_attr('constraints', [float(c) for c in constraints])
    for k, c in enumerate(constraints):  # what the TPE sampler reads
        trial.set_constraint(f'c{k}', float(c))
    for k, v in (attrs or {}).items():
        trial.set_user_attr(k, v)
    study.tell(trial, [float(v) for v in values])


def tell_error(study: Any, trial: Any, message: str) -> None:
    """Record a candidate that could not be run (it counts as finished, infeasible)."""
    optuna = _optuna()
    trial.set_user_attr(ERROR, message)
    study.tell(trial, state=optuna.trial.TrialState.FAIL)
