#!/usr/bin/env python3
"""
Benchmark: the cost of one 0.1 s simulator step of each vessel model, beside the unicycle.

Times ``vessel.step`` (:mod:`usv_sim.sim.vessels.vessel`) of the unicycle and of every hull of
the catalog over the same commands (a speed and a turn rate that change every 50 steps), in
still water and in a 0.5 m/s current with an 8 m/s wind, in this one process: the best of
five repeats of 2,000 steps each, the repeats of every model and case interleaved, so the
ratios to the unicycle are of the same run and the same moments. A hull's
step is its autopilot, its thrusters and ten RK4 sub-steps of 10 ms. Not a test: it measures
and prints. Last line: ``vessel_step_us=<name>:<us>,... ratio_otter=<otter / unicycle>``.
"""

import time

from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_sim.sim.vessels.catalog import CATALOG
from usv_sim.sim.vessels.vessel import make, UNICYCLE

STEPS = 2000
REPEATS = 5
LIMITS = UsvLimits(6.0, 7.0)


def commands(v_max: float) -> list:
    """Return the commands of one repeat: a new speed and turn rate every 50 steps."""
    out = []
    for k in range(STEPS):
        phase = (k // 50) % 4
        out.append(Command(v_max * (0.5 + 0.1 * phase), (-0.1, 0.05, 0.0, 0.1)[phase]))
    return out


def one_repeat(name: str, current, wind) -> float:
    """Return the time of one repeat's STEPS steps [s]."""
    v_max = 3.0 if name == UNICYCLE else CATALOG[name]().v_max_mps
    vessel, s = make(name), UsvState(0.0, 0.0, 0.0)
    cmds = commands(v_max)
    t0 = time.perf_counter()
    for c in cmds:
        s = vessel.step(s, c, LIMITS, 0.1, current, wind)
    return time.perf_counter() - t0


def main() -> None:
    """Print a table, then the last line (repeats interleaved, best of each)."""
    names = [UNICYCLE] + sorted(CATALOG)
    cases = {'still': ((0.0, 0.0), (0.0, 0.0)), 'sea': ((0.35, 0.35), (-8.0, 0.0))}
    best = {(n, c): float('inf') for n in names for c in cases}
    for _ in range(REPEATS):
        for n in names:
            for c, (current, wind) in cases.items():
                best[n, c] = min(best[n, c], one_repeat(n, current, wind))
    us = {k: v / STEPS * 1e6 for k, v in best.items()}
    print(f'{"vessel":16s} {"still [us]":>11s} {"current+wind [us]":>18s} {"x unicycle":>11s}')
    for n in names:
        print(f'{n:16s} {us[n, "still"]:11.1f} {us[n, "sea"]:18.1f} '
              f'{us[n, "still"] / us[UNICYCLE, "still"]:11.1f}')
    print('vessel_step_us=' + ','.join(f'{n}:{us[n, "still"]:.1f}' for n in names)
          + f' ratio_otter={us["otter", "still"] / us[UNICYCLE, "still"]:.1f}')


if __name__ == '__main__':
    main()
