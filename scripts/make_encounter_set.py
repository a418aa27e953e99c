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
"""

import argparse
from importlib import resources
import json
import logging
import os
from pathlib import Path
import random

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> None:
    """Generate and write the set."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--inputs', default=os.path.join(ROOT, 'data/encounters/dnv_baseline/inputs.json'))
    p.add_argument('--out', default=os.path.join(ROOT, 'data/encounters/dnv_baseline/situations'))
    p.add_argument('--seed', type=int, default=0)
    args = p.parse_args()
    logging.disable(logging.INFO)
    from trafficgen.ship_traffic_generator import generate_traffic_situations
    from trafficgen.types import ShipStatic, SituationInput
    from trafficgen.write_traffic_situation_to_file import write_traffic_situations_to_json_file

    doc = json.load(open(args.inputs, encoding='utf-8'))
    situations = [SituationInput.model_validate({
        'title': s['title'], 'description': f"{s['title']} ({s['file']})",
        'ownShip': doc['ownShip'], 'encounters': s['encounters']}) for s in doc['situations']]
    own = ShipStatic.model_validate(doc['ownShipStatic'])
    targets = [ShipStatic.model_validate(t) for t in doc['targetShipsStatic']]
    settings = Path(str(resources.files('trafficgen') / 'settings' / 'encounter_settings.json'))
    random.seed(args.seed)
    out = generate_traffic_situations(situations, own, targets, settings)
    for f in Path(args.out).glob('traffic_situation_*.json'):
        f.unlink()
    write_traffic_situations_to_json_file(out, Path(args.out))
    n_ts = sum(len(s.target_ships or []) for s in out)
    want = sum(len(s['encounters']) for s in doc['situations'])
    print(f'{len(out)} situations, {n_ts} target ships of {want} asked -> {args.out}')


if __name__ == '__main__':
    main()
