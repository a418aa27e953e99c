"""
``usv-params``: write the ROS parameter files of every node of a scenario's graph.

    usv-params SCENARIO --out DIR [--method eaw] [--trial 0] [--seed S] [--family] [--guard]
               [--colregs]
               [--params FILE]

Writes ``DIR/planner.yaml``, ``DIR/sim.yaml`` and ``DIR/guidance_<i>.yaml`` (one per USV, the
scenario's guidance parameters, t_r and v_max, the guard's and the methods' tunables and the
hull clearance per obstacle and per team mate), and prints the USV ids on stdout, one per
line, for ``scripts/demo.sh``. The values come from the very scenario object the batch runner
uses, so the graph and a batch run are configured alike. ``--params FILE`` applies a parameter
file (``usv-tune``'s) over the scenario's guidance parameters, for every node (the simulator
gets its path as ``params_file``: it shares the sensing radius).
"""

import argparse
from dataclasses import asdict, replace
import os
import sys
from typing import List, Optional

from usv_guidance.params import METHODS
from usv_msgs_py.domain import format_clearance
from usv_sim.sim.runner import check_scenario
from usv_sim.sim.scenario import (apply_params, load_params_file, load_scenario, Scenario,
                                  ScenarioError)
from usv_sim.sim.scenario.params_file import GROUPS
import yaml


def node_parameters(scenario: Scenario, method: str, trial: int,
                    seed: Optional[int], family: bool = False,
                    guard: Optional[bool] = None, params_file: Optional[str] = None) -> dict:
    """
    Return {file stem: {node: {'ros__parameters': {...}}}} for the scenario's graph.

    :param family: the trial draws from the obstacles' erratic families.
    :param guard: the safety guard on or off (None: the scenario's ``guard`` key).
    :param params_file: the parameter file already applied to ``scenario``, for the simulator.
    """
    common = {'use_sim_time': True}
    out = {
        'planner': {'/planner_node': {'ros__parameters': {
            **common, 'map_yaml': scenario.map_yaml, 'start': list(scenario.start),
            'goal': list(scenario.goal), 'safety_distance_m': scenario.safety_distance_m,
            'max_waypoint_spacing_m': scenario.max_spacing_m}}},
        'sim': {'/sim_node': {'ros__parameters': {
            'scenario': scenario.source, 'method': method, 'trial': trial,
            'seed': -1 if seed is None else seed, 'family': bool(family),
            'params_file': params_file or ''}}},
    }
    team = list(scenario.usv_ids)
    guidance = {k: (float(v) if isinstance(v, float) else v)
                for k, v in asdict(scenario.guidance).items()}
    guidance['guard'] = bool(scenario.guard if guard is None else guard)
    for group, (attr, _) in GROUPS.items():
        guidance.update({f'{group}.{k}': (float(v) if isinstance(v, float) else (
            [float(x) for x in v] if isinstance(v, tuple) else v))
            for k, v in asdict(getattr(scenario, attr)).items()})
    for u in scenario.usvs:
        out[f'guidance_{u.usv_id}'] = {f'/usv_{u.usv_id}/guidance_node': {'ros__parameters': {
            **common, 'usv_id': u.usv_id, 'leader_id': scenario.leader_id, 'team': team,
            'method': method, 't_r_s': u.limits.t_r_s, 'v_max_mps': u.limits.v_max_mps,
            'dt_s': scenario.dt_s, 'map_yaml': scenario.map_yaml,
            'clearance_m': format_clearance(scenario.clearance(u.usv_id)),
            'team_clearance_m': format_clearance(scenario.team_clearance(u.usv_id)),
            **guidance}}}
    return out


def main(argv: Optional[List[str]] = None) -> int:
    """Write the parameter files; exit 2 on a bad scenario."""
    p = argparse.ArgumentParser(prog='usv-params', description=__doc__.split('\n\n')[0])
    p.add_argument('scenario')
    p.add_argument('--out', required=True)
    p.add_argument('--method', default=None, choices=METHODS)
    p.add_argument('--trial', type=int, default=0)
    p.add_argument('--seed', type=int, default=None)
    p.add_argument('--family', action='store_true',
                   help='trials >= 1 draw from the erratic family')
    p.add_argument('--guard', action='store_true', help='turn the safety guard on')
    p.add_argument('--colregs', action='store_true',
                   help='turn the rule-aware mode on (the guidance parameter colregs)')
    p.add_argument('--params', default=None, metavar='FILE',
                   help="parameter file applied over the scenario's guidance parameters")
    args = p.parse_args(argv)
    params_file = os.path.abspath(args.params) if args.params else None
    try:
        scenario = load_scenario(args.scenario)
        if params_file:
            scenario = apply_params(scenario, load_params_file(params_file))
        if args.colregs:
            scenario = replace(scenario, guidance=replace(scenario.guidance, colregs=True))
        check_scenario(scenario)
        if scenario.map_yaml is None:
            raise ScenarioError(f"{scenario.source}: key 'map': open water (map: null) does "
                                'not run on the ROS graph yet (planner_node and guidance_node '
                                'load a map): run it with usv-batch or usv-encounters')
    except ScenarioError as exc:
        print(f'usv-params: error: {exc}', file=sys.stderr)
        return 2
    method = args.method or scenario.method
    os.makedirs(args.out, exist_ok=True)
    params = node_parameters(scenario, method, args.trial, args.seed, args.family,
                             True if args.guard else None, params_file)
    for stem, doc in params.items():
        with open(os.path.join(args.out, f'{stem}.yaml'), 'w', encoding='utf-8') as f:
            yaml.safe_dump(doc, f, sort_keys=False)
    for i in scenario.usv_ids:
        print(i)
    return 0


if __name__ == '__main__':
    sys.exit(main())
