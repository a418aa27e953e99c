#!/usr/bin/env python3
"""
Benchmark: one guidance step (one USV's command from the team state and its detections).

Times :meth:`usv_guidance.guidance.UsvGuidance.step` of a follower (the costlier role: it sums
the inter-USV terms over the whole team) for team sizes 3, 6, 50, 200 and 1, 5, 20 detected
obstacles, with EAW and a full track (so the cubic prediction runs for every obstacle), and
prints a table of medians; then the safety guard's cost (n = 6, one obstacle): the check alone
(the command passes) and the full search (an obstacle on a collision course); then every
method's step beside EAW's in the same run (n = 6, 1 and 5 obstacles, median and mean: SB-MPC
decides every 5 s, so its cost shows in the mean). Not a test: it measures and prints.
Last line: ``guidance_step_us_n6_o1=<median>``.
"""

import math
import statistics
import time

import numpy as np
from usv_guidance.guard import GuardParams
from usv_guidance.guidance import UsvGuidance
from usv_guidance.land import LandField
from usv_guidance.params import GuidanceParams
from usv_msgs_py.domain import ObstacleObservation, UsvLimits, UsvState, WaypointPath
from usv_planner.map_io import load_map
from usv_planner.maps import DEFAULT_MAP

REPEATS = 400


def one_case(n: int, obstacles: int, land: LandField, guard: bool = False,
             method: str = 'eaw', stat=statistics.median) -> float:
    rng = np.random.default_rng(n * 100 + obstacles)
    path = WaypointPath.from_points([(1961.0, 2490.0), (1812.5, 3174.5), (1664.0, 3859.0)])
    g = UsvGuidance(2, 1, UsvLimits(6.0, 7.0), method, GuidanceParams(), path, 0.1, land,
                    GuardParams() if guard else None)
    base = np.array([1900.0, 2800.0])
    times = []
    for k in range(REPEATS + 30):
        t_ns = k * 100_000_000
        team = {i: UsvState(*(base + rng.normal(0, 40, 2)), 1.78 + rng.normal(0, 0.1),
                            5.0, 0.0, t_ns) for i in range(1, n + 1)}
        # Obstacles circle the team at 80 m and 8 m/s: always in the FOV, tracks always full.
        a = 0.1 * 0.1 * k
        dets = [ObstacleObservation(j, base[0] + 80.0 * math.cos(a + j),
                                    base[1] + 80.0 * math.sin(a + j), t_ns)
                for j in range(obstacles)]
        t0 = time.perf_counter()
        g.step(team, dets)
        dt = time.perf_counter() - t0
        if k >= 30:  # tracks full, prediction on
            times.append(dt)
    return stat(times) * 1e6


def guard_case(collision: bool, land: LandField) -> tuple:
    """Median step [us] with the guard, and the share of steps in which it searched."""
    path = WaypointPath.from_points([(1961.0, 2490.0), (1664.0, 3859.0)])
    course = math.atan2(3859.0 - 2490.0, 1664.0 - 1961.0)
    c, s = math.cos(course), math.sin(course)
    times, searched = [], 0
    for k in range(REPEATS):
        g = UsvGuidance(1, 1, UsvLimits(6.0, 7.0), 'eaw', GuidanceParams(), path, 0.1, land,
                        GuardParams())
        me = UsvState(1900.0, 2770.0, course, 5.0, 0.0, 0)
        # 100 m ahead and closing head-on (collision) or 100 m abeam, going the other way.
        off = 0.0 if collision else 100.0
        for j in range(6):
            t_ns = j * 100_000_000
            x = 1900.0 + c * (100.0 - 0.8 * j) - s * off
            y = 2770.0 + s * (100.0 - 0.8 * j) + c * off
            dets = [ObstacleObservation(1, x, y, t_ns)]
            team = {1: UsvState(me.x, me.y, me.yaw, me.speed, 0.0, t_ns)}
            t0 = time.perf_counter()
            out = g.step(team, dets)
            dt = time.perf_counter() - t0
        times.append(dt)
        searched += out.guard_state in ('safe', 'emergency')
    return statistics.median(times) * 1e6, searched / REPEATS


def main() -> None:
    land = LandField(load_map(DEFAULT_MAP))
    print(f'{"n":>5} {"obstacles":>9} {"median us/step":>15}')
    results = {}
    for n in (3, 6, 50, 200):
        for o in (1, 5, 20):
            results[(n, o)] = one_case(n, o, land)
            print(f'{n:>5} {o:>9} {results[(n, o)]:>15.1f}')
    base = one_case(6, 1, land)
    checked = one_case(6, 1, land, guard=True)
    passing, p_share = guard_case(False, land)
    search, s_share = guard_case(True, land)
    print(f'guard: n=6, 1 obstacle in view: {checked:.1f} us/step (guard off {base:.1f}); '
          f'leader, obstacle abeam: {passing:.1f} us (searched in {100 * p_share:.0f} %); '
          f'head-on: {search:.1f} us (searched in {100 * s_share:.0f} %)')
    print(f'guard_step_us_search={search:.1f} guard_step_us_check={checked:.1f}')
    # The other methods beside EAW, the same case, in this run: median and mean (SB-MPC
    # decides every 5 s or on a new target, so its decisions show in the mean).
    for method in ('eaw', 'unweighted', 'aw', 'sbmpc', 'vo'):
        for o in (1, 5):
            med = one_case(6, o, land, method=method)
            mean = one_case(6, o, land, method=method, stat=statistics.mean)
            print(f'method {method}: n=6, {o} obstacle(s): median {med:.1f} us/step, '
                  f'mean {mean:.1f}')
    print(f'goal: n=6, 1 obstacle <= 100 us: {results[(6, 1)]:.1f} us; '
          f'n=200, 20 obstacles <= 5000 us: {results[(200, 20)]:.1f} us')
    print(f'guidance_step_us_n6_o1={results[(6, 1)]:.1f}')


if __name__ == '__main__':
    main()
