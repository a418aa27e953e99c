"""
``usv-leaderboard``: every method, with and without the guard, on the standard sets; one page.

    usv-leaderboard [--methods unweighted,aw,eaw,sbmpc,vo] [--colregs eaw]
                    [--sets harbor,dnv,otter,cybership2_25m] [--trials 5] [--seed 918] [--jobs N]
                    [--out out/leaderboard] [--doc FILE] [--reuse]

The sets: ``harbor``, the paper's S1 and S2 (n = 3) on their held-out trials 1..N, drawn from
lambda and from the erratic family (``usv-batch``'s runs, seed S); ``dnv``, DNV's 55 baseline
situations (``usv-encounters run`` on ``data/encounters/dnv_baseline/situations``, its
scorecard); ``otter``, the paper's S1 (n = 3) sailed by three Otter hulls (Fossen's 3-DOF
model, its autopilot) in a 0.5 m/s cross current with noisy navigation and detections, on
held-out trials 1..N drawn from lambda (``usv-sea``'s condition of issue 26,
:func:`usv_sim.lab.experiments.sea_conditions.sea_scenario`; on a hull S2 is S1, which differs
only in the t_r and v_max the hull now sets); ``cybership2_25m``, the same condition sailed by
three 25 m CyberShip II hulls (Skjetne et al. 2004, Froude-scaled; t_r = 274 s, the guard
counting team mates as ``usv-sea`` has it). Every method runs with the rule-aware mode off (the
paper's field for the paper's three); the methods of ``--colregs`` (default EAW; ``''``:
none) run a second time with it on (``guidance.colregs``). Per set, method, mode and guard:
runs, collisions (hulls within the 10 m margin) with the 95 % upper bound of their rate
(one-sided Clopper-Pearson), the closest approach's 1st and 10th percentiles over the runs,
COLREGs kept (DNV: give-way and stand-on verdicts of the scorecard), the largest heading
swing and the largest XTE (means with 95 % Student t intervals), time to goal (harbor,
hull sets) or time lost (DNV), and the compute of one guidance step (the median over a nominal
S1 run in this process). Writes ``leaderboard.json`` and ``LEADERBOARD.md`` to ``--out``
(and to ``--doc``), prints the page, which ends with where EAW, with the rule-aware mode and
without, is ahead of SB-MPC and VO and where behind (only where the 95 % intervals are
apart); ``--reuse`` writes the page again from ``--out``'s ``leaderboard.json``.
"""

import argparse
import json
import os
import statistics
import sys
import time
from typing import Dict, List, Optional, Sequence

from usv_guidance.params import METHODS
from usv_sim.lab.batch import run_batch
from usv_sim.lab.cluster.executors import LocalExecutor
from usv_sim.lab.cluster.runs import make_payload, RunSpec
from usv_sim.lab.encounters.cli import main as encounters_main
from usv_sim.lab.experiments.sea_conditions import sea_scenario
from usv_sim.lab.experiments.stats import collision_upper_bound, mean_interval, percentiles
from usv_sim.sim.runner import cached_map, make_guidance, scenario_path
from usv_sim.sim.scenario import apply_params, load_scenario, resolve_scenario
from usv_sim.sim.world import World

SETS = ('harbor', 'dnv', 'otter', 'cybership2_25m')
HARBOR = ('s1_n3', 's2_n3')
OTTER = ('s1_n3', 'otter', 0.5, 'cross', True)
"""The otter set's condition: base scenario, vessel, current [m/s], side, noise on."""
SHIP = ('s1_n3', 'cybership2_25m', 0.5, 'cross', True)
"""The cybership2_25m set's condition: the otter set's, sailed by the 25 m CyberShip II."""
SEED = 918
"""No tuning or calibration of the paper's methods used it (the harbor and dnv sets' trials
are held out). The otter and cybership2_25m sets' are not: 918 is the development seed of
``usv-sea``'s hull settings (:data:`usv_sim.lab.experiments.sea.SEED`)."""


def dnv_folder() -> str:
    """
    Return the committed DNV baseline set (the repository's data/encounters/...).

    The repository is USV_ROOT where set (scripts/env.sh sets it; benchmarks/mutation.sh runs
    a copy of the sources outside the checkout), else the first folder above this module that
    holds the set.
    """
    here = os.path.dirname(os.path.abspath(__file__))
    roots = [os.environ['USV_ROOT']] if os.environ.get('USV_ROOT') else []
    for root in roots + [os.path.join(here, *(['..'] * up)) for up in range(2, 9)]:
        folder = os.path.join(root, 'data', 'encounters', 'dnv_baseline', 'situations')
        if os.path.isdir(folder):
            return os.path.normpath(folder)
    raise FileNotFoundError('data/encounters/dnv_baseline/situations: not found above '
                            f'{here} (run from a checkout)')


def step_cost_us(method: str, seconds: float = 120.0, colregs: bool = False) -> float:
    """Return the median cost of one guidance step [us] over a nominal S1 run's first ticks."""
    sc = load_scenario('s1_n3')
    if colregs:
        sc = apply_params(sc, {'colregs': True})
    path = scenario_path(sc)
    world = World(sc, path)
    guidance = make_guidance(sc, method, path, cached_map(sc.map_yaml)[1], guard=False)
    costs = []
    for _ in range(int(seconds / sc.dt_s)):
        obs = world.observe()
        commands = {}
        for i, g in guidance.items():
            t0 = time.perf_counter()
            commands[i] = g.step(obs.team, obs.detections[i]).command
            costs.append(time.perf_counter() - t0)
        world.step(commands)
    return statistics.median(costs) * 1e6


def harbor_rows(methods: Sequence[str], guard: bool, trials: int, seed: int,
                jobs: int, colregs: bool = False) -> List[Dict[str, object]]:
    """Return the harbor set's rows: lambda and family trials 1..trials of S1 and S2."""
    paths = [resolve_scenario(s) for s in HARBOR]
    rows = []
    for family in (False, True):
        got, _ = run_batch(paths, methods, trials, seed, jobs, False, family=family,
                           guard=guard, first_trial=1, colregs=colregs)
        rows += got
    return rows


def otter_rows(methods: Sequence[str], guard: bool, trials: int, seed: int,
               jobs: int, colregs: bool = False) -> List[Dict[str, object]]:
    """Return the otter set's rows: trials 1..trials of :data:`OTTER`, per method."""
    return hull_rows(OTTER, methods, guard, trials, seed, jobs, colregs)


def cybership2_25m_rows(methods: Sequence[str], guard: bool, trials: int, seed: int,
                        jobs: int, colregs: bool = False) -> List[Dict[str, object]]:
    """Return the cybership2_25m set's rows: trials 1..trials of :data:`SHIP`, per method."""
    return hull_rows(SHIP, methods, guard, trials, seed, jobs, colregs)


def hull_rows(condition: tuple, methods: Sequence[str], guard: bool, trials: int, seed: int,
              jobs: int, colregs: bool = False) -> List[Dict[str, object]]:
    """Return trials 1..trials of a hull set's ``condition`` (as :data:`OTTER`), per method."""
    base, vessel, current, side, noise = condition
    payload = make_payload(sea_scenario(load_scenario(base), vessel, current, side, noise))
    specs = [RunSpec(0, m, t, seed, guard=guard,
                     overrides=(('colregs', True),) if colregs else ())
             for m in methods for t in range(1, trials + 1)]
    rows: Dict[int, Dict[str, object]] = {}
    for i, row, _ in LocalExecutor(jobs).run([payload], specs):
        rows[i] = row
    return [rows[i] for i in range(len(specs))]


def dnv_rows(methods: Sequence[str], guard: bool, jobs: int, out: str, colregs: bool = False):
    """
    Return the DNV set's (runs, scorecard) rows, run by usv-encounters into ``out``.

    A folder ``out`` that already holds both files with every method asked for (an earlier
    run's) is read, not run again: delete it to run the set again.
    """
    runs_file = os.path.join(out, 'runs.json')
    done = set()
    if os.path.isfile(runs_file) and os.path.isfile(os.path.join(out, 'scorecard.json')):
        with open(runs_file, encoding='utf-8') as f:
            done = {r['method'] for r in json.load(f) if bool(r['guard']) == guard}
    if not set(methods) <= done:
        argv = ['run', dnv_folder(), '--methods', ','.join(methods), '--out', out,
                '--no-figures', '--jobs', str(jobs)] + (['--guard'] if guard else []) + (
                    ['--colregs'] if colregs else [])
        if encounters_main(argv) != 0:
            raise RuntimeError(f'usv-encounters {" ".join(argv)} failed')
    else:
        print(f'usv-leaderboard: {out}: read, not run again', file=sys.stderr)
    with open(runs_file, encoding='utf-8') as f:
        runs = json.load(f)
    with open(os.path.join(out, 'scorecard.json'), encoding='utf-8') as f:
        cards = json.load(f)
    return runs, cards


def entry(set_name: str, method: str, guard: bool, rows: Sequence[Dict[str, object]],
          cards: Sequence[Dict[str, object]] = (), step_us: float = float('nan'),
          colregs: bool = False) -> dict:
    """Return one line of the leaderboard from a set's rows of one method, mode and guard."""
    n = len(rows)
    hits = sum(bool(r['collided']) for r in rows)
    closest = percentiles([float(r['min_obstacle_distance_m']) for r in rows], (1, 10))
    out = {'set': set_name, 'method': method, 'colregs': colregs, 'guard': guard, 'runs': n,
           'collisions': hits,
           'collision_rate_upper_95': collision_upper_bound(hits, n) if n else float('nan'),
           'closest_p1_m': closest['p1'], 'closest_p10_m': closest['p10'],
           'swing_rad': mean_interval([float(r['max_heading_change_rad']) for r in rows]),
           'xte_m': mean_interval([float(r['max_cross_track_m']) for r in rows]),
           'step_us': step_us}
    if set_name == 'dnv':
        give = [c['gave_way'] for c in cards if c.get('gave_way') is not None]
        stand = [c['stood_on'] for c in cards if c.get('stood_on') is not None]
        out.update(give_way_kept=f'{sum(map(bool, give))}/{len(give)}',
                   stand_on_kept=f'{sum(map(bool, stand))}/{len(stand)}',
                   time_lost_s=mean_interval([float(r['time_lost_s']) for r in rows
                                              if r.get('time_lost_s') is not None]))
    else:
        at = [float(r['time_to_goal_s']) for r in rows if r['reached_goal']]
        out.update(give_way_kept='-', stand_on_kept='-', time_to_goal_s=mean_interval(at),
                   at_goal=f'{len(at)}/{n}')
    return out


def _ci(d: dict, nd: int = 1) -> str:
    return f"{d['mean']:.{nd}f} [{d['lo']:.{nd}f}, {d['hi']:.{nd}f}]"


def _compare(ours: dict, theirs: dict, lower_better: bool = True) -> str:
    """Return ahead, behind or level: ahead/behind only when the 95 % intervals are apart."""
    if not (ours['hi'] == ours['hi'] and theirs['hi'] == theirs['hi']):
        return 'level (no interval)'
    if ours['hi'] < theirs['lo']:
        return 'ahead' if lower_better else 'behind'
    if ours['lo'] > theirs['hi']:
        return 'behind' if lower_better else 'ahead'
    return 'level (intervals overlap)'


def verdicts(table: Sequence[dict], ours: str = 'eaw') -> List[str]:
    """
    Return, per set and guard, where ``ours`` is ahead of or behind sbmpc and vo.

    ``ours`` with the rule-aware mode and without (each line of it), against each standard
    method's own line (their COLREGs logic is their own: their rule-aware lines, if any were
    run, are not compared).
    """
    out = []
    for t in table:
        if t['method'] not in ('sbmpc', 'vo') or t.get('colregs'):
            continue
        for mine in (u for u in table if u['method'] == ours and u['set'] == t['set']
                     and u['guard'] == t['guard']):
            out.append(_verdict(mine, t))
    return out


def _verdict(mine: dict, t: dict) -> str:
    hits = (f"collisions {mine['collisions']}/{mine['runs']} against "
            f"{t['collisions']}/{t['runs']}")
    return (f"- {t['set']}, guard {'on' if t['guard'] else 'off'}, {mine['method'].upper()}"
            f"{' + rules' if mine.get('colregs') else ''} against {t['method']}: {hits}; "
            f"largest swing {_ci(mine['swing_rad'], 2)} against "
            f"{_ci(t['swing_rad'], 2)} rad: {_compare(mine['swing_rad'], t['swing_rad'])}; "
            f"largest XTE {_ci(mine['xte_m'])} against {_ci(t['xte_m'])} m: "
            f"{_compare(mine['xte_m'], t['xte_m'])}; closest p1 {mine['closest_p1_m']:.1f} "
            f"against {t['closest_p1_m']:.1f} m")


def markdown(table: Sequence[dict], command: str) -> str:
    """Return the leaderboard page."""
    lines = ['# Leaderboard', '', '(Part of the [usv_ngc documentation](../README.md#'
             'documentation).) Generated by `' + command + '`; see '
             '`usv_sim/lab/experiments/leaderboard.py` for what each column is.', '']
    for set_name in SETS:
        rows = [t for t in table if t['set'] == set_name]
        if not rows:
            continue
        last = 'time lost [s]' if set_name == 'dnv' else 'time to goal [s] (at goal)'
        lines += [f'## {set_name}', '',
                  '| method | rules | guard | runs | collisions (95 % upper rate) | closest '
                  'p1 / p10 [m] | give-way kept | stand-on kept | largest swing [rad] | '
                  f'largest XTE [m] | {last} | step [us] |', '|' + '---|' * 12]
        for t in rows:
            end = (_ci(t['time_lost_s']) if set_name == 'dnv'
                   else f"{_ci(t['time_to_goal_s'], 0)} ({t['at_goal']})")
            lines.append(
                f"| {t['method']} | {'on' if t.get('colregs') else 'off'} | "
                f"{'on' if t['guard'] else 'off'} | {t['runs']} | "
                f"{t['collisions']} ({100 * t['collision_rate_upper_95']:.0f} %) | "
                f"{t['closest_p1_m']:.1f} / {t['closest_p10_m']:.1f} | {t['give_way_kept']} | "
                f"{t['stand_on_kept']} | {_ci(t['swing_rad'], 2)} | {_ci(t['xte_m'])} | {end} | "
                f"{t['step_us']:.0f} |")
        lines.append('')
    found = verdicts(table)
    if found:
        lines += ['## EAW against the standard methods', '',
                  'Ahead or behind only where the 95 % intervals are apart (lower is better '
                  'for swing and XTE); collisions as counts, with the upper bounds of their '
                  'rates in the tables.', ''] + found + ['']
    return '\n'.join(lines)


def set_rows(set_name: str, methods: Sequence[str], guard: bool, colregs: bool,
             args: argparse.Namespace):
    """Return one set's (rows, scorecard rows) of ``methods`` with one guard and mode."""
    print(f'usv-leaderboard: {set_name}, guard {"on" if guard else "off"}, rule-aware mode '
          f'{"on" if colregs else "off"}: {", ".join(methods)}', file=sys.stderr)
    if set_name == 'dnv':
        folder = f'dnv{"-colregs" if colregs else ""}{"-guard" if guard else ""}'
        return dnv_rows(methods, guard, args.jobs, os.path.join(args.out, folder), colregs)
    rows_of = {'harbor': harbor_rows, 'otter': otter_rows,
               'cybership2_25m': cybership2_25m_rows}[set_name]
    return rows_of(methods, guard, args.trials, args.seed, args.jobs, colregs), []


def main(argv: Optional[List[str]] = None) -> int:
    """Run the sets; print and write the leaderboard; exit 2 on bad input."""
    p = argparse.ArgumentParser(prog='usv-leaderboard', description=__doc__.split('\n')[1])
    p.add_argument('--methods', default=','.join(METHODS))
    p.add_argument('--colregs', default='eaw',
                   help="methods that also run with the rule-aware mode on ('': none)")
    p.add_argument('--sets', default=','.join(SETS))
    p.add_argument('--trials', type=int, default=5, help='held-out trials per kind (harbor)')
    p.add_argument('--seed', type=int, default=SEED)
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1))
    p.add_argument('--out', default='out/leaderboard')
    p.add_argument('--doc', default=None, help='also write the page here')
    p.add_argument('--reuse', action='store_true',
                   help="write the page again from --out's leaderboard.json, running nothing")
    args = p.parse_args(argv)
    methods = [m for m in args.methods.split(',') if m]
    ruled = [m for m in args.colregs.split(',') if m]
    sets = [s for s in args.sets.split(',') if s]
    bad = [m for m in methods + ruled if m not in METHODS] + [s for s in sets if s not in SETS]
    if bad or not methods or not sets or args.trials < 1:
        what = ', '.join(bad) or 'methods, sets or trials'
        print(f'usv-leaderboard: unknown or missing: {what}; methods {", ".join(METHODS)}; '
              f'sets {", ".join(SETS)}; trials >= 1', file=sys.stderr)
        return 2
    table = []
    saved = os.path.join(args.out, 'leaderboard.json')
    if args.reuse:
        if not os.path.isfile(saved):
            print(f'usv-leaderboard: --reuse: no {saved}', file=sys.stderr)
            return 2
        with open(saved, encoding='utf-8') as f:
            table = json.load(f)
        sets = []
    modes = [(False, methods)] + ([(True, ruled)] if ruled else [])
    costs = {(m, rules): step_cost_us(m, colregs=rules) for rules, ms in modes for m in ms
             } if sets else {}
    for set_name in sets:
        for guard in (False, True):
            for rules, ms in modes:
                rows, cards = set_rows(set_name, ms, guard, rules, args)
                for m in ms:
                    table.append(entry(set_name, m, guard,
                                       [r for r in rows if r['method'] == m],
                                       [c for c in cards if c['method'] == m],
                                       costs[(m, rules)], colregs=rules))
    os.makedirs(args.out, exist_ok=True)
    if not args.reuse:
        with open(saved, 'w', encoding='utf-8') as f:
            json.dump(table, f, indent=1)
    command = 'usv-leaderboard ' + ' '.join(argv if argv is not None else sys.argv[1:])
    page = markdown(table, command.strip())
    for path in [os.path.join(args.out, 'LEADERBOARD.md')] + ([args.doc] if args.doc else []):
        with open(path, 'w', encoding='utf-8') as f:
            f.write(page)
    print(page)
    return 0


if __name__ == '__main__':
    sys.exit(main())
