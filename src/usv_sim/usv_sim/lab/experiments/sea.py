"""
``usv-sea``: the paper's scenarios sailed by the vessel models, in currents, with noise.

    usv-sea [--vessels otter,cybership2,cybership2_25m] [--scenarios s1_n3,s2_n3]
            [--currents 0.5] [--sides cross] [--noise on] [--methods eaw] [--guard on]
            [--spacing paper] [--team-radius M] [--lookahead TR] [--drift-window S]
            [--radar-range M] [--tracker cubic|kf|imm] [--land-check off|on]
            [--trials 8] [--nominal] [--seed 918] [--jobs N]
            [--out out/sea] [--json]

Every combination of the lists is a condition; each runs ``--trials`` held-out trials
(trial t >= 1 draws the obstacles' starts from their lambda regions with seed S + t, as
``usv-batch`` does), and with ``--nominal`` the paper's nominal trial 0 too. The defaults
are issue 26's test: each hull, a 0.5 m/s cross current, noise on, EAW with the guard. How
a paper scenario becomes a scenario of a vessel
(:func:`usv_sim.lab.experiments.sea_conditions.sea_scenario`, choices of ours):

- every USV sails the vessel, with its measured t_r (``usv-characterize``), a top speed of
  :data:`CRUISE_SHARE` of the hull's calm-water top speed, the paper's v_max if lower (the
  autopilot keeps some thrust to steer with), and a hull circle of half its length
  (distances to obstacles count between the circles; the paper's obstacle stays a point);
  the unicycle keeps the paper's t_r, v_max and points, as the reference;
- a hull's run lasts the paper's duration, or :data:`DURATION_FACTOR` times the time its
  path takes at that speed if longer (a slow hull needs longer to arrive), over ground in
  the current (:func:`sail_time_s`: crabbing across it, slower against it, never shorter
  than in still water nor more than :data:`MAX_STRETCH` times longer);
- the current's direction is taken from the route's bearing, start to goal: ``cross``
  flows toward its starboard side (bearing + 90 deg), ``head`` against it, ``follow``
  along it;
- the team's spacing (``--spacing``, :func:`team_spacing_m`): ``paper`` (the default) keeps
  the scenario's; ``turning`` widens d_ij to the vessel's tactical diameter plus its length
  where that is larger, and the formation's start with it as far as the water there allows
  (docs/VESSELS.md: it keeps the 25 m ships' hulls apart more often, but the wider team is
  then hit by the obstacle in S1); ``hulls`` keeps the scenario's d_ij between the hull
  circles; ``equilibrium`` widens d_ij until the field's own rest (Eq. (5) over all pairs,
  which settles more than three vessels closer than d_ij) keeps one hull length of water
  between the nearest hull circles (three vessels and the Otter: the paper's d_ij);
- the guard (with ``--guard on``) counts team mates on a hull: ``--team-radius`` (default
  :func:`team_radius_on_m`: the hull's half length, at least :data:`TEAM_RADIUS_M` m; 0 on
  the unicycle) is the gap it keeps between their hull circles
  (``GuardParams.team_radius_m``);
- on a hull the followers' spacing term looks ahead: ``--lookahead`` (default
  :data:`SPACING_LOOKAHEAD_TR` t_r on a hull, 0 on the unicycle) weighs each team mate at
  the pair's closest approach within that many t_r (``GuidanceParams.spacing_lookahead_tr``);
- on a hull or in a current the guidance estimates its own drift: ``--drift-window``
  (default :data:`DRIFT_WINDOW_S` s there, 0 on the unicycle in still water) is the window
  of ``GuidanceParams.drift_window_s``; the guard's rollout then drifts, and the rule layer
  and the avoiders see the targets in the water's frame;
- a ship-sized hull (:data:`SHIP_LENGTH_M` m or longer) detects with a ship's radar of
  :data:`RADAR_RANGE_M` m (``--radar-range``), and its guard looks out as far; the field
  keeps the paper's d;
- a hull's guard looks ahead at most :data:`GUARD_HORIZON_S` s (the paper's 2 t_r where
  shorter: the Otter, the unicycle), and past it for a time cut in proportion
  (:func:`guard_horizon_tr`);
- a hull's guard keeps obstacles out of an open-water ship domain abeam
  (:data:`DOMAIN_ABEAM_L` hull lengths from its centre, :func:`guard_radius_m`) where that
  is wider than the scenario's radius: 67.5 m between the hull circles on the 25 m ship,
  the paper's 30 m on the Otter and the unicycle;
- ``--land-check on`` (off by default): a hull's guard judges every command against land
  over a quarter turn (:func:`sea_scenario`'s ``land_check``; docs/VESSELS.md, "Aground":
  less time on land, more hull contacts);
- noise on, the guidance tracks with :data:`NOISY_TRACKER` (``--tracker``; the paper's cubic
  fit with exact detections);
- noise on (:data:`NOISE`): GNSS-like position error of 1.5 m per axis and a compass error
  of 0.02 rad (1.1 deg), both Gauss-Markov with a 20 s correlation time; the radar's
  detections with 2 m of noise, 5 % dropped and 0.3 s late.

Prints one line per condition (runs, collisions, closest approach to an obstacle, the team's
closest gap between hull circles and the runs in which two touched, the runs in which a
USV's centre sailed over land and the closest any hull circle came to it (negative: over
land; the simulator has no grounding, so a run that crosses land goes on), mean cross-track
error,
effort as docs/RESULTS.md has it: the largest heading swing off the path's course, the
heading turned in all, time to goal, goals reached, and the farthest any USV of the
condition's runs ended from the goal: a leader at the goal with a follower lost behind land
counts as reached, this says otherwise) and writes
``rows.jsonl`` and ``summary.md`` to ``--out``, and ``claims.md``, the paper's claims per
vessel (:func:`claims`) where the runs include the paper's setting. Unknown names or values
are one line and exit 2.
"""

import argparse
from dataclasses import replace
import json
import math
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

from usv_guidance.metrics import summarize as summarize_values
from usv_guidance.params import METHODS, PAPER_METHODS
from usv_guidance.tracking import TRACKERS
from usv_sim.lab.cluster.executors import make_executor
from usv_sim.lab.cluster.runs import make_payload, RunSpec
from usv_sim.lab.experiments.sea_conditions import (DRIFT_WINDOW_S, NOISY_TRACKER,
                                                    RADAR_RANGE_M, sea_scenario,
                                                    SHIP_LENGTH_M, SIDES,
                                                    SPACING_LOOKAHEAD_TR, SPACINGS)
from usv_sim.lab.experiments.sea_guard import hull_radius_m, TEAM_RADIUS_M
from usv_sim.lab.progress import Progress
from usv_sim.sim.scenario import load_scenario, Scenario, ScenarioError
from usv_sim.sim.vessels.catalog import CATALOG
from usv_sim.sim.vessels.vessel import UNICYCLE

SEED = 918
"""The default seed. No tuning or calibration of the paper's methods used it, but since
2026-12-22 it is the development seed of the hull settings here (the guard's team check,
the formation law, the ship's domain, the guard's horizon and team gap: docs/VESSELS.md), so
on a hull its trials are development runs: a held-out test takes ``--seed`` of one never run
(docs/VESSELS.md names the fresh seeds its tests used)."""


def _same_as(scenario: Scenario, seen: Sequence[Tuple[Scenario, int]]) -> Optional[int]:
    """
    Return the payload index of a scenario equal to ``scenario`` but for its name, or None.

    On a hull the paper's S1 and S2 are one scenario: they differ only in t_r and v_max.
    """
    plain = replace(scenario, name='', description='', source='')
    return next((j for other, j in seen
                 if replace(other, name='', description='', source='') == plain), None)


def _names(text: str, known: Sequence[str], what: str) -> List[str]:
    out = [t.strip() for t in text.split(',') if t.strip()]
    bad = [t for t in out if t not in known]
    if bad or not out:
        raise ValueError(f'unknown {what} {", ".join(bad) or "(none given)"}; known: '
                         + ', '.join(known))
    return out


def _switch(text: str, what: str) -> List[bool]:
    return [t == 'on' for t in _names(text, ('off', 'on'), what)]


def _team_gap(row: Dict[str, object]) -> float:
    """Return the closest gap between two team mates' hull circles in a run [m]."""
    return float(row['min_inter_usv_distance_m']) - 2.0 * hull_radius_m(str(row['vessel']))


def summarize(rows: Sequence[Dict[str, object]]) -> List[Dict[str, object]]:
    """Return one line per condition: its runs' collisions, closest approach, XTE, effort."""
    groups: Dict[Tuple, List[Dict[str, object]]] = {}
    for r in rows:
        key = (r['base'], r['vessel'], r['current_mps'], r['side'], r['noise'], r['method'],
               r['guard'])
        groups.setdefault(key, []).append(r)
    out = []
    for key, rs in groups.items():
        finite = [float(r['time_to_goal_s']) for r in rs
                  if r['time_to_goal_s'] is not None and math.isfinite(float(r['time_to_goal_s']))]
        out.append(dict(zip(('base', 'vessel', 'current_mps', 'side', 'noise', 'method',
                             'guard'), key),
                        runs=len(rs), collisions=sum(bool(r['collided']) for r in rs),
                        closest_m=min(float(r['min_obstacle_distance_m']) for r in rs),
                        team_gap_m=min(_team_gap(r) for r in rs),
                        team_contacts=sum(_team_gap(r) < 0.0 for r in rs),
                        # (A row of an older rows.jsonl lacks them: not counted.)
                        aground=sum(float(r.get('aground_s', 0.0)) > 0.0 for r in rs),
                        land_m=summarize_values([float(r.get('min_land_clearance_m',
                                                             math.nan))
                                                 for r in rs])['min'],
                        mean_xte_m=sum(float(r['mean_cross_track_m']) for r in rs) / len(rs),
                        effort_rad=sum(float(r['max_heading_change_rad']) for r in rs) / len(rs),
                        turned_rad=sum(float(r['total_heading_change_rad']) for r in rs)
                        / len(rs),
                        time_to_goal_s=sum(finite) / len(finite) if finite else math.nan,
                        reached=sum(bool(r['reached_goal']) for r in rs),
                        # (A row of an older rows.jsonl lacks it: not counted.)
                        farthest_m=summarize_values([float(r.get('max_goal_distance_m',
                                                                 math.nan))
                                                     for r in rs])['max']))
    return out


def line_of(s: Dict[str, object]) -> str:
    """Return a condition's summary as one printed line."""
    current = f"{s['current_mps']:g} m/s {s['side']}" if s['current_mps'] else 'still'
    return (f"{s['base']} {s['vessel']} {current} noise {'on' if s['noise'] else 'off'} "
            f"{s['method']}{'+guard' if s['guard'] else ''}: {s['runs']} runs, "
            f"{s['collisions']} collisions, closest {s['closest_m']:.1f} m (team gap "
            f"{s['team_gap_m']:.1f} m, hulls touching in {s['team_contacts']}), aground in "
            f"{s['aground']} (closest to land {s['land_m']:.1f} m), XTE "
            f"{s['mean_xte_m']:.1f} m, effort "
            f"{s['effort_rad']:.2f} rad (turned {s['turned_rad']:.0f} rad), time to goal "
            f"{s['time_to_goal_s']:.0f} s, "
            f"goal {s['reached']}/{s['runs']} (farthest USV from it at the end "
            f"{s['farthest_m']:.0f} m)")


def markdown(summary: Sequence[Dict[str, object]]) -> str:
    """Return the summary as a markdown table."""
    head = ('| scenario | vessel | current | noise | method | runs | collisions | closest [m] '
            '| team: closest gap [m], runs touching | runs aground (closest to land [m]) '
            '| mean XTE [m] | effort [rad] | turned [rad] '
            '| time to goal [s] | goal (farthest USV from it at the end [m]) |\n'
            '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n')
    body = ''
    for s in summary:
        current = f"{s['current_mps']:g} m/s {s['side']}" if s['current_mps'] else '0'
        body += (f"| {s['base']} | {s['vessel']} | {current} | "
                 f"{'on' if s['noise'] else 'off'} | {s['method']}"
                 f"{' + guard' if s['guard'] else ''} | {s['runs']} | {s['collisions']} | "
                 f"{s['closest_m']:.1f} | {s['team_gap_m']:.1f}, {s['team_contacts']} | "
                 f"{s['aground']} ({s['land_m']:.1f}) | "
                 f"{s['mean_xte_m']:.1f} | "
                 f"{s['effort_rad']:.2f} | {s['turned_rad']:.0f} | {s['time_to_goal_s']:.0f} | "
                 f"{s['reached']}/{s['runs']} ({s['farthest_m']:.0f}) |\n")
    return head + body


def claims(rows: Sequence[Dict[str, object]]) -> List[Dict[str, object]]:
    """
    Return the paper's claims per scenario and vessel, where the rows allow them.

    From the runs in the paper's setting (still water, no noise, no guard): the nominal trial
    (0, ``--nominal``) of all three methods for the orderings of XTE (Figs. 6d, 7d: the worst
    vessel's largest) and effort (the largest swing) and AW's and EAW's 10 m; the held-out
    trials for collisions and goals.
    """
    plain = [r for r in rows if not r['guard'] and not r['current_mps'] and not r['noise']]
    out = []

    def claim(base, vessel, what, measured, holds):
        out.append({'base': base, 'vessel': vessel, 'claim': what, 'measured': measured,
                    'holds': bool(holds)})
    for base, vessel in dict.fromkeys((r['base'], r['vessel']) for r in plain):
        mine = [r for r in plain if (r['base'], r['vessel']) == (base, vessel)]
        nominal = {r['method']: r for r in mine if r['trial'] == 0}
        if set(PAPER_METHODS) <= set(nominal):
            x = {m: float(nominal[m]['max_cross_track_m']) for m in PAPER_METHODS}
            claim(base, vessel, 'nominal: XTE EAW < AW < unweighted',
                  f"{x['eaw']:.1f} / {x['aw']:.1f} / {x['unweighted']:.1f} m",
                  x['eaw'] < x['aw'] < x['unweighted'])
            e = {m: float(nominal[m]['max_heading_change_rad']) for m in PAPER_METHODS}
            claim(base, vessel, 'nominal: EAW needs the least effort',
                  f"unweighted / AW / EAW {e['unweighted']:.2f} / {e['aw']:.2f} / "
                  f"{e['eaw']:.2f} rad", e['eaw'] < min(e['aw'], e['unweighted']))
            d = {m: float(nominal[m]['min_obstacle_distance_m']) for m in PAPER_METHODS}
            claim(base, vessel, 'nominal: AW and EAW keep 10 m',
                  f"closest unweighted / AW / EAW {d['unweighted']:.1f} / {d['aw']:.1f} / "
                  f"{d['eaw']:.1f} m", min(d['aw'], d['eaw']) >= 10.0)
        for method in ('aw', 'eaw'):
            held = [r for r in mine if r['method'] == method and r['trial'] >= 1]
            if held:
                hit = sum(bool(r['collided']) for r in held)
                at = sum(bool(r['reached_goal']) for r in held)
                closest = min(float(r['min_obstacle_distance_m']) for r in held)
                claim(base, vessel, f'held-out trials: {method.upper()} never within 10 m, '
                      'at the goal', f'{hit} of {len(held)} within 10 m (closest '
                      f'{closest:.1f} m), {at} of {len(held)} at the goal',
                      hit == 0 and at == len(held))
    return out


def claims_markdown(table: Sequence[Dict[str, object]]) -> str:
    """Return the claims as a markdown table."""
    return ('| scenario | vessel | claim (paper) | measured | holds |\n|---|---|---|---|---|\n'
            + ''.join(f"| {c['base']} | {c['vessel']} | {c['claim']} | {c['measured']} | "
                      f"{'yes' if c['holds'] else '**no**'} |\n" for c in table))


def main(argv: Optional[List[str]] = None) -> int:
    """Run the conditions; print and write their summary; exit 2 on bad input."""
    p = argparse.ArgumentParser(prog='usv-sea', description=__doc__.split('\n')[1])
    p.add_argument('--vessels', default=','.join(sorted(CATALOG)),
                   help='vessel models, comma-separated (unicycle too)')
    p.add_argument('--scenarios', default='s1_n3,s2_n3', help='paper scenarios (or files)')
    p.add_argument('--currents', default='0.5', help='current speeds [m/s], comma-separated')
    p.add_argument('--sides', default='cross', help='cross, head, follow (comma-separated)')
    p.add_argument('--noise', default='on', help='off, on or off,on')
    p.add_argument('--methods', default='eaw',
                   help='unweighted, aw, eaw, sbmpc, vo (comma-separated)')
    p.add_argument('--guard', default='on', help='off, on or off,on')
    p.add_argument('--spacing', default='paper', choices=SPACINGS,
                   help="the team's spacing on a hull: paper (the scenario's d_ij), "
                        'turning (at least the tactical diameter plus the length), hulls '
                        '(d_ij between the hull circles) or equilibrium (one hull length of '
                        "water between the nearest at the field's rest)")
    p.add_argument('--team-radius', type=float, default=None, metavar='M',
                   help="the guard's gap to team mates' hulls [m] (default: "
                        "the hull's half length, at least "
                        f'{TEAM_RADIUS_M:g} on a hull, 0 on the unicycle; 0: off)')
    p.add_argument('--lookahead', type=float, default=None, metavar='TR',
                   help="the followers' spacing look-ahead in t_r (default: "
                        f'{SPACING_LOOKAHEAD_TR:g} on a hull, 0 on the unicycle; 0: the '
                        "paper's Eq. (5) on the present distance)")
    p.add_argument('--drift-window', type=float, default=None, metavar='S',
                   help='the window of the own drift estimate [s] (default: '
                        f'{DRIFT_WINDOW_S:g} on a hull or in a current, 0 on the unicycle in '
                        'still water; 0: predictions along heading at the log speed)')
    p.add_argument('--radar-range', type=float, default=None, metavar='M',
                   help="the radar's range and the guard's look-out [m] (default: "
                        f'{RADAR_RANGE_M:g} on a hull of {SHIP_LENGTH_M:g} m or longer, the '
                        "scenario's d otherwise; 0: d)")
    p.add_argument('--tracker', default=None, metavar='cubic|kf|imm',
                   help="the guidance's prediction model (default: "
                        f"{NOISY_TRACKER} with noise on, the scenario's cubic otherwise)")
    p.add_argument('--land-check', default='off', metavar='off|on',
                   help='on a hull, the guard judges every command against land over a '
                        'quarter turn (default off)')
    p.add_argument('--trials', type=int, default=8, help='held-out trials (1, 2, ...)')
    p.add_argument('--nominal', action='store_true', help='also the nominal trial 0')
    p.add_argument('--seed', type=int, default=SEED, help="the trials' seed S")
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1))
    p.add_argument('--out', default='out/sea', help='output folder')
    p.add_argument('--json', action='store_true', help='print the summary as JSON')
    args = p.parse_args(argv)
    try:
        vessels = _names(args.vessels, [UNICYCLE] + sorted(CATALOG), 'vessel')
        methods = _names(args.methods, METHODS, 'method')
        sides = _names(args.sides, tuple(SIDES), 'side')
        noises, guards = _switch(args.noise, '--noise'), _switch(args.guard, '--guard')
        if len(land_checks := _switch(args.land_check, '--land-check')) != 1:
            raise ValueError(f'--land-check: off or on, got {args.land_check}')
        currents = [float(c) for c in args.currents.split(',')]
        if any(not 0.0 <= c <= 5.0 for c in currents):
            raise ValueError(f'--currents: each in [0, 5] m/s, got {args.currents}')
        for flag in ('--team-radius', '--lookahead', '--drift-window', '--radar-range'):
            value = getattr(args, flag[2:].replace('-', '_'))
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{flag}: a finite number >= 0, got {value}')
        if args.tracker is not None and args.tracker not in ('cubic',) + TRACKERS:
            raise ValueError(f'unknown tracker {args.tracker}; known: '
                             + ', '.join(('cubic',) + TRACKERS))
        if args.trials < 1:
            raise ValueError(f'--trials: at least 1, got {args.trials}')
        bases = [load_scenario(s.strip()) for s in args.scenarios.split(',') if s.strip()]
    except (ValueError, ScenarioError) as exc:
        print(f'usv-sea: {exc}', file=sys.stderr)
        return 2
    conditions, payloads, seen = [], [], []
    for base in bases:
        for vessel in vessels:
            for c in currents:
                for side in (sides if c else sides[:1]):
                    for noise in noises:
                        sc = sea_scenario(base, vessel, c, side, noise, args.spacing,
                                          args.team_radius, args.lookahead,
                                          args.drift_window, args.radar_range,
                                          args.tracker, land_checks[0])
                        j = _same_as(sc, seen)
                        if j is None:
                            j = len(payloads)
                            payloads.append(make_payload(sc))
                            seen.append((sc, j))
                        else:
                            print(f'usv-sea: {sc.name} is {payloads[j].scenario.name} (the '
                                  'scenarios differ only in what the vessel sets): its runs '
                                  'are run once', file=sys.stderr)
                        conditions.append(((base.name, vessel, c, side if c else '', noise), j))
    specs, keys = [], []
    for k in range(len(payloads)):
        for method in methods:
            for guard in guards:
                for trial in range(0 if args.nominal else 1, args.trials + 1):
                    specs.append(RunSpec(k, method, trial, args.seed, guard=guard))
                    keys.append((k, method, guard))
    executor = make_executor(args.jobs, None)
    print(f'usv-sea: {len(conditions)} conditions x {len(methods) * len(guards)} methods, '
          f'{len(specs)} runs on {executor.describe()}', file=sys.stderr)
    progress, rows = Progress(len(specs)), []
    for i, row, _ in executor.run(payloads, specs):
        k, method, guard = keys[i]
        for (base, vessel, c, side, noise), j in conditions:
            if j == k:
                rows.append(dict(row, base=base, vessel=vessel, current_mps=c, side=side,
                                 noise=noise, method=method, guard=guard))
        progress.tick()
    progress.close()
    executor.close()
    conditions = [key for key, _ in conditions]
    order = {key: n for n, key in enumerate(conditions)}
    rows.sort(key=lambda r: (order[(r['base'], r['vessel'], r['current_mps'], r['side'],
                                    r['noise'])], METHODS.index(r['method']), r['guard'],
                             r['trial']))
    summary = summarize(rows)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'rows.jsonl'), 'w', encoding='utf-8') as f:
        for r in rows:
            f.write(json.dumps(r) + '\n')
    with open(os.path.join(args.out, 'summary.md'), 'w', encoding='utf-8') as f:
        f.write(markdown(summary))
    table = claims(rows)
    if table:
        with open(os.path.join(args.out, 'claims.md'), 'w', encoding='utf-8') as f:
            f.write(claims_markdown(table))
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        for s in summary:
            print(line_of(s))
    return 0


if __name__ == '__main__':
    sys.exit(main())
