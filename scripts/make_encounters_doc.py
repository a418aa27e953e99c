#!/usr/bin/env python3
"""
Write docs/ENCOUNTERS.md from runs of DNV's standard encounter set.

    python scripts/make_encounters_doc.py [--jobs 2] [--out out/encounters] [--reuse]

Runs ``usv-encounters run`` on data/encounters/dnv_baseline/situations with the three methods,
without and with the safety guard, each without and with the rule-aware mode (``--colregs``),
and writes the tables of the four runs, what they say (computed from the numbers, not written
by hand) and figures into docs/.
"""

import argparse
import json
import math
import os
import shutil
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SET = os.path.join(ROOT, 'data', 'encounters', 'dnv_baseline', 'situations')
METHODS = ('unweighted', 'aw', 'eaw')
FIGS = ('traffic_situation_01', 'traffic_situation_12')


def _run(out: str, jobs: int, guard: bool, colregs: bool = False) -> None:
    cmd = ['usv-encounters', 'run', SET, '--jobs', str(jobs), '--out', out]
    subprocess.run(cmd + (['--guard'] if guard else []) + (['--colregs'] if colregs else []),
                   check=True)


def _load(out: str):
    return (json.load(open(os.path.join(out, 'scorecard.json'))),
            json.load(open(os.path.join(out, 'runs.json'))))


def _table(out: str) -> str:
    text = open(os.path.join(out, 'summary.md'), encoding='utf-8').read()
    return text.split('\n', 2)[2].strip()


def _observations(cards, runs, label: str):
    lines = []
    for m in METHODS:
        c = [x for x in cards if x['method'] == m]
        r = [x for x in runs if x['method'] == m]
        close = sum(not x['clear'] for x in c)
        sit = sum(bool(x['collided']) for x in r)
        give = [x for x in c if x['gave_way'] is not None]
        stand = [x for x in c if x['stood_on'] is not None]
        lost = [x['time_lost_s'] for x in r if x['time_lost_s'] is not None
                and math.isfinite(x['time_lost_s'])]
        lines.append(
            f'- {label}, **{m}**: hulls closer than the 10 m margin in {close} of {len(c)} '
            f'encounters ({sit} of {len(r)} situations); the give-way rules kept in '
            f'{sum(bool(x["gave_way"]) for x in give)} of {len(give)} give-way encounters, '
            f'stand-on in {sum(bool(x["stood_on"]) for x in stand)} of {len(stand)} '
            f'({sum(bool(x["stood_on"]) or x.get("excused_by") is not None for x in stand)} '
            'with those whose turn was made for another ship, Rule 2(b)); a '
            f'closest approach of {min(x["cpa_m"] for x in c):.1f} m at worst; '
            f'{sum(bool(x["reached_goal"]) for x in r)} of {len(r)} leaders at the goal in '
            f'time; {sum(lost) / max(1, len(lost)):.0f} s lost on average.')
    return lines


def _share(cards, method, kind, key) -> str:
    rows = [c for c in cards if c['method'] == method and c['type'] == kind]
    return f'{sum(bool(key(c)) for c in rows)}/{len(rows)}'


def _mode_findings(pc, pr, rc, rr) -> str:
    """Return what the rule-aware mode changed (guard off), computed from the tables."""
    lines = []
    for m in METHODS:
        def kept(cards, key, kinds):
            rows = [c for c in cards if c['method'] == m and c[key] is not None
                    and c['type'] in kinds]
            if key == 'stood_on':
                return (f'{sum(bool(c[key]) for c in rows)}/{len(rows)} (or excused '
                        f'{sum(bool(c[key]) or c.get("excused_by") is not None for c in rows)})')
            return f'{sum(bool(c[key]) for c in rows)}/{len(rows)}'
        give = ('head-on', 'crossing-give-way', 'overtaking-give-way')
        stand = ('crossing-stand-on', 'overtaking-stand-on')
        swings = {k: sum(r['max_heading_change_rad'] > math.pi / 2 for r in runs
                         if r['method'] == m) for k, runs in (('off', pr), ('on', rr))}
        close = {k: sum(not c['clear'] for c in cards if c['method'] == m)
                 for k, cards in (('off', pc), ('on', rc))}
        effort = {k: sum(r['max_heading_change_rad'] for r in runs if r['method'] == m)
                  / max(1, sum(r['method'] == m for r in runs))
                  for k, runs in (('off', pr), ('on', rr))}
        lines.append(
            f'- **{m}**: give-way kept {kept(pc, "gave_way", give)} without the mode, '
            f'{kept(rc, "gave_way", give)} with it; stand-on {kept(pc, "stood_on", stand)} -> '
            f'{kept(rc, "stood_on", stand)}; hulls within 10 m in {close["off"]} -> '
            f'{close["on"]} encounters; a swing over 90 deg in {swings["off"]} -> '
            f'{swings["on"]} of {len(rr) // len(METHODS)} situations; mean effort '
            f'{effort["off"]:.2f} -> {effort["on"]:.2f} rad.')
    return '\n'.join(lines)


def _findings(pc, pr, gc, gr) -> str:
    """Return the comparisons the tables support, computed from them."""
    close = {m: sum(not c['clear'] for c in pc if c['method'] == m) for m in METHODS}
    gclose = {m: sum(not c['clear'] for c in gc if c['method'] == m) for m in METHODS}
    lost = {m: [r['time_lost_s'] for r in gr if r['method'] == m
                and r['time_lost_s'] is not None and math.isfinite(r['time_lost_s'])]
            for m in METHODS}
    order = sorted(METHODS, key=lambda m: close[m])
    lines = [
        f'- **Safety without the guard**: hulls within the margin in {close["unweighted"]} '
        f'(unweighted), {close["aw"]} (AW) and {close["eaw"]} (EAW) of '
        f'{len(pc) // len(METHODS)} encounters each: the fewest for {order[0]}, then '
        f'{order[1]}, then {order[2]}. EAW against AW: '
        + ('fewer' if close['eaw'] < close['aw'] else 'not fewer') + ' infringements.',
        '- **With the guard**: ' + (
            'no method let the hulls come within the margin'
            if not any(gclose.values()) else
            ', '.join(f'{m} {gclose[m]}' for m in METHODS) + ' infringements')
        + '; mean time lost ' + ', '.join(
            f'{m} {sum(v) / max(1, len(v)):.0f} s' for m, v in lost.items()) + '.',
        '- **Rule 14 (head-on, alter to starboard)**, the first alteration to starboard: '
        + ', '.join(f'{m} {_share(pc, m, "head-on", lambda c: c["onset_s"] is not None and c["alteration_deg"] < 0)}'
                    for m in METHODS) + ' without the guard; '
        + ', '.join(f'{m} {_share(gc, m, "head-on", lambda c: c["onset_s"] is not None and c["alteration_deg"] < 0)}'
                    for m in METHODS) + ' with it.',
        '- **Rules 15-16 (crossing give-way: early, readable, to starboard, astern, clear)** kept: '
        + ', '.join(f'{m} {_share(pc, m, "crossing-give-way", lambda c: c["gave_way"])}'
                    for m in METHODS) + ' without the guard; '
        + ', '.join(f'{m} {_share(gc, m, "crossing-give-way", lambda c: c["gave_way"])}'
                    for m in METHODS) + ' with it.',
        '- **Rule 17 (stand-on)** kept, crossing and being overtaken: '
        + ', '.join(f'{m} {_share(pc, m, "crossing-stand-on", lambda c: c["stood_on"])} and '
                    f'{_share(pc, m, "overtaking-stand-on", lambda c: c["stood_on"])}'
                    for m in METHODS) + ' without the guard.',
    ]
    return '\n'.join(lines)


def main() -> None:
    """Run the set twice and write the document."""
    p = argparse.ArgumentParser()
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--out', default=os.path.join(ROOT, 'out', 'encounters'))
    p.add_argument('--reuse', action='store_true',
                   help='write the document from the runs already in --out')
    args = p.parse_args()
    plain, guard = os.path.join(args.out, 'plain'), os.path.join(args.out, 'guard')
    rules, rules_guard = os.path.join(args.out, 'colregs'), os.path.join(args.out,
                                                                         'colregs_guard')
    if not args.reuse:
        _run(plain, args.jobs, False)
        _run(guard, args.jobs, True)
        _run(rules, args.jobs, False, True)
        _run(rules_guard, args.jobs, True, True)
    (pc, pr), (gc, gr) = _load(plain), _load(guard)
    (rc, rr), (rgc, rgr) = _load(rules), _load(rules_guard)
    figs = os.path.join(ROOT, 'docs', 'figures')
    os.makedirs(figs, exist_ok=True)
    for name in FIGS:
        shutil.copy(os.path.join(plain, 'figures', f'{name}.png'),
                    os.path.join(figs, f'encounter_{name[-2:]}.png'))
        shutil.copy(os.path.join(rules, 'figures', f'{name}.png'),
                    os.path.join(figs, f'encounter_{name[-2:]}_colregs.png'))
    findings = _findings(pc, pr, gc, gr)
    doc = TEMPLATE.format(findings=findings, 
        n_sit=len({x['scenario'] for x in pr}), n_enc=len(pc) // len(METHODS),
        plain=_table(plain), guard=_table(guard), rules=_table(rules),
        rules_guard=_table(rules_guard), mode=_mode_findings(pc, pr, rc, rr),
        obs='\n'.join(_observations(pc, pr, 'without the guard')
                      + _observations(gc, gr, 'with the guard')
                      + _observations(rc, rr, 'rule-aware mode, without the guard')
                      + _observations(rgc, rgr, 'rule-aware mode, with the guard')))
    with open(os.path.join(ROOT, 'docs', 'ENCOUNTERS.md'), 'w', encoding='utf-8') as f:
        f.write(doc)
    print(os.path.join(ROOT, 'docs', 'ENCOUNTERS.md'))


TEMPLATE = """# The team on DNV's standard ship encounter set

Generated by `python scripts/make_encounters_doc.py` (do not edit by hand): {n_sit} situations,
{n_enc} encounters with target ships, each run with the three methods, without and with the
safety guard, without and with the rule-aware mode (`--colregs`, docs/RULES.md).

## The set

The 55 baseline situations of DNV's standard ship encounter set (Pedersen et al., ICMASS 2023):
head-on, crossing give-way and stand-on, overtaking and being overtaken, and every combination
with two and three target ships. `data/encounters/dnv_baseline/situations/` holds them as DNV's
`trafficgen` 0.9.1 generated them (`python scripts/make_encounter_set.py`, seed 0) from DNV's
inputs (`inputs.json`: each encounter's type, relative bearing, relative speed and time to the
closest approach, the own and target ships' particulars; MIT licence, see `LICENSE` there). The
own ship sails north at 10 kn; the targets are 50-178 m ships at 3-19 kn.

## How a situation is run

`usv-encounters run DIR` (see the README, "Encounters at sea"):

- **Import** with trafficgen's own models (`TrafficSituation`); positions projected by pyproj
  to an azimuthal-equidistant frame about the own ship's start (round trip < 1 m, courses
  within 0.1 deg of trafficgen's); trafficgen's own COLREGs classification of each target.
- **The team** (n = 3, t_r = 6 s, 5 m x 2 m hulls) replaces the own ship: the leader on its
  route at its speed (v_max = 10 kn / 0.8, the leader cruising at 80 %), the followers in a
  wedge 50 m apart. Each target ship is a straight, constant-speed obstacle.
- **Hulls**: a circle around each hull (half its diagonal: it holds the hull at any heading,
  so distances are never overstated; a 178 m x 30 m ship is a 90.3 m circle). Repulsion, the
  adaptive weight, the guard and the collision count use the distance between the circles;
  a collision is hulls closer than 10 m.
- **Scale**: the field of view d = max(150 m, 10 s x (v_usv + v_target) + both hull radii)
  and Delta s = max(98.74 m, 12.34 s x v_target): at the harbor scenarios' speeds the rule
  gives their 150 m and 98.74 m, at sea 150-260 m. d is the radar-like detection the field
  acts on; beside it the team's AIS reports every target within 3 nautical miles
  (`sensing.ais_range_m`, `usv-encounters --ais-range`; 0 turns it off), which the tracks
  take (EAW's prediction, the guard, the rule-aware mode) but the field does not.
- **Window**: the run starts 180 s before the first planned closest approach (every ship
  advanced along its track) and the route ends 180 s after the last.

## The scorecard

Per situation, method and target ship (`scorecard.csv`): the encounter type, the planned and
the actual CPA (between hulls) and TCPA, when the target was first sensed (within d, or
within the AIS range where the team has AIS), and the leader's
alteration between detection and the CPA: onset (heading more than 5 deg off the route),
the range and the TCPA at the onset, size and side (the side it first turned to), speed;
whether the leader passed astern of the target, when it was back on its route (within 25 m,
heading within 5 deg) after the CPA, and the run's largest heading swing. **Give-way**
(head-on, crossing give-way, overtaking give-way, Rules 13-16): kept when the action was
readable (Rule 8(b): 30 deg or more, or the speed down to half; the former 15 deg or 70 % is
reported as `readable_15`), early (begun at least 5 t_r = 30 s before the CPA), to
starboard where Rules 14 and 15 ask it, astern of a crossing target (Rule 15), and the hulls
stayed clear. **Stand-on** (crossing
stand-on, being overtaken, Rule 17): kept when course and speed held until the target was in
sight (before that the team cannot know the give-way vessel is not acting) and until the CPA
was 10 t_r = 60 s away (before that the give-way vessel is not yet plainly failing to act;
`STAND_ON_TR`, the rule-aware mode's `act_tr`; with the AIS range the first bound alone
would allow any early turn), no turn to port for a vessel on its own port side, and clear. Per situation: time and distance lost against
sailing the route straight, cross-track error and effort.

## Without the guard

{plain}

## With the safety guard (`--guard`)

{guard}

## With the rule-aware mode (`--colregs`), without the guard

{rules}

## With the rule-aware mode and the guard

{rules_guard}

## What the numbers say

Per method:

{obs}

Compared:

{findings}

What the rule-aware mode changed, guard off (without -> with):

{mode}

Why, from the design rather than the numbers: the fields were made for a harbor, where the
obstacle is a point seen 150 m away at 15 m/s of closing speed; at sea the field acts on
ships of 50-180 m only within d = 150-260 m (the scale rule) at 10-20 m/s, 10-25 s of
warning, so without the rule-aware mode an alteration begins late by a ship's standard
whatever the method (the AIS tracks change what EAW predicts and the guard sees, not when
the field acts). AW and EAW scale the
repulsion by w_s = exp(-K_w d / t_r) <= 1 where the unweighted field uses 1: in the harbor
that was the aim (less effort for an agile team), against ship-sized, fast targets the
smaller margin shows as the infringements above. And no field knows COLREGs: the
side of an alteration is whatever the field pushes the USV to. The rule-aware mode
(docs/RULES.md) decides from the AIS tracks when the risk appears, 20 t_r before the CPA,
and steers the leader by a held course offset; the field then acts only at close quarters.

![Head-on (situation 01): tracks, hulls at the closest approach, CPA](figures/encounter_01.png)

![The same with the rule-aware mode](figures/encounter_01_colregs.png)

![Crossing give-way and stand-on (situation 12)](figures/encounter_12.png)

![The same with the rule-aware mode](figures/encounter_12_colregs.png)
"""


if __name__ == '__main__':
    main()
