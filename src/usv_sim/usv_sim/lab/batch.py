"""
``usv-batch``: many scenarios x methods x seeded trials, on local processes or a Dask cluster.

    usv-batch --scenario NAME_OR_FILE [--scenario ...] [--methods unweighted,aw,eaw]
              (a trafficgen situation .json is imported as usv-encounters does, into
              DIR/scenarios)
              [--trials N] [--seed S] [--params FILE] [--family] [--guard] [--colregs]
              [--jobs J | --scheduler ADDRESS] [--out DIR] [--json] [--no-figures]
              [--traces]
    usv-batch --resume DIR [--jobs J | --scheduler ADDRESS] [--json] [--no-figures]
              [--traces]

Trial 0 is the nominal scenario; trials 1..N-1 draw each obstacle's start from its region lambda
with ``numpy.random.default_rng(S + trial)`` and run it straight to its goal G (Section 4.3);
with ``--family`` they draw a member of each obstacle's erratic family instead (behaviour,
trigger range, turn, hold time, lane offset; see :mod:`usv_sim.sim.scenario`). ``--guard`` turns
the safety guard on for every method (default: each scenario's ``guard`` key). ``--params``
applies a parameter file (``usv-tune``'s, see :func:`usv_sim.sim.scenario.load_params_file`) over
every scenario's guidance parameters. S defaults to each scenario's own ``seed``.

Writes ``DIR/runs.csv`` and ``DIR/runs.json`` (one row per scenario x method x trial, every
metric of :mod:`usv_guidance.metrics`), ``DIR/summary.md`` (mean, min, max per scenario x
method, collisions, effort reduction of AW and EAW against the unweighted field) and, for the
nominal trial of each scenario, the paper-style figures in ``DIR/<scenario>/``. Identical
arguments give identical numbers wherever they run (the runs are deterministic, the rows are
ordered by scenario, method and trial). Bad input: one line on stderr, exit 2. ``--traces``
writes every run's trajectories, as it completes, to ``DIR/traces/<scenario>-<method>-<trial>``
``.csv`` (a row per tick and vessel) and ``.json`` (the frame, hulls, ids;
:mod:`usv_sim.record.traces`); the rows are the same with or without it.

``--scheduler tcp://HOST:8786`` runs the same runs on a Dask distributed cluster
(:mod:`usv_sim.lab.cluster.executors`): rows bit-identical to a local run, in the same order,
whatever the number of workers. Every batch keeps a journal in DIR
(:mod:`usv_sim.lab.cluster.journal`: ``batch.json``, its arguments and the digests of its files;
``rows.jsonl``, a row appended as each run completes). ``--resume DIR`` continues an
interrupted batch (Ctrl-C, a killed client) from the rows written, with the manifest's
arguments, and gives what the uninterrupted batch would have given.
"""

import argparse
import json
import multiprocessing
import os
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

from usv_guidance.metrics import ROW_FIELDS
from usv_guidance.params import METHODS, PAPER_METHODS
from usv_planner.map_io import MapError
from usv_planner.planner import PlanningError
from usv_sim.lab.cluster.executors import ClusterError, LocalExecutor, make_executor
from usv_sim.lab.cluster.journal import Journal, JournalError, optional_digest
from usv_sim.lab.cluster.runs import make_payload, RunSpec
from usv_sim.lab.progress import Progress
from usv_sim.record.rows import json_value, KEY_FIELDS, summary_markdown, write_rows
from usv_sim.record.traces import scenario_meta, trace_name, write_trace
from usv_sim.sim.runner import cached_map, check_scenario
from usv_sim.sim.scenario import (apply_params, load_params_file, load_scenario, resolve_scenario,
                                  Scenario, ScenarioError)

RUN_ARGS = ('scenario', 'methods', 'trials', 'seed', 'params', 'family', 'guard', 'colregs')
"""The arguments that define a batch's runs: ``--resume`` takes them from the manifest."""


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        print(f'usv-batch: error: {message}', file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``usv-batch``."""
    p = _ArgumentParser(prog='usv-batch', description='Run scenarios x methods x trials.')
    p.add_argument('--scenario', action='append', default=None,
                   help='shipped scenario name (s1_n3, ...) or YAML file; repeatable')
    p.add_argument('--methods', default=None,
                   help='comma-separated methods (default: unweighted,aw,eaw)')
    p.add_argument('--trials', type=int, default=None,
                   help='trials per scenario and method (default 1)')
    p.add_argument('--seed', type=int, default=None,
                   help="batch seed S (trial t draws from S + t); default: each scenario's")
    p.add_argument('--params', default=None, metavar='FILE',
                   help="parameter file applied over every scenario's guidance parameters "
                        "(usv-tune's params.yaml)")
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1),
                   help='local worker processes (default: every core)')
    p.add_argument('--scheduler', default=None, metavar='ADDRESS',
                   help='run on the Dask cluster of this scheduler (tcp://host:8786) instead '
                        'of local processes')
    p.add_argument('--resume', default=None, metavar='DIR',
                   help='continue the interrupted batch in DIR, with its own arguments')
    p.add_argument('--out', default=None, help='output folder (default: out/batch)')
    p.add_argument('--json', action='store_true', help='print the rows as JSON on stdout')
    p.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    p.add_argument('--traces', action='store_true',
                   help="write every run's trajectories to DIR/traces/<scenario>-<method>-"
                        '<trial>.csv and .json (usv_sim.record.traces)')
    p.add_argument('--family', action='store_true',
                   help="trials >= 1 draw from each obstacle's erratic family, not from lambda")
    p.add_argument('--guard', action='store_true',
                   help='the safety guard on for every method (beyond the paper)')
    p.add_argument('--colregs', action='store_true',
                   help='the rule-aware mode on for every method (guidance.colregs; beyond '
                        'the paper)')
    return p


_SCENARIOS: Dict[Tuple[str, Optional[str]], Scenario] = {}


def _scenario(path: str, params_file: Optional[str] = None) -> Scenario:
    key = (path, params_file)
    if key not in _SCENARIOS:
        sc = load_scenario(path)
        if params_file is not None:
            sc = apply_params(sc, load_params_file(params_file))
        _SCENARIOS[key] = sc
    return _SCENARIOS[key]


def run_batch(paths: Sequence[str], methods: Sequence[str], trials: int, seed: Optional[int],
              jobs: int, figures: bool, family: bool = False, guard: Optional[bool] = None,
              first_trial: int = 0, params_file: Optional[str] = None,
              executor: Optional[Any] = None, journal: Optional[Journal] = None,
              done: Optional[Dict[tuple, dict]] = None, traces: Optional[str] = None,
              colregs: bool = False) -> Tuple[List[Dict[str, object]], Dict[tuple, dict]]:
    """
    Run every run; return the rows in order and the nominal arrays by (scenario, method).

    Rows are ordered by scenario (as given), method (as given), trial.

    :param first_trial: trials ``first_trial .. first_trial + trials - 1`` run (0: nominal).
    :param params_file: a parameter file applied over every scenario's guidance parameters.
    :param executor: where the runs execute (:mod:`usv_sim.lab.cluster.executors`); default
        ``jobs`` local processes.
    :param journal: each new row is appended to it as its run completes.
    :param done: rows already made (a resumed batch) by (scenario, method, trial): those runs
        are not run again, but for the arrays of a nominal trial when ``figures``.
    :param traces: a folder: each run's trace is written there as the run completes (a run
        not run again, ``done``, keeps the trace it wrote then).
    :param colregs: the rule-aware mode on in every run (else each scenario's
        ``guidance.colregs``).
    """
    scenarios = [_scenario(p, params_file) for p in paths]
    payloads = [make_payload(sc) for sc in scenarios]  # plans here, once
    specs = [RunSpec(k, m, t, seed, figures and t == 0, family, guard,
                     (('colregs', True),) if colregs else (), trace=traces is not None)
             for k in range(len(paths)) for m in methods
             for t in range(first_trial, first_trial + trials)]
    rows: Dict[int, Dict[str, object]] = {}
    todo = []
    for i, spec in enumerate(specs):
        old = (done or {}).get((scenarios[spec.scenario].name, spec.method, spec.trial))
        if old is not None:
            rows[i] = old
        if old is None or spec.keep:
            todo.append(i)
    executor = executor or LocalExecutor(jobs)
    progress = Progress(len(specs), len(rows))
    arrays = {}
    for j, row, arr in executor.run(payloads, [specs[i] for i in todo]):
        i = todo[j]
        spec = specs[i]
        if i not in rows:
            rows[i] = row
            if traces is not None and arr is not None:
                sc = scenarios[spec.scenario]
                write_trace(traces, trace_name(sc.name, spec.method, spec.trial), arr,
                            sc.usv_ids, [o.config.obstacle_id for o in sc.obstacles],
                            scenario_meta(sc, spec.method, spec.trial, seed=row['seed'],
                                          family=row['family'], guard=row['guard']))
            if journal is not None:
                journal.append(row)
            progress.tick()
        if arr is not None and spec.keep:
            arrays[(row['scenario'], row['method'])] = arr
    progress.close()
    return [rows[i] for i in range(len(specs))], arrays


def _figures_of(task: Tuple[str, str, dict, Optional[str]]) -> List[str]:
    from usv_sim.record.figures import write_figures

    out_dir, path, runs, params_file = task
    sc = _scenario(path, params_file)
    harbor, _ = cached_map(sc.map_yaml)
    first = next(iter(runs.values()))
    preds = {m: a.get('predictions', []) for m, a in runs.items()}
    return list(write_figures(os.path.join(out_dir, sc.name), sc.name, runs,
                              list(sc.usv_ids), harbor, first['path'], preds).values())


def write_scenario_figures(out_dir: str, paths: Sequence[str], arrays: Dict[tuple, dict],
                           jobs: int = 1, params_file: Optional[str] = None) -> List[str]:
    """Write the figures of each scenario's nominal trial (a process per scenario)."""
    tasks = []
    for p in paths:
        name = _scenario(p, params_file).name
        runs = {m: a for (n, m), a in arrays.items() if n == name}
        if runs:
            tasks.append((out_dir, p, runs, params_file))
    if jobs <= 1 or len(tasks) <= 1:
        return [f for t in tasks for f in _figures_of(t)]
    with multiprocessing.get_context('fork').Pool(min(jobs, len(tasks))) as pool:
        return [f for files in pool.map(_figures_of, tasks) for f in files]


def _imported(paths: List[str], folder: str) -> List[str]:
    """
    Return ``paths`` with each trafficgen situation (``*.json``) imported as a scenario.

    The import is ``usv-encounters import``'s, with its defaults, into ``folder``.
    """
    if not any(p.endswith('.json') for p in paths):
        return paths
    from usv_sim.lab.encounters.build import TeamOptions, write_scenario
    from usv_sim.lab.encounters.importer import EncounterError, load_situation

    try:
        loaded = {p: load_situation(p) for p in paths if p.endswith('.json')}
    except EncounterError as exc:
        raise ScenarioError(str(exc)) from None
    return [write_scenario(loaded[p], folder, TeamOptions()) if p in loaded else p
            for p in paths]


def _fail(message: str) -> int:
    print(f'usv-batch: error: {message}', file=sys.stderr)
    return 2


def _from_manifest(args: argparse.Namespace) -> Optional[str]:
    """Fill the run arguments of ``--resume DIR`` from its manifest; return an error or None."""
    given = [a for a in RUN_ARGS if getattr(args, a) not in (None, False)]
    if given:
        return (f"--resume takes the batch's arguments from {args.resume}/batch.json: drop "
                f'--{given[0]}')
    if args.out is not None and os.path.abspath(args.out) != os.path.abspath(args.resume):
        return '--resume DIR writes into DIR: drop --out'
    manifest = Journal(args.resume).read_manifest()
    for path, digest in manifest['digests'].items():
        if not os.path.isfile(path):
            return f'{args.resume}/batch.json: input file {path} is gone'
        if optional_digest(path) != digest:
            return (f'{args.resume}/batch.json: {path} changed since the batch started (its '
                    'rows would not be the same runs)')
    args.scenario = manifest['scenarios']
    args.methods = ','.join(manifest['methods'])
    args.trials, args.seed = manifest['trials'], manifest['seed']
    args.params, args.family = manifest['params'], manifest['family']
    args.guard = manifest['guard']
    args.colregs = bool(manifest.get('colregs'))
    args.traces = args.traces or bool(manifest.get('traces'))
    return None


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-batch``; returns the exit status (0, 2 on bad input, 130 interrupted)."""
    args = build_parser().parse_args(argv)
    if args.resume is not None:
        try:
            error = _from_manifest(args)
        except JournalError as exc:
            error = str(exc)
        if error:
            return _fail(error)
    elif not args.scenario:
        return _fail('the following arguments are required: --scenario (or --resume DIR)')
    methods = [m.strip() for m in (args.methods or ','.join(PAPER_METHODS)).split(',')
               if m.strip()]
    bad = [m for m in methods if m not in METHODS]
    if bad or not methods:
        return _fail(f'unknown method {bad[0] if bad else "(none)"!r} '
                     f'(choose from {", ".join(METHODS)})')
    trials = 1 if args.trials is None else args.trials
    if trials < 1 or args.jobs < 1:
        return _fail('--trials and --jobs must be >= 1')
    if args.seed is not None and args.seed < 0:
        return _fail('--seed must be >= 0')
    out_dir = args.resume or args.out or os.path.join('out', 'batch')
    params = os.path.abspath(args.params) if args.params else None
    figures = not args.no_figures
    executor = None
    try:
        paths = [os.path.abspath(resolve_scenario(s)) for s in args.scenario]
        paths = _imported(paths, os.path.join(out_dir, 'scenarios'))
        for p in paths:
            check_scenario(_scenario(p, params))  # plans here, once, before anything runs
        executor = make_executor(args.jobs, args.scheduler)
        journal = Journal(out_dir)
        if args.resume:
            done = journal.resume()
            print(f'usv-batch: resuming {out_dir}: {len(done)} rows already written',
                  file=sys.stderr)
        else:
            done = {}
            journal.start({'scenarios': paths, 'methods': methods, 'trials': trials,
                           'seed': args.seed, 'params': params, 'family': bool(args.family),
                           'guard': True if args.guard else None,
                           'colregs': bool(args.colregs), 'traces': bool(args.traces),
                           'digests': {f: optional_digest(f) for f in paths + [params]
                                       if f is not None}})
        if args.scheduler:
            print(f'usv-batch: running on {executor.describe()}', file=sys.stderr)
        try:
            rows, arrays = run_batch(paths, methods, trials, args.seed, args.jobs, figures,
                                     bool(args.family), True if args.guard else None,
                                     params_file=params, executor=executor, journal=journal,
                                     done=done,
                                     traces=os.path.join(out_dir, 'traces') if args.traces
                                     else None, colregs=bool(args.colregs))
        finally:
            journal.close()
    except (ScenarioError, MapError, PlanningError, ClusterError) as exc:
        return _fail(str(exc))
    except KeyboardInterrupt:
        print(f'\nusv-batch: interrupted; the rows done are in {out_dir}/rows.jsonl: continue '
              f'with usv-batch --resume {out_dir}', file=sys.stderr)
        return 130
    finally:
        if executor is not None:
            executor.close()
    write_rows(out_dir, rows)
    with open(os.path.join(out_dir, 'summary.md'), 'w', encoding='utf-8') as f:
        f.write(summary_markdown(rows))
    if figures:
        write_scenario_figures(out_dir, paths, arrays, args.jobs, params)
    if args.json:
        fields = list(KEY_FIELDS) + list(ROW_FIELDS)
        print(json.dumps([{k: json_value(r[k]) for k in fields} for r in rows]))
    else:
        print(f'{len(rows)} runs -> {out_dir}/runs.csv, runs.json, summary.md', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
