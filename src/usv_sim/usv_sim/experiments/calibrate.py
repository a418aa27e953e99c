"""
``usv-calibrate``: a seeded search for one guidance parameter set for every scenario.

    usv-calibrate [--candidates 24] [--seed 1] [--trials 6] [--train-seed 1000]
                  [--family-seed 2000] [--jobs J] [--out DIR]

The paper names neither its eta's nor its lookahead, horizon or gains; this tool finds them
on *training* trials only, so the figures reported on evaluation trials (other seeds, see
docs/RESULTS.md) are not tuned on. It draws ``--candidates`` points of the search space with a
scrambled Sobol sequence (seeded by ``--seed``; candidate 0 is always the current defaults),
runs each on the four paper scenarios (s1_n3, s2_n3, s1_n6, s2_n6) with:

* AW and EAW: the nominal trial, ``--trials`` lambda trials (``default_rng(train_seed + t)``,
  t = 1 .. trials) and ``--trials`` erratic-family trials (``default_rng(family_seed + t)``);
* the unweighted field: the nominal trial (for the paper's orderings),

and scores it (lower is better):

    score = 100 max(0, margin - d_min) + 100 (runs not at the goal)
            + 5 (nominal orderings violated) + mean max XTE of AW and EAW [m]
            + 10 mean effort of AW and EAW [rad]

with d_min the closest approach of AW and EAW over all training runs and ``margin`` = 20 m
(twice the collision distance). The orderings are, per scenario, max XTE EAW < AW < unweighted
and EAW's effort below both others. Writes ``DIR/candidates.json`` (every candidate, its
parameters and its figures) and prints the best as a ``guidance:`` block; progress on stderr.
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
from usv_sim.runner import check_scenario, run
from usv_sim.scenario import load_scenario, Scenario

SCENARIOS = ('s1_n3', 's2_n3', 's1_n6', 's2_n6')
MARGIN_M = 20.0
SPACE: Dict[str, Tuple[float, float, str]] = {
    'eta_2': (0.003, 0.05, 'log'),
    'eta_3': (0.01, 0.08, 'log'),
    'los_lookahead_m': (40.0, 160.0, 'lin'),
    'delta_s_m': (30.0, 120.0, 'lin'),
    'prediction_reach': (0.3, 1.0, 'lin'),
    'heading_authority_mps2': (0.1, 1.0, 'log'),
}
"""The search space: field -> (low, high, scale)."""


def candidates(n: int, seed: int) -> List[Dict[str, float]]:
    """Return ``n`` parameter overrides: the defaults, then scrambled Sobol points."""
    base = GuidanceParams()
    out = [{k: float(getattr(base, k)) for k in SPACE}]
    if n <= 1:
        return out[:n]
    sampler = qmc.Sobol(len(SPACE), scramble=True, seed=seed)
    for u in sampler.random(n - 1):
        point = {}
        for x, (name, (lo, hi, scale)) in zip(u, SPACE.items()):
            if scale == 'log':
                point[name] = float(math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo))))
            else:
                point[name] = float(lo + x * (hi - lo))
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
        violated += not (x['eaw'] < x['aw'] < x['unweighted'])
        violated += not (e['eaw'] < min(e['aw'], e['unweighted']))
    xte = float(np.mean([r['max_cross_track_m'] for r in ours]))
    effort = float(np.mean([r['max_heading_change_rad'] for r in ours]))
    total = (100.0 * max(0.0, MARGIN_M - d_min) + 100.0 * missed + 5.0 * violated + xte
             + 10.0 * effort)
    return {'score': total, 'd_min_m': d_min, 'missed_goal': missed,
            'orderings_violated': violated, 'mean_max_xte_m': xte, 'mean_effort_rad': effort}


def main(argv: Optional[List[str]] = None) -> int:
    """Run the search; print the best candidate's ``guidance:`` block."""
    p = argparse.ArgumentParser(prog='usv-calibrate', description=__doc__.split('\n\n')[1])
    p.add_argument('--candidates', type=int, default=24)
    p.add_argument('--seed', type=int, default=1, help='seed of the Sobol sequence')
    p.add_argument('--trials', type=int, default=6,
                   help='lambda trials and family trials per scenario and method')
    p.add_argument('--train-seed', type=int, default=1000)
    p.add_argument('--family-seed', type=int, default=2000)
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1))
    p.add_argument('--out', default=os.path.join('out', 'calibrate'))
    args = p.parse_args(argv)
    if args.candidates < 1 or args.trials < 0 or args.jobs < 1:
        print('usv-calibrate: error: --candidates and --jobs must be >= 1, --trials >= 0',
              file=sys.stderr)
        return 2
    for name in SCENARIOS:
        check_scenario(_scenario(name))
    points = candidates(args.candidates, args.seed)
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
        json.dump({'args': vars(args), 'space': SPACE, 'results': results, 'runs': rows}, f,
                  indent=1)
    print(f'{"rank":>4} {"cand":>4} {"score":>8} {"d_min":>6} {"viol":>4} {"xte":>6} '
          f'{"effort":>6}')
    for rank, r in enumerate(results[:10], 1):
        print(f'{rank:>4} {r["candidate"]:>4} {r["score"]:>8.1f} {r["d_min_m"]:>6.1f} '
              f'{r["orderings_violated"]:>4} {r["mean_max_xte_m"]:>6.1f} '
              f'{r["mean_effort_rad"]:>6.2f}')
    best = results[0]
    print('guidance:')
    for name, value in best['params'].items():
        print(f'  {name}: {value:.4g}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
