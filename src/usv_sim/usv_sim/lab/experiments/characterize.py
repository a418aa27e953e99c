"""
``usv-characterize``: the standard maneuvers of a vessel model and the t_r they imply.

    usv-characterize VESSEL [--json]       (VESSEL: a name of usv-characterize --list)
    usv-characterize --list                the model names, one a line

Prints the speed step (largest acceleration, time to 90 % of top speed), the turning circle
(steady turn rate, advance, tactical diameter), the zig-zag 10/10 (overshoots) and the t_r
the paper's limits would give it (a_max = 20 / t_r, omega_max = 10 / t_r; the larger of the
two): the maneuvers and the rule are :mod:`usv_sim.sim.vessels.maneuvers`. (The paper's t_r =
6 s means 3.3 m/s^2 and 1.7 rad/s; no hull of the catalog is that agile.)
"""

import argparse
import json
import math
import sys
from typing import List, Optional

from usv_sim.sim.vessels.catalog import CATALOG, spec_of
from usv_sim.sim.vessels.maneuvers import characterize


def main(argv: Optional[List[str]] = None) -> int:
    """Run the maneuvers and print the figures; exit 2 on an unknown vessel."""
    p = argparse.ArgumentParser(prog='usv-characterize', description=__doc__.split('\n')[1])
    p.add_argument('vessel', nargs='?', help='a vessel model (see --list)')
    p.add_argument('--list', action='store_true', help='print the model names, one a line')
    p.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = p.parse_args(argv)
    if args.list:
        print('\n'.join(['unicycle'] + sorted(CATALOG)))
        return 0
    if not args.vessel:
        print('usv-characterize: give a vessel (usv-characterize --list)', file=sys.stderr)
        return 2
    if args.vessel == 'unicycle':
        print('usv-characterize: the unicycle has no hull: its limits are the paper ones '
              '(a_max = 20 / t_r, omega_max = 10 / t_r) of the scenario t_r', file=sys.stderr)
        return 2
    try:
        spec_of(args.vessel)
    except ValueError as exc:
        print(f'usv-characterize: {exc}', file=sys.stderr)
        return 2
    r = characterize(args.vessel)
    if args.json:
        print(json.dumps(r, indent=2))
        return 0
    st, tc, zz = r['speed_step'], r['turning_circle'], r['zigzag_10_10']
    print(f"{r['vessel']}: {r['title']}")
    print(f"  speed step 0 -> {st['v_max_mps']:.2f} m/s: largest acceleration "
          f"{st['a_max_mps2']:.3f} m/s^2, 90 % in {st['t90_s']:.1f} s")
    print(f"  turning circle at {tc['speed_mps']:.2f} m/s: steady turn rate "
          f"{tc['turn_rate_rps']:.3f} rad/s ({math.degrees(tc['turn_rate_rps']):.1f} deg/s), "
          f"advance {tc['advance_m']:.1f} m, tactical diameter {tc['tactical_diameter_m']:.1f}"
          f" m, speed in the turn {tc['speed_in_turn_mps']:.2f} m/s")
    print(f"  zig-zag 10/10: overshoots {zz['first_overshoot_deg']:.1f} and "
          f"{zz['second_overshoot_deg']:.1f} deg")
    print(f"  t_r: {r['t_r_accel_s']:.1f} s by a_max = 20 / t_r, {r['t_r_turn_s']:.1f} s by "
          f"omega_max = 10 / t_r; t_r = {r['t_r_s']:.1f} s")
    return 0


if __name__ == '__main__':
    sys.exit(main())
