"""The ``usv-tune`` command: search, choose, evaluate on unseen trials, write a parameter file."""

import argparse
import csv
import json
import math
import os
import shutil
import sys
from typing import Any, Dict, List, Optional, Sequence

from usv_sim.lab.cluster.executors import ClusterError, make_executor
from usv_sim.lab.cluster.runs import make_payload, RunSpec
from usv_sim.lab.tuning import scoring, study as st
from usv_sim.lab.tuning.report import summary_text, write_figure
from usv_sim.lab.tuning.spec import EXAMPLE, load_spec, SpecError, TrialSet, TuneSpec
from usv_sim.record.rows import summary_markdown, write_rows
from usv_sim.sim.scenario import (check_params, load_scenario, ScenarioError,
                                  write_params_file)

USAGE = """\
usv-tune SPACE.yaml [--candidates 20] [--seed 0] [--startup 10] [--out DIR]
         [--storage URL] [--study NAME] [--jobs J | --scheduler ADDRESS]

Searches the guidance parameters of SPACE.yaml with Optuna's TPE sampler (multi-objective
when several objectives are given: a Pareto front under the constraints), candidate after
candidate, each candidate's training runs fanned out over --jobs local processes or the
workers of a Dask cluster (--scheduler). The study lives in an RDB storage (default
sqlite:///DIR/study.db; any SQLAlchemy URL): run the same command again to resume it after a
crash or Ctrl-C, or with a larger --candidates to search on; inspect it with
optuna-dashboard URL.

The chosen candidate: among the feasible candidates on the front, the one whose objectives,
each divided by the defaults' (the first candidate), sum least. It and the defaults are then
run on the evaluation trials, which share no random draw with the training ones. Writes
DIR/params.yaml (a parameter file: usv-batch --params, usv-params --params, a scenario's
params key, guidance_node --ros-args --params-file), DIR/trials.csv, DIR/tune.png,
DIR/summary.txt (printed) and DIR/eval/{chosen,defaults}/runs.csv.

A spec (every key but parameters has a default):

""" + '\n'.join('    ' + line for line in EXAMPLE.splitlines())


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        print(f'usv-tune: error: {message}', file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``usv-tune``."""
    p = _ArgumentParser(prog='usv-tune', description=USAGE,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('space', help='the tuning spec (YAML): search space, trials, goals')
    p.add_argument('--candidates', type=int, default=20,
                   help='candidates the study holds when done (resumed studies go on to it)')
    p.add_argument('--seed', type=int, default=0, help='seed of the search')
    p.add_argument('--startup', type=int, default=10,
                   help='random candidates before TPE models the results (default 10)')
    p.add_argument('--out', default=None, help='output folder (default: out/tune/<study>)')
    p.add_argument('--storage', default=None,
                   help='SQLAlchemy URL of the study storage (default: sqlite:///DIR/study.db)')
    p.add_argument('--study', default=None, help="study name (default: the spec file's stem)")
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1),
                   help='local processes (default: every core)')
    p.add_argument('--scheduler', default=None, metavar='ADDRESS',
                   help='run the trials on the Dask cluster of this scheduler')
    return p


def _fail(message: str) -> int:
    print(f'usv-tune: error: {message}', file=sys.stderr)
    return 2


def _specs(spec_set: TrialSet, index: Dict[str, int],
           overrides: Dict[str, Any]) -> List[RunSpec]:
    ov = tuple(sorted(overrides.items()))
    return [RunSpec(index[sc], m, t, seed, False, family, None, ov)
            for sc, m, t, seed, family in spec_set.runs()]


def _rows(executor: Any, payloads: Sequence[Any], specs: Sequence[RunSpec]) -> List[dict]:
    rows: List[Optional[dict]] = [None] * len(specs)
    for i, row, _ in executor.run(payloads, specs):
        rows[i] = row
    return rows


def _candidates(study: Any) -> List[Dict[str, Any]]:
    out = []
    for t in st.finished(study):
        values = list(t.values) if t.values is not None else None
        cons = t.user_attrs.get('constraints')
        out.append({'number': t.number, 'params': dict(t.params), 'values': values,
                    'constraints': cons,
                    'feasible': values is not None and cons is not None
                    and scoring.feasible(cons),
                    'baseline': bool(t.user_attrs.get(st.BASELINE)),
                    'error': t.user_attrs.get(st.ERROR), 'attrs': dict(t.user_attrs)})
    return out


def _evaluation_row(spec: TuneSpec, rows: Sequence[dict]) -> Dict[str, float]:
    vals = scoring.objective_values(spec, rows)
    out = dict(zip(spec.objectives, vals))
    out['collisions'] = float(sum(bool(r['collided']) for r in rows))
    out['min_obstacle_m'] = min(float(r['min_obstacle_distance_m']) for r in rows)
    out['at_goal'] = f'{sum(bool(r["reached_goal"]) for r in rows)}/{len(rows)}'
    return out


def _write_trials(path: str, spec: TuneSpec, cands: Sequence[Dict[str, Any]],
                  front: Sequence[int], chosen: Optional[int]) -> None:
    names = [d.name for d in spec.dimensions]
    cnames = scoring.constraint_names(spec)
    with open(path, 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f)
        w.writerow(['trial', 'baseline', 'feasible', 'front', 'chosen'] + names
                   + list(spec.objectives) + cnames + ['error'])
        for k, c in enumerate(cands):
            w.writerow([c['number'], c['baseline'], c['feasible'], k in front, k == chosen]
                       + [c['params'].get(n, '') for n in names]
                       + (c['values'] or [''] * len(spec.objectives))
                       + (c['constraints'] or [''] * len(cnames)) + [c['error'] or ''])


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-tune``; exit 0, 1 (no feasible candidate), 2 (bad input), 130 (interrupted)."""
    args = build_parser().parse_args(argv)
    if args.candidates < 1 or args.jobs < 1 or args.startup < 0 or args.seed < 0:
        return _fail('--candidates and --jobs must be >= 1, --startup and --seed >= 0')
    try:
        spec = load_spec(args.space)
    except SpecError as exc:
        return _fail(str(exc))
    name = args.study or os.path.splitext(os.path.basename(args.space))[0]
    out_dir = args.out or os.path.join('out', 'tune', name)
    names = list(dict.fromkeys(spec.train.scenarios + spec.evaluate.scenarios))
    try:
        payloads = [make_payload(load_scenario(n)) for n in names]
    except ScenarioError as exc:
        return _fail(str(exc))
    index = {n: k for k, n in enumerate(names)}
    try:
        executor = make_executor(args.jobs, args.scheduler)
    except ClusterError as exc:
        return _fail(str(exc))
    created = not os.path.isdir(out_dir)
    try:
        if args.storage is None:
            os.makedirs(out_dir, exist_ok=True)
            url = f'sqlite:///{os.path.abspath(os.path.join(out_dir, "study.db"))}'
        else:
            url = args.storage
        try:
            storage = st.open_storage(url)
            study = st.open_study(storage, name, spec, args.seed)
        except st.StudyError as exc:
            if created and os.path.isdir(out_dir):
                shutil.rmtree(out_dir)
            return _fail(str(exc))
        os.makedirs(out_dir, exist_ok=True)
        return _search(args, spec, name, url, study, out_dir, executor, payloads, index,
                       summary_markdown, write_rows)
    except KeyboardInterrupt:
        print('\nusv-tune: interrupted; the study keeps every finished candidate: run the '
              'same command to resume', file=sys.stderr)
        return 130
    finally:
        executor.close()


def _search(args, spec, name, url, study, out_dir, executor, payloads, index,
            summary_markdown, write_rows) -> int:
    stale = st.recover(study)
    done = st.finished(study)
    if done or stale:
        print(f'usv-tune: resuming study {name!r}: {len(done)} candidates finished'
              + (f', {stale} interrupted one(s) to run again' if stale else ''),
              file=sys.stderr)
    print(f'usv-tune: {len(spec.train.runs())} training runs per candidate on '
          f'{executor.describe()}', file=sys.stderr)
    while len(st.finished(study)) < args.candidates:
        trial = st.ask(study, spec, args.seed, args.startup)
        k = len(st.finished(study)) + 1
        try:
            overrides = check_params(dict(trial.params), f'candidate {trial.number}')
            rows = _rows(executor, payloads, _specs(spec.train, index, overrides))
        except ScenarioError as exc:
            st.tell_error(study, trial, str(exc))
            print(f'usv-tune: candidate {k}/{args.candidates} (trial {trial.number}) cannot '
                  f'run: {exc}', file=sys.stderr)
            continue
        values = scoring.objective_values(spec, rows)
        cons = scoring.constraint_values(spec, rows)
        d_min = min(float(r['min_obstacle_distance_m']) for r in rows)
        st.tell(study, trial, values, cons, {'min_obstacle_distance_m': d_min})
        shown = ', '.join(f'{n} {v:.4g}' for n, v in zip(spec.objectives, values))
        print(f'usv-tune: candidate {k}/{args.candidates} (trial {trial.number}): {shown}; '
              f'd_min {d_min:.1f} m; {"feasible" if scoring.feasible(cons) else "infeasible"}',
              file=sys.stderr)
    cands = _candidates(study)
    ok = [k for k, c in enumerate(cands) if c['feasible']]
    front = [ok[i] for i in scoring.pareto_front([cands[k]['values'] for k in ok])]
    base = next((c for c in cands if c['baseline'] and c['values'] is not None), None)
    scale = base['values'] if base else [1.0] * len(spec.objectives)
    chosen = front[scoring.choose([cands[k]['values'] for k in front], scale)] if front \
        else None
    figure = write_figure(os.path.join(out_dir, 'tune.png'), spec, cands, front, chosen)
    _write_trials(os.path.join(out_dir, 'trials.csv'), spec, cands, front, chosen)
    evaluation, params_path = None, None
    if chosen is not None:
        c = cands[chosen]
        best = check_params(dict(c['params']), 'chosen')
        evaluation = {}
        for label, ov in (('chosen', best), ('defaults', {})):
            rows = _rows(executor, payloads, _specs(spec.evaluate, index, ov))
            folder = os.path.join(out_dir, 'eval', label)
            os.makedirs(folder, exist_ok=True)
            write_rows(folder, rows)
            with open(os.path.join(folder, 'summary.md'), 'w', encoding='utf-8') as f:
                f.write(summary_markdown(rows))
            evaluation[label] = _evaluation_row(spec, rows)
        params_path = os.path.join(out_dir, 'params.yaml')
        ev = evaluation['chosen']
        train = ', '.join(f'{n} {v:.4g}' for n, v in zip(spec.objectives, c['values']))
        unseen = ', '.join(f'{n} {ev[n]:.4g}' for n in spec.objectives)
        write_params_file(params_path, best, '\n'.join([
            f"usv-tune: study '{name}' ({url}), trial {c['number']}, seed {args.seed}",
            f'training: {train}',
            f"evaluation (unseen trials): {unseen}, collisions {ev['collisions']:.0f}, "
            f"min obstacle distance {ev['min_obstacle_m']:.1f} m, at goal {ev['at_goal']}",
            "Use: usv-batch --params FILE, usv-params --params FILE, a scenario's params: "
            'key, or guidance_node --ros-args --params-file FILE']))
    text = summary_text(spec, name, url, cands, chosen, evaluation, params_path, figure)
    with open(os.path.join(out_dir, 'summary.txt'), 'w', encoding='utf-8') as f:
        f.write(text + '\n')
    with open(os.path.join(out_dir, 'study.json'), 'w', encoding='utf-8') as f:
        json.dump({'study': name, 'storage': url, 'seed': args.seed, 'spec': spec.source,
                   'candidates': [{k: v for k, v in c.items() if k != 'attrs'}
                                  for c in cands],
                   'chosen': None if chosen is None else cands[chosen]['number'],
                   'evaluation': evaluation}, f, indent=1,
                  default=lambda v: None if isinstance(v, float) and not math.isfinite(v)
                  else str(v))
    print(text)
    return 0 if chosen is not None else 1


if __name__ == '__main__':
    sys.exit(main())
