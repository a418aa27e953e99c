#!/usr/bin/env python3
"""
Generate the encounter set with DNV's trafficgen from the baseline inputs.

    python scripts/make_encounter_set.py [--inputs data/encounters/dnv_baseline/inputs.json]
                                         [--out data/encounters/dnv_baseline/situations]
                                         [--seed 0]

The inputs are the 55 baseline situations of trafficgen's standard ship encounter set (own
ship, 1-3 encounters each with type, relative bearing beta, relative speed and vector time)
and the own and target ships' static data, in trafficgen's own models (``SituationInput``,
``ShipStatic``); trafficgen 0.9.1 (pinned) generates each situation with its default
encounter settings and writes ``traffic_situation_NN.json`` in its own schema. trafficgen
draws from Python's ``random`` (which target ship, what is not given): seeded here, so the
set is reproducible. Licence: data/encounters/dnv_baseline/LICENSE (MIT, DNV).

    python scripts/make_encounter_set.py --fresh --seed SEED --out OUT

draws a fresh set like DNV's instead, for development and for checks on situations never
run before: the same 55 situations and encounter types, each encounter with only its type
and a vector time drawn uniformly from 10-25 minutes (``FRESH_VECTOR_TIME_MIN``; DNV's:
10-30, mostly 10-25), so that trafficgen draws the relative bearing, the relative speed and
the target ship afresh within its settings. trafficgen may find no target ship for a drawn
encounter (it prints the count, "N target ships of 140 asked"); a situation left with none at
all, which ``usv-encounters`` refuses, is drawn again with new vector times from the same
seeded stream, up to ``FRESH_REDRAWS`` times (the others are kept as trafficgen made them, so
a set without such a situation is the one drawn before the redraw existed). ``usv-encounters
run OUT`` runs it. trafficgen (``pip install trafficgen==0.9.1``) is not a dependency of the
packages.
"""

import argparse
from importlib import resources
import json
import logging
import os
from pathlib import Path
import random

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FRESH_VECTOR_TIME_MIN = (10, 25)
"""The vector times of a fresh set are drawn from these whole minutes (both included)."""
FRESH_REDRAWS = 10
"""How many times a fresh situation without any target ship is drawn again."""


def _draw(situation: dict, rng: random.Random) -> list:
    """Return a situation's encounters with their type only and a vector time drawn."""
    return [{'desiredEncounterType': e['desiredEncounterType'],
             'vectorTime': float(rng.randint(*FRESH_VECTOR_TIME_MIN))}
            for e in situation['encounters']]


def fresh(doc: dict, seed: int) -> dict:
    """Return the inputs ``doc`` with each encounter's type only and a vector time drawn."""
    rng = random.Random(seed + 1)
    out = dict(doc, situations=[])
    for s in doc['situations']:
        out['situations'].append(dict(s, encounters=_draw(s, rng),
                                      description=f"{s['title']} (fresh, seed {seed})"))
    return out


def main() -> None:
    """Generate and write the set."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    data = os.path.join(ROOT, 'data', 'encounters', 'dnv_baseline')
    p.add_argument('--inputs', default=os.path.join(data, 'inputs.json'))
    p.add_argument('--out', default=os.path.join(data, 'situations'))
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--fresh', action='store_true',
                   help="draw a fresh set like DNV's (see the module docstring); needs --out")
    args = p.parse_args()
    if args.fresh and args.out == p.get_default('out'):
        p.error('--fresh writes a set of its own: give --out (not the committed set)')
    logging.disable(logging.INFO)
    from trafficgen.ship_traffic_generator import generate_traffic_situations
    from trafficgen.types import ShipStatic, SituationInput
    from trafficgen.write_traffic_situation_to_file import write_traffic_situations_to_json_file

    doc = json.load(open(args.inputs, encoding='utf-8'))
    if args.fresh:
        doc = fresh(doc, args.seed)

    def situation(s: dict, encounters: list) -> SituationInput:
        return SituationInput.model_validate({
            'title': s['title'],
            'description': s.get('description', f"{s['title']} ({s['file']})"),
            'ownShip': doc['ownShip'], 'encounters': encounters})
    own = ShipStatic.model_validate(doc['ownShipStatic'])
    targets = [ShipStatic.model_validate(t) for t in doc['targetShipsStatic']]
    settings = Path(str(resources.files('trafficgen') / 'settings' / 'encounter_settings.json'))
    random.seed(args.seed)
    out = generate_traffic_situations(
        [situation(s, s['encounters']) for s in doc['situations']], own, targets, settings)
    rng = random.Random(args.seed + 2)
    for i, s in enumerate(doc['situations'] if args.fresh else ()):
        for _ in range(FRESH_REDRAWS):
            if out[i].target_ships:
                break
            print(f'situation {i + 1:02d}: no target ship; drawn again')
            out[i] = generate_traffic_situations(
                [situation(s, _draw(s, rng))], own, targets, settings)[0]
        if not out[i].target_ships:
            raise SystemExit(f'situation {i + 1:02d}: no target ship in {FRESH_REDRAWS + 1} '
                             'draws; try another --seed')
    Path(args.out).mkdir(parents=True, exist_ok=True)
    for f in Path(args.out).glob('traffic_situation_*.json'):
        f.unlink()
    write_traffic_situations_to_json_file(out, Path(args.out))
    n_ts = sum(len(s.target_ships or []) for s in out)
    want = sum(len(s['encounters']) for s in doc['situations'])
    print(f'{len(out)} situations, {n_ts} target ships of {want} asked -> {args.out}')


if __name__ == '__main__':
    main()
