"""
``usv-batch``: many scenarios x methods x seeded trials in-process, in parallel.

    usv-batch --scenario NAME_OR_FILE [--scenario ...] [--methods unweighted,aw,eaw]
              [--trials N] [--seed S] [--jobs J] [--out DIR] [--json] [--no-figures]
              [--family] [--guard]

Trial 0 is the nominal scenario; trials 1..N-1 draw each obstacle's start from its region lambda
with ``numpy.random.default_rng(S + trial)`` and run it straight to its goal G (Section 4.3);
with ``--family`` they draw a member of each obstacle's erratic family instead (behaviour,
trigger range, turn, hold time, lane offset; see :mod:`usv_sim.scenario`). ``--guard`` turns
the safety guard on for every method (default: each scenario's ``guard`` key).
S defaults to each scenario's own ``seed``. Writes ``DIR/runs.csv`` and ``DIR/runs.json`` (one
row per scenario x method x trial, every metric of :mod:`usv_guidance.metrics`),
``DIR/summary.md`` (mean, min, max per scenario x method, collisions, effort reduction of AW and
EAW against the unweighted field) and, for the nominal trial of each scenario, the paper-style
figures in ``DIR/<scenario>/``. Identical arguments give identical numbers (the runs are
deterministic and the rows are sorted). Bad input: one line on stderr, exit 2.
"""

import argparse
import csv
import json
import math
import multiprocessing
import os
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

from usv_guidance.metrics import effort_reduction_percent, ROW_FIELDS, summarize
from usv_guidance.params import METHODS
from usv_planner.map_io import MapError
from usv_planner.planner import PlanningError
from usv_sim.runner import cached_map, check_scenario, run
from usv_sim.scenario import load_scenario, resolve_scenario, Scenario, ScenarioError

KEY_FIELDS = ('scenario', 'method', 'trial', 'seed', 'family', 'guard')


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        print(f'usv-batch: error: {message}', file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``usv-batch``."""
    p = _ArgumentParser(prog='usv-batch', description='Run scenarios x methods x trials.')
    p.add_argument('--scenario', action='append', required=True,
                   help='shipped scenario name (s1_n3, ...) or YAML file; repeatable')
    p.add_argument('--methods', default=','.join(METHODS),
                   help='comma-separated methods (default: unweighted,aw,eaw)')
    p.add_argument('--trials', type=int, default=1, help='trials per scenario and method')
    p.add_argument('--seed', type=int, default=None,
                   help="batch seed S (trial t draws from S + t); default: each scenario's")
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1),
                   help='worker processes (default: every core)')
    p.add_argument('--out', default=None, help='output folder (default: out/batch)')
    p.add_argument('--json', action='store_true', help='print the rows as JSON on stdout')
    p.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    p.add_argument('--family', action='store_true',
                   help="trials >= 1 draw from each obstacle's erratic family, not from lambda")
    p.add_argument('--guard', action='store_true',
                   help='the safety guard on for every method (beyond the paper)')
    return p


_SCENARIOS: Dict[str, Scenario] = {}


def _scenario(path: str) -> Scenario:
    if path not in _SCENARIOS:
        _SCENARIOS[path] = load_scenario(path)
    return _SCENARIOS[path]


Task = Tuple[str, str, int, Optional[int], bool, bool, Optional[bool]]
"""(scenario file, method, trial, seed, keep arrays, family, guard)."""


def run_one(task: Task) -> Tuple[Dict[str, object], Optional[dict]]:
    """Run one task; return its row and, if asked, its arrays."""
    path, method, trial, seed, keep, family, guard = task
    scenario = _scenario(path)
    result = run(scenario, method, trial, seed, keep_predictions=keep, family=family,
                 guard=guard)
    row = {'scenario': scenario.name, 'method': method, 'trial': trial, 'seed': result.seed,
           'family': bool(family), 'guard': bool(scenario.guard if guard is None else guard)}
    row.update({k: result.metrics[k] for k in ROW_FIELDS})
    arrays = None
    if keep:
        arrays = result.trace.arrays()
        arrays['predictions'] = [p for p in result.trace.predictions
                                 if p[1] == scenario.leader_id]
        arrays['path'] = result.trace.path
    return row, arrays


class Progress:
    """A progress bar on stderr once the work takes more than a couple of seconds."""

    def __init__(self, total: int) -> None:
        """Start the clock for ``total`` runs."""
        self.total, self.done, self.t0 = total, 0, time.monotonic()
        self.shown = False
        self.tty = sys.stderr.isatty()
        self._last = 0.0

    def tick(self) -> None:
        """Count one finished run."""
        self.done += 1
        now = time.monotonic() - self.t0
        if now < 2.0 and self.done < self.total:
            return
        if not self.tty and self.done < self.total and now - self._last < 5.0:
            return
        self._last = now
        width = 30
        fill = int(width * self.done / self.total)
        eta = now / self.done * (self.total - self.done)
        line = (f'[{"#" * fill}{"." * (width - fill)}] {self.done}/{self.total} runs, '
                f'{now:.1f} s, about {eta:.0f} s left')
        print(('\r' if self.tty else '') + line, end='' if self.tty else '\n', file=sys.stderr,
              flush=True)
        self.shown = True

    def close(self) -> None:
        """End the bar's line."""
        if self.shown and self.tty:
            print(file=sys.stderr)


def run_batch(paths: Sequence[str], methods: Sequence[str], trials: int, seed: Optional[int],
              jobs: int, figures: bool, family: bool = False, guard: Optional[bool] = None,
              first_trial: int = 0) -> Tuple[List[Dict[str, object]], Dict[tuple, dict]]:
    """
    Run every task; return the sorted rows and the nominal arrays by (scenario, method).

    :param first_trial: trials ``first_trial .. first_trial + trials - 1`` run (0: nominal).
    """
    tasks = [(p, m, t, seed, figures and t == 0, family, guard) for p in paths
             for m in methods for t in range(first_trial, first_trial + trials)]
    progress = Progress(len(tasks))
    results = []
    if jobs <= 1 or len(tasks) == 1:
        for task in tasks:
            results.append(run_one(task))
            progress.tick()
    else:
        ctx = multiprocessing.get_context('fork')
        with ctx.Pool(min(jobs, len(tasks))) as pool:
            for res in pool.imap_unordered(run_one, tasks):
                results.append(res)
                progress.tick()
    progress.close()
    order = {(os.path.abspath(p)): i for i, p in enumerate(paths)}
    names = {_scenario(p).name: order[os.path.abspath(p)] for p in paths}
    mrank = {m: i for i, m in enumerate(methods)}
    results.sort(key=lambda r: (names[r[0]['scenario']], mrank[r[0]['method']], r[0]['trial']))
    rows = [r for r, _ in results]
    arrays = {(r['scenario'], r['method']): a for r, a in results if a is not None}
    return rows, arrays


def json_value(v: object) -> object:
    """Return ``v`` for JSON: a non-finite float becomes null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_rows(out_dir: str, rows: List[Dict[str, object]]) -> None:
    """Write runs.csv and runs.json."""
    fields = list(KEY_FIELDS) + list(ROW_FIELDS)
    with open(os.path.join(out_dir, 'runs.csv'), 'w', newline='', encoding='utf-8') as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in fields})
    with open(os.path.join(out_dir, 'runs.json'), 'w', encoding='utf-8') as f:
        json.dump([{k: json_value(r[k]) for k in fields} for r in rows], f, indent=1)


def summary_markdown(rows: List[Dict[str, object]]) -> str:
    """Return summary.md: per scenario x method statistics and the effort reduction."""
    lines = ['# usv-batch summary', '',
             'Mean [min, max] over the trials of each scenario and method. Effort is the',
             'largest heading swing away from the path (`max_heading_change_rad`); its',
             'reduction against the unweighted field is per trial, paired by trial index.', '']
    scenarios = list(dict.fromkeys(r['scenario'] for r in rows))
    metric_cols = [f for f in ROW_FIELDS if f not in ('collided', 'reached_goal')]
    for sc in scenarios:
        lines += [f'## {sc}', '',
                  '| method | trials | collisions | at goal | '
                  + ' | '.join(metric_cols) + ' | effort reduction vs unweighted [%] |',
                  '|---' * (len(metric_cols) + 5) + '|']
        sc_rows = [r for r in rows if r['scenario'] == sc]
        base = {r['trial']: r['max_heading_change_rad'] for r in sc_rows
                if r['method'] == 'unweighted'}
        for method in dict.fromkeys(r['method'] for r in sc_rows):
            mr = [r for r in sc_rows if r['method'] == method]
            cells = []
            for f in metric_cols:
                s = summarize([float(r[f]) for r in mr])
                cells.append(f'{s["mean"]:.2f} [{s["min"]:.2f}, {s["max"]:.2f}]')
            if method != 'unweighted' and base:
                red = summarize([effort_reduction_percent(float(r['max_heading_change_rad']),
                                                          base[r['trial']])
                                 for r in mr if r['trial'] in base])
                reduction = f'{red["mean"]:.1f} [{red["min"]:.1f}, {red["max"]:.1f}]'
            else:
                reduction = '-'
            lines.append(f'| {method} | {len(mr)} | {sum(bool(r["collided"]) for r in mr)} | '
                         f'{sum(bool(r["reached_goal"]) for r in mr)} | ' + ' | '.join(cells)
                         + f' | {reduction} |')
        lines.append('')
    return '\n'.join(lines)


def _figures_of(task: Tuple[str, str, dict]) -> List[str]:
    from usv_sim.figures import write_figures

    out_dir, path, runs = task
    sc = _scenario(path)
    harbor, _ = cached_map(sc.map_yaml)
    first = next(iter(runs.values()))
    preds = {m: a.get('predictions', []) for m, a in runs.items()}
    return list(write_figures(os.path.join(out_dir, sc.name), sc.name, runs,
                              list(sc.usv_ids), harbor, first['path'], preds).values())


def write_scenario_figures(out_dir: str, paths: Sequence[str], arrays: Dict[tuple, dict],
                           jobs: int = 1) -> List[str]:
    """Write the figures of each scenario's nominal trial (a process per scenario)."""
    tasks = []
    for p in paths:
        name = _scenario(p).name
        runs = {m: a for (n, m), a in arrays.items() if n == name}
        if runs:
            tasks.append((out_dir, p, runs))
    if jobs <= 1 or len(tasks) <= 1:
        return [f for t in tasks for f in _figures_of(t)]
    with multiprocessing.get_context('fork').Pool(min(jobs, len(tasks))) as pool:
        return [f for files in pool.map(_figures_of, tasks) for f in files]


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-batch``; returns the exit status (0, or 2 on bad input)."""
    args = build_parser().parse_args(argv)
    methods = [m.strip() for m in args.methods.split(',') if m.strip()]
    bad = [m for m in methods if m not in METHODS]
    if bad or not methods:
        print(f'usv-batch: error: unknown method {bad[0] if bad else "(none)"!r} '
              f'(choose from {", ".join(METHODS)})', file=sys.stderr)
        return 2
    if args.trials < 1 or args.jobs < 1:
        print('usv-batch: error: --trials and --jobs must be >= 1', file=sys.stderr)
        return 2
    if args.seed is not None and args.seed < 0:
        print('usv-batch: error: --seed must be >= 0', file=sys.stderr)
        return 2
    out_dir = args.out or os.path.join('out', 'batch')
    try:
        paths = [os.path.abspath(resolve_scenario(s)) for s in args.scenario]
        for p in paths:
            check_scenario(_scenario(p))  # plan in the parent once; the forks reuse it
        rows, arrays = run_batch(paths, methods, args.trials, args.seed, args.jobs,
                                 not args.no_figures, args.family,
                                 True if args.guard else None)
    except (ScenarioError, MapError, PlanningError) as exc:
        print(f'usv-batch: error: {exc}', file=sys.stderr)
        return 2
    os.makedirs(out_dir, exist_ok=True)
    write_rows(out_dir, rows)
    with open(os.path.join(out_dir, 'summary.md'), 'w', encoding='utf-8') as f:
        f.write(summary_markdown(rows))
    if not args.no_figures:
        write_scenario_figures(out_dir, paths, arrays, args.jobs)
    if args.json:
        fields = list(KEY_FIELDS) + list(ROW_FIELDS)
        print(json.dumps([{k: json_value(r[k]) for k in fields} for r in rows]))
    else:
        print(f'{len(rows)} runs -> {out_dir}/runs.csv, runs.json, summary.md', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
