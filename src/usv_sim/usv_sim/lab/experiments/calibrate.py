"""
``usv-calibrate``: a seeded search for one guidance parameter set for every scenario.

    usv-calibrate [--candidates 16] [--seed 1] [--trials 4] [--train-seed 1000]
                  [--family-seed 2000] [--jobs J] [--out DIR]
                  [--around DIR/candidates.json [--top 2] [--spread 0.5]]
                  [--bounds NAME=LO:HI ...]
    usv-calibrate --rank DIR/candidates.json [DIR2/candidates.json ...]

The paper names neither its eta's nor its lookahead, horizon or gains; this tool finds them
on *training* trials only, so the figures reported on evaluation trials (other seeds, see
docs/RESULTS.md) are not tuned on. It draws ``--candidates`` points of the search space with a
scrambled Sobol sequence (seeded by ``--seed``; candidate 0 is always the current defaults),
runs each on the four paper scenarios (s1_n3, s2_n3, s1_n6, s2_n6) with:

* AW and EAW: the nominal trial, ``--trials`` lambda trials (``default_rng(train_seed + t)``,
  t = 1 .. trials) and ``--trials`` erratic-family trials (``default_rng(family_seed + t)``);
* the unweighted field: the nominal trial (for the paper's orderings),

With ``--around`` (a second, local stage) the points are drawn instead in boxes about the
``--top`` candidates of an earlier search that came within ``RELAX_M`` of the margin and
reached every goal, ranked by mean XTE + 10 mean effort: +-``--spread`` in log space for the
log-scaled fields, +-``--spread`` of half the range for the others, clipped to the space.

Each candidate is scored (lower is better):

    score = 100 max(0, margin - d_min) + 100 (runs not at the goal)
            + 20 (nominal orderings violated) + mean max XTE of AW and EAW [m]
            + 10 mean effort of AW and EAW [rad]

with d_min the closest approach of AW and EAW over all training runs and ``margin`` = 20 m
(twice the collision distance). The orderings are, per scenario, max XTE EAW < AW < unweighted
and EAW's effort below both others, each by at least 1 % (the effort saturates at pi when a
vessel turns right round, and a tie at pi is no ordering). ``--bounds NAME=LO:HI`` narrows
the search space (repeatable). Writes ``DIR/candidates.json`` (every candidate, its
parameters, its figures and every training run) and prints the best as a ``guidance:``
block; progress on stderr. ``--rank`` runs nothing: it scores again, with the score above,
every candidate of the files given (several stages of a search) and prints the ranking.
"""

import argparse
from dataclasses import replace
import json
import math
import multiprocessing
import os
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.stats import qmc
from usv_guidance.params import GuidanceParams
from usv_sim.sim.runner import check_scenario, run
from usv_sim.sim.scenario import load_scenario, Scenario

SCENARIOS = ('s1_n3', 's2_n3', 's1_n6', 's2_n6')
MARGIN_M = 20.0
RELAX_M = 5.0
SPACE: Dict[str, Tuple[float, float, str]] = {
    'eta_2': (0.003, 0.05, 'log'),
    'eta_3': (0.01, 0.08, 'log'),
    'los_lookahead_m': (40.0, 160.0, 'lin'),
    'delta_s_m': (30.0, 120.0, 'lin'),
    'prediction_reach': (0.3, 1.0, 'lin'),
    'heading_authority_mps2': (0.1, 1.0, 'log'),
}
"""The search space: field -> (low, high, scale)."""


def candidates(n: int, seed: int,
               space: Dict[str, Tuple[float, float, str]] = SPACE) -> List[Dict[str, float]]:
    """Return ``n`` parameter overrides: the defaults, then scrambled Sobol points."""
    base = GuidanceParams()
    out = [{k: float(getattr(base, k)) for k in space}]
    if n <= 1:
        return out[:n]
    sampler = qmc.Sobol(len(space), scramble=True, seed=seed)
    for u in sampler.random(n - 1):
        point = {}
        for x, (name, (lo, hi, scale)) in zip(u, space.items()):
            if scale == 'log':
                point[name] = float(math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo))))
            else:
                point[name] = float(lo + x * (hi - lo))
        out.append(point)
    return out


def local_candidates(previous: dict, top: int, per: int, spread: float,
                     seed: int) -> List[Dict[str, float]]:
    """Return ``per`` points about each of the ``top`` best near-feasible earlier candidates."""
    near = [r for r in previous['results']
            if r['d_min_m'] >= MARGIN_M - RELAX_M and r['missed_goal'] == 0]
    near.sort(key=lambda r: r['mean_max_xte_m'] + 10.0 * r['mean_effort_rad'])
    out = []
    sampler = qmc.Sobol(len(SPACE), scramble=True, seed=seed)
    for centre in near[:top]:
        out.append(dict(centre['params']))
        for u in sampler.random(per - 1):
            point = {}
            for x, (name, (lo, hi, scale)) in zip(u, SPACE.items()):
                c = centre['params'][name]
                if scale == 'log':
                    v = math.exp(math.log(c) + (2.0 * x - 1.0) * spread)
                else:
                    v = c + (2.0 * x - 1.0) * spread * 0.5 * (hi - lo)
                point[name] = float(min(max(v, lo), hi))
            out.append(point)
    return out


_SCENARIO_CACHE: Dict[str, Scenario] = {}


def _scenario(name: str) -> Scenario:
    if name not in _SCENARIO_CACHE:
        _SCENARIO_CACHE[name] = load_scenario(name)
    return _SCENARIO_CACHE[name]


def _run(task: tuple) -> dict:
    k, overrides, name, method, trial, seed, family = task
    sc = _scenario(name)
    sc = replace(sc, guidance=replace(sc.guidance, **overrides))
    m = run(sc, method, trial, seed, family=family).metrics
    return {'candidate': k, 'scenario': name, 'method': method, 'trial': trial,
            'family': family, 'min_obstacle_distance_m': m['min_obstacle_distance_m'],
            'max_cross_track_m': m['max_cross_track_m'],
            'max_heading_change_rad': m['max_heading_change_rad'],
            'reached_goal': m['reached_goal']}


def tasks_of(k: int, overrides: Dict[str, float], trials: int, train_seed: int,
             family_seed: int, scenarios: Sequence[str] = SCENARIOS) -> List[tuple]:
    """Return the training runs of one candidate."""
    out = []
    for name in scenarios:
        out.append((k, overrides, name, 'unweighted', 0, train_seed, False))
        for method in ('aw', 'eaw'):
            out.append((k, overrides, name, method, 0, train_seed, False))
            out += [(k, overrides, name, method, t, train_seed, False)
                    for t in range(1, trials + 1)]
            out += [(k, overrides, name, method, t, family_seed, True)
                    for t in range(1, trials + 1)]
    return out


def score(rows: Sequence[dict]) -> Dict[str, float]:
    """Return the score of one candidate's training rows and its parts."""
    ours = [r for r in rows if r['method'] in ('aw', 'eaw')]
    d_min = min(r['min_obstacle_distance_m'] for r in ours)
    missed = sum(not r['reached_goal'] for r in rows)
    violated = 0
    for name in {r['scenario'] for r in rows}:
        nominal = {r['method']: r for r in rows
                   if r['scenario'] == name and r['trial'] == 0 and not r['family']}
        x = {m: nominal[m]['max_cross_track_m'] for m in nominal}
        e = {m: nominal[m]['max_heading_change_rad'] for m in nominal}
        violated += not (x['eaw'] < 0.99 * x['aw'] and x['aw'] < 0.99 * x['unweighted'])
        violated += not (e['eaw'] < 0.99 * min(e['aw'], e['unweighted']))
    xte = float(np.mean([r['max_cross_track_m'] for r in ours]))
    effort = float(np.mean([r['max_heading_change_rad'] for r in ours]))
    total = (100.0 * max(0.0, MARGIN_M - d_min) + 100.0 * missed + 20.0 * violated + xte
             + 10.0 * effort)
    return {'score': total, 'd_min_m': d_min, 'missed_goal': missed,
            'orderings_violated': violated, 'mean_max_xte_m': xte, 'mean_effort_rad': effort}


def main(argv: Optional[List[str]] = None) -> int:
    """Run the search; print the best candidate's ``guidance:`` block."""
    p = argparse.ArgumentParser(prog='usv-calibrate', description=__doc__.split('\n\n')[1])
    p.add_argument('--candidates', type=int, default=16)
    p.add_argument('--seed', type=int, default=1, help='seed of the Sobol sequence')
    p.add_argument('--trials', type=int, default=4,
                   help='lambda trials and family trials per scenario and method')
    p.add_argument('--train-seed', type=int, default=1000)
    p.add_argument('--family-seed', type=int, default=2000)
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1))
    p.add_argument('--out', default=os.path.join('out', 'calibrate'))
    p.add_argument('--around', default=None,
                   help="an earlier search's candidates.json: search locally about its best")
    p.add_argument('--top', type=int, default=2, help='--around: how many centres')
    p.add_argument('--spread', type=float, default=0.5, help='--around: half-width of a box')
    p.add_argument('--bounds', action='append', default=[], metavar='NAME=LO:HI',
                   help='narrow one field of the search space (repeatable)')
    p.add_argument('--rank', nargs='+', default=None, metavar='FILE',
                   help='score the candidates of these candidates.json files again; run nothing')
    args = p.parse_args(argv)
    if args.rank:
        return rank(args.rank)
    space = dict(SPACE)
    for item in args.bounds:
        name, _, rng = item.partition('=')
        lo, _, hi = rng.partition(':')
        if name not in space:
            print(f'usv-calibrate: error: --bounds: {name!r} is not searched (one of '
                  f'{", ".join(SPACE)})', file=sys.stderr)
            return 2
        try:
            space[name] = (float(lo), float(hi), space[name][2])
        except ValueError:
            print(f'usv-calibrate: error: --bounds {item!r}: expected NAME=LO:HI',
                  file=sys.stderr)
            return 2
    if args.candidates < 1 or args.trials < 0 or args.jobs < 1:
        print('usv-calibrate: error: --candidates and --jobs must be >= 1, --trials >= 0',
              file=sys.stderr)
        return 2
    for name in SCENARIOS:
        check_scenario(_scenario(name))
    if args.around:
        with open(args.around, encoding='utf-8') as f:
            previous = json.load(f)
        per = max(1, args.candidates // max(1, args.top))
        points = local_candidates(previous, args.top, per, args.spread, args.seed)
    else:
        points = candidates(args.candidates, args.seed, space)
    tasks = [t for k, c in enumerate(points)
             for t in tasks_of(k, c, args.trials, args.train_seed, args.family_seed)]
    rows: List[dict] = []
    t0 = time.monotonic()
    with multiprocessing.get_context('fork').Pool(args.jobs) as pool:
        for i, row in enumerate(pool.imap_unordered(_run, tasks, chunksize=2), 1):
            rows.append(row)
            if i % 50 == 0 or i == len(tasks):
                el = time.monotonic() - t0
                print(f'usv-calibrate: {i}/{len(tasks)} runs, {el:.0f} s, about '
                      f'{el / i * (len(tasks) - i):.0f} s left', file=sys.stderr, flush=True)
    results = []
    for k, c in enumerate(points):
        s = score([r for r in rows if r['candidate'] == k])
        results.append({'candidate': k, 'params': c, **s})
    results.sort(key=lambda r: r['score'])
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'candidates.json'), 'w', encoding='utf-8') as f:
        json.dump({'args': vars(args), 'space': space, 'results': results, 'runs': rows}, f,
                  indent=1)
    _print_ranking(results)
    return 0


def _print_ranking(results: Sequence[dict]) -> None:
    print(f'{"rank":>4} {"stage":>24} {"cand":>4} {"score":>8} {"d_min":>6} {"viol":>4} '
          f'{"xte":>6} {"effort":>6}')
    for k, r in enumerate(results[:10], 1):
        print(f'{k:>4} {r.get("stage", "-"):>24} {r["candidate"]:>4} {r["score"]:>8.1f} '
              f'{r["d_min_m"]:>6.1f} {r["orderings_violated"]:>4} {r["mean_max_xte_m"]:>6.1f} '
              f'{r["mean_effort_rad"]:>6.2f}')
    print('guidance:')
    for name, value in results[0]['params'].items():
        print(f'  {name}: {value:.4g}')


def rank(files: Sequence[str]) -> int:
    """Score every candidate of earlier searches again and print the combined ranking."""
    results = []
    for path in files:
        with open(path, encoding='utf-8') as f:
            doc = json.load(f)
        params = {r['candidate']: r['params'] for r in doc['results']}
        for k, c in params.items():
            s = score([r for r in doc['runs'] if r['candidate'] == k])
            results.append({'stage': os.path.basename(os.path.dirname(os.path.abspath(path))),
                            'candidate': k, 'params': c, **s})
    results.sort(key=lambda r: r['score'])
    _print_ranking(results)
    return 0


if __name__ == '__main__':
    sys.exit(main())
