"""The ``usv-encounters`` command: import trafficgen situations, run them, score them."""

import argparse
import csv
import json
import multiprocessing
import os
import sys
from typing import Any, Dict, List, Optional

from usv_guidance.params import METHODS, PAPER_METHODS
from usv_sim.lab.cluster.executors import ClusterError, make_executor
from usv_sim.lab.cluster.runs import make_payload, RunSpec
from usv_sim.lab.encounters.build import TeamOptions, write_scenario
from usv_sim.lab.encounters.colregs import route_costs, scorecard
from usv_sim.lab.encounters.importer import EncounterError, load_situation, situation_files
from usv_sim.lab.encounters.report import situation_figure, summary_tables
from usv_sim.lab.progress import Progress
from usv_sim.record.rows import json_value, KEY_FIELDS
from usv_sim.record.traces import scenario_meta, trace_name, write_trace
from usv_sim.sim.scenario import load_scenario, read_yaml, ScenarioError

USAGE = """\
usv-encounters import SITUATION.json|DIR --out DIR [team options]
usv-encounters run SITUATION.json|DIR [--methods unweighted,aw,eaw] [--guard] [--colregs]
               [--jobs J | --scheduler ADDRESS] --out DIR [--no-figures] [--traces]
               [team options]

import: each trafficgen situation file (trafficgen 0.9's schema, read with trafficgen's own
models) becomes a scenario DIR/<name>.yaml and its route DIR/<name>.path.json: open water,
the own ship's route as the team's path (leader at the own ship, followers in a wedge, the
leader cruising at the own ship's speed), each target ship a straight, constant-speed
obstacle with the circle around its hull (half its diagonal), positions projected to a local
azimuthal-equidistant frame (pyproj) about the own ship's start. run: imports JSON inputs
into DIR/scenarios (or takes imported YAML scenarios), runs every situation with every method
(locally or on a Dask cluster), and writes DIR/runs.csv|json (usv-batch's rows, plus
time_lost_s and distance_lost_m), DIR/scorecard.csv|json (a row per situation, method and
target ship: encounter type, CPA, TCPA, alteration, COLREGs verdicts; see
usv_sim.lab.encounters.colregs), DIR/summary.md and DIR/figures/<name>.png; with --traces
DIR/traces/<name>-<method>.csv|json (a row per tick and vessel in the local frame; the frame's
origin, hulls and encounter types).
"""


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        print(f'usv-encounters: error: {message}', file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``usv-encounters``."""
    p = _ArgumentParser(prog='usv-encounters', description=USAGE,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('command', choices=('import', 'run'))
    p.add_argument('input', help='a trafficgen situation file, or a folder of them (or, for '
                   'run, of imported scenarios)')
    p.add_argument('--out', required=True, help='output folder')
    p.add_argument('--methods', default=','.join(PAPER_METHODS))
    p.add_argument('--guard', action='store_true', help='the safety guard on for every method')
    p.add_argument('--colregs', action='store_true',
                   help='the rule-aware mode on for every method (guidance.colregs)')
    p.add_argument('--jobs', type=int, default=max(1, os.cpu_count() or 1))
    p.add_argument('--scheduler', default=None, metavar='ADDRESS')
    p.add_argument('--no-figures', action='store_true')
    p.add_argument('--traces', action='store_true',
                   help="run: write every run's trajectories to DIR/traces/<situation>-"
                        '<method>.csv and .json (usv_sim.record.traces)')
    d = TeamOptions()
    p.add_argument('--team-size', type=int, default=d.n, help=f'USVs (default {d.n})')
    p.add_argument('--t-r', type=float, default=d.t_r_s, help=f't_r [s] (default {d.t_r_s})')
    p.add_argument('--usv-length', type=float, default=d.usv_length_m)
    p.add_argument('--usv-width', type=float, default=d.usv_width_m)
    p.add_argument('--lead', type=float, default=d.lead_s,
                   help=f'the run starts this long before the first planned CPA [s] '
                        f'(default {d.lead_s:g})')
    p.add_argument('--target-behavior', default=d.behavior,
                   choices=('straight', 'erratic', 'swerve', 'zigzag'),
                   help='the target ships: straight (default, as trafficgen means it) or a '
                        'behaviour of the erratic family, triggered at the field of view')
    p.add_argument('--tail', type=float, default=d.tail_s,
                   help=f'the route ends this long after the last [s] (default {d.tail_s:g})')
    p.add_argument('--ais-range', type=float, default=d.ais_range_m,
                   help='AIS reports of every target within this range [m] (default '
                        f'{d.ais_range_m:g}, 3 nautical miles; 0: only the detection within d)')
    return p


def _fail(message: str) -> int:
    print(f'usv-encounters: error: {message}', file=sys.stderr)
    return 2


def import_situations(inputs: List[str], out_dir: str, opts: TeamOptions) -> List[str]:
    """Read every situation first (so a bad one writes nothing), then write the scenarios."""
    situations = [load_situation(f) for f in inputs]
    return [write_scenario(s, out_dir, opts) for s in situations]


def _scenarios(args: argparse.Namespace, opts: TeamOptions) -> List[str]:
    if not os.path.exists(args.input):
        raise EncounterError(f'{args.input}: no such file or folder of situations')
    json_in = [f for f in situation_files(args.input) if f.endswith('.json')]
    if json_in:
        return import_situations(json_in, os.path.join(args.out, 'scenarios'), opts)
    if os.path.isdir(args.input):
        yamls = sorted(os.path.join(args.input, f) for f in os.listdir(args.input)
                       if f.endswith('.yaml'))
    else:
        yamls = [args.input] if args.input.endswith(('.yaml', '.yml')) else []
    if not yamls:
        raise EncounterError(f'{args.input}: no situation (*.json) or imported scenario '
                             '(*.yaml) files')
    return yamls


def _figure(task) -> str:
    return situation_figure(*task)


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-encounters``; exit 0, or 2 on bad input."""
    args = build_parser().parse_args(argv)
    methods = [m.strip() for m in args.methods.split(',') if m.strip()]
    if not methods or any(m not in METHODS for m in methods):
        return _fail(f'--methods: choose from {", ".join(METHODS)}, got {args.methods!r}')
    if args.jobs < 1 or args.team_size < 1 or args.t_r <= 0 or args.lead < 0 or args.tail < 0 \
            or not args.ais_range >= 0:
        return _fail('--jobs and --team-size must be >= 1, --t-r > 0, --lead, --tail and '
                     '--ais-range >= 0')
    opts = TeamOptions(args.team_size, args.t_r, args.usv_length, args.usv_width, args.lead,
                       args.tail, behavior=args.target_behavior, ais_range_m=args.ais_range)
    try:
        if args.command == 'import':
            files = situation_files(args.input)
            if not os.path.exists(args.input) or not files:
                return _fail(f'{args.input}: no such file or folder of situations')
            written = import_situations(files, args.out, opts)
            print(f'{len(written)} scenarios -> {args.out}', file=sys.stderr)
            return 0
        paths = _scenarios(args, opts)
        scenarios = [load_scenario(p) for p in paths]
        docs = [read_yaml(p) or {} for p in paths]
        for p, doc in zip(paths, docs):
            meta = doc.get('encounter')
            if not isinstance(meta, dict) or 'types' not in meta:
                return _fail(f"{p}: key 'encounter': missing: not a scenario imported by "
                             'usv-encounters')
        payloads = [make_payload(sc) for sc in scenarios]
        executor = make_executor(args.jobs, args.scheduler)
    except (EncounterError, ScenarioError, ClusterError) as exc:
        return _fail(str(exc))
    specs = [RunSpec(k, m, 0, None, True, False, True if args.guard else None,
                     (('colregs', True),) if args.colregs else ())
             for k in range(len(scenarios)) for m in methods]
    progress = Progress(len(specs))
    results: Dict[int, Any] = {}
    try:
        for i, row, arrays in executor.run(payloads, specs):
            results[i] = (row, arrays)
            progress.tick()
    except KeyboardInterrupt:
        print('\nusv-encounters: interrupted', file=sys.stderr)
        return 130
    finally:
        progress.close()
        executor.close()
    rows, cards, figures = [], [], []
    for k, (sc, doc) in enumerate(zip(scenarios, docs)):
        meta = doc['encounter']
        leader = list(sc.usv_ids).index(sc.leader_id)
        usv_hulls = [u.hull_radius_m for u in sc.usvs]
        target_hulls = [o.hull_radius_m for o in sc.obstacles]
        lim = sc.limits(sc.leader_id)
        cruise = sc.guidance.leader_speed_ratio * lim.v_max_mps
        per_method, per_cards = {}, {}
        for j, m in enumerate(methods):
            row, arrays = results[k * len(methods) + j]
            route = arrays['path']
            row = dict(row, title=meta.get('title', ''), **route_costs(
                arrays, leader, route, cruise, float(row['time_to_goal_s']),
                sc.guidance.acceptance_radius_m))
            rows.append(row)
            c = scorecard(arrays, usv_hulls, target_hulls, meta['types'], leader, route,
                          max(sc.guidance.fov_radius_m, sc.sensing.ais_range_m), lim.t_r_s,
                          cruise, sc.guidance.collision_distance_m)
            for card in c:
                card.update({'situation': sc.name, 'title': meta.get('title', ''),
                             'method': m, 'guard': row['guard'], 'colregs': row['colregs'],
                             'planned_cpa_m': meta['planned_cpa_m'][card['target'] - 1],
                             'planned_tcpa_s': meta['planned_tcpa_s'][card['target'] - 1]})
            cards += c
            per_method[m], per_cards[m] = arrays, c
            if args.traces:
                write_trace(os.path.join(args.out, 'traces'), trace_name(sc.name, m), arrays,
                            sc.usv_ids, [o.config.obstacle_id for o in sc.obstacles],
                            scenario_meta(sc, m, None, meta.get('origin_lat_lon'),
                                          meta['types'], guard=row['guard'],
                                          title=meta.get('title', '')))
        names = [o.get('name', '') for o in doc.get('obstacles', [])]
        figures.append((os.path.join(args.out, 'figures', f'{sc.name}.png'),
                        f"{sc.name}: {meta.get('title', '')}", per_method, per_cards,
                        usv_hulls, target_hulls, names))
    os.makedirs(args.out, exist_ok=True)
    fields = list(KEY_FIELDS) + ['title'] + [f for f in rows[0] if f not in KEY_FIELDS
                                             and f != 'title']
    for name, data, cols in (('runs', rows, fields), ('scorecard', cards, _CARD_FIELDS)):
        with open(os.path.join(args.out, f'{name}.csv'), 'w', newline='', encoding='utf-8') as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            for r in data:
                w.writerow({c: r.get(c) for c in cols})
        with open(os.path.join(args.out, f'{name}.json'), 'w', encoding='utf-8') as f:
            json.dump([{c: json_value(r.get(c)) for c in cols} for r in data], f, indent=1)
    margin = scenarios[0].guidance.collision_distance_m
    with open(os.path.join(args.out, 'summary.md'), 'w', encoding='utf-8') as f:
        f.write(f'# usv-encounters: {len(scenarios)} situations x {", ".join(methods)}'
                f'{" (guard on)" if args.guard else ""}'
                f'{" (rule-aware mode on)" if args.colregs else ""}\n\n')
        f.write(summary_tables(cards, rows, methods, margin))
    if not args.no_figures:
        os.makedirs(os.path.join(args.out, 'figures'), exist_ok=True)
        if args.jobs > 1 and len(figures) > 1:
            with multiprocessing.get_context('fork').Pool(min(args.jobs, len(figures))) as p:
                p.map(_figure, figures)
        else:
            for t in figures:
                _figure(t)
    clear = sum(not c['clear'] for c in cards)
    print(f'{len(rows)} runs, {len(cards)} encounters ({clear} with hulls closer than '
          f'{margin:g} m) -> {args.out}/runs.csv, scorecard.csv, summary.md', file=sys.stderr)
    return 0


_CARD_FIELDS = ['situation', 'title', 'method', 'guard', 'colregs', 'target', 'type',
                'planned_cpa_m', 'planned_tcpa_s', 'cpa_m', 'tcpa_s', 'detected_s', 'onset_s',
                'onset_before_cpa_s', 'onset_range_m', 'onset_tcpa_s', 'alteration_deg',
                'min_speed_ratio', 'relative_bearing_deg', 'readable', 'readable_15', 'early',
                'passed_astern', 'clear', 'returned_s', 'max_swing_deg', 'gave_way',
                'stood_on', 'stand_on_faults', 'excused_by']


if __name__ == '__main__':
    sys.exit(main())
