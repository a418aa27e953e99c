#!/usr/bin/env python3
"""
Benchmark: one guidance step (one USV's command from the team state and its detections).

Times :meth:`usv_guidance.guidance.UsvGuidance.step` of a follower (the costlier role: it sums
the inter-USV terms over the whole team) for team sizes 3, 6, 50, 200 and 1, 5, 20 detected
obstacles, with EAW and a full track (so the cubic prediction runs for every obstacle), and
prints a table of medians. Not a test: it measures and prints.
Last line: ``guidance_step_us_n6_o1=<median>``.
"""

import math
import statistics
import time

import numpy as np
from usv_guidance.guidance import UsvGuidance
from usv_guidance.land import LandField
from usv_guidance.params import GuidanceParams
from usv_msgs_py.domain import ObstacleObservation, UsvLimits, UsvState, WaypointPath
from usv_planner.map_io import load_map
from usv_planner.maps import DEFAULT_MAP

REPEATS = 400


def one_case(n: int, obstacles: int, land: LandField) -> float:
    rng = np.random.default_rng(n * 100 + obstacles)
    path = WaypointPath.from_points([(1961.0, 2490.0), (1812.5, 3174.5), (1664.0, 3859.0)])
    g = UsvGuidance(2, 1, UsvLimits(6.0, 7.0), 'eaw', GuidanceParams(), path, 0.1, land)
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
    return statistics.median(times) * 1e6


def main() -> None:
    land = LandField(load_map(DEFAULT_MAP))
    print(f'{"n":>5} {"obstacles":>9} {"median us/step":>15}')
    results = {}
    for n in (3, 6, 50, 200):
        for o in (1, 5, 20):
            results[(n, o)] = one_case(n, o, land)
            print(f'{n:>5} {o:>9} {results[(n, o)]:>15.1f}')
    print(f'goal: n=6, 1 obstacle <= 100 us: {results[(6, 1)]:.1f} us; '
          f'n=200, 20 obstacles <= 5000 us: {results[(200, 20)]:.1f} us')
    print(f'guidance_step_us_n6_o1={results[(6, 1)]:.1f}')


if __name__ == '__main__':
    main()
