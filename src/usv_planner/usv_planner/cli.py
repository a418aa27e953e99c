"""
``usv-plan``: plan waypoints on a harbor map from the command line.

    usv-plan --map MAP.yaml --start X,Y --goal X,Y [--safety-distance 72] [--max-spacing M]
             [--search jps|astar] [--export-free-mask FILE.npy] [--json]

With ``--json`` one JSON object goes to stdout: ``waypoints`` ([[x, y], ...] in metres, map
frame), ``path_length_m``, ``grid_cost_m``, ``expanded`` (JPS: jump points, A*: cells),
``search_s`` (the search alone), ``clearance_s`` (the safety-distance mask), ``tables_s``
(JPS's jump tables), ``plan_time_s`` (the total, from a cold start; ``search_time_s`` is kept
as an alias of ``search_s``). Bad input (unreadable map, a start or goal off the map, on land or
inside the safety distance, no path) prints one line on stderr and exits 2.
"""

import argparse
import json
import math
import sys
from typing import List, Optional, Tuple

import numpy as np
from usv_planner.map_io import load_map, MapError
from usv_planner.maps import DEFAULT_MAP
from usv_planner.planner import Planner, PlannerConfig, PlanningError, SEARCHES


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like every other bad input
        print(f'usv-plan: error: {message}', file=sys.stderr)
        sys.exit(2)


def _point(text: str) -> Tuple[float, float]:
    parts = text.split(',')
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f'expected X,Y in metres, got {text!r}')
    try:
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected X,Y in metres, got {text!r}') from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f'expected finite X,Y, got {text!r}')
    return x, y


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f'expected a finite number >= 0, got {text!r}')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``usv-plan``."""
    p = _ArgumentParser(prog='usv-plan', description=__doc__.split('\n\n')[0].split(': ')[1])
    p.add_argument('--map', default=DEFAULT_MAP,
                   help='nav2 map YAML (default: the shipped Port of Los Angeles map)')
    p.add_argument('--start', type=_point, required=True, help='start X,Y [m], map frame')
    p.add_argument('--goal', type=_point, required=True, help='goal X,Y [m], map frame')
    p.add_argument('--safety-distance', type=_non_negative, default=72.0,
                   help='safety circle radius d_s [m] (default 72, the paper)')
    p.add_argument('--max-spacing', type=_non_negative, default=0.0,
                   help='split waypoint segments longer than this [m] (0: off)')
    p.add_argument('--search', choices=SEARCHES, default='jps',
                   help='jps (jump point search, default) or astar (the reference A*)')
    p.add_argument('--export-free-mask', metavar='FILE.npy',
                   help='save the traversable mask (bool, row 0 = image bottom)')
    p.add_argument('--json', action='store_true', help='print one JSON object on stdout')
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-plan``; returns the exit status (0, or 2 on bad input)."""
    args = build_parser().parse_args(argv)
    try:
        harbor = load_map(args.map)
        config = PlannerConfig(args.safety_distance, args.max_spacing, args.search)
        planner = Planner(harbor)
        if args.export_free_mask:  # before planning: the mask helps to see why a plan fails
            np.save(args.export_free_mask, planner.mask(config.safety_distance_m))
            planner = Planner(harbor)  # the plan's times stay those of a cold start
        plan = planner.plan(args.start, args.goal, config)
    except (MapError, PlanningError, ValueError, OSError) as exc:
        print(f'usv-plan: error: {exc}', file=sys.stderr)
        return 2
    try:
        _print(args, config, plan)
    except BrokenPipeError:  # `usv-plan ... | head`: the reader is gone, nothing is wrong
        sys.stderr.close()
    return 0


def _print(args: argparse.Namespace, config: PlannerConfig, plan) -> None:
    if args.json:
        print(json.dumps({
            'waypoints': [[x, y] for x, y in plan.waypoints],
            'path_length_m': plan.path_length_m, 'grid_cost_m': plan.grid_cost_m,
            'expanded': plan.expanded, 'search': config.search,
            'search_s': plan.search_time_s, 'clearance_s': plan.clearance_time_s,
            'tables_s': plan.tables_time_s, 'plan_time_s': plan.plan_time_s,
            'search_time_s': plan.search_time_s}))
    else:
        print(f'{len(plan.waypoints)} waypoints, path {plan.path_length_m:.1f} m, grid cost '
              f'{plan.grid_cost_m:.1f} m, {plan.expanded} expanded ({config.search}), '
              f'{plan.plan_time_s:.3f} s (search {plan.search_time_s:.4f} s)')
        for x, y in plan.waypoints:
            print(f'{x:.2f},{y:.2f}')
        sys.stdout.flush()


if __name__ == '__main__':
    sys.exit(main())
