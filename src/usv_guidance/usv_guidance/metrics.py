"""
Run metrics, one module for the batch runner and the bag analyzer alike.

Per USV i over the samples t_0 .. t_T of a run:

* cross-track error e_i(t): distance to the planned path polyline [m]; max and mean; and the
  cross-track error of the team's centroid (mean position of all USVs, in which the formation
  offsets of a symmetric formation cancel), max and mean;
* maneuvering effort, the paper's "largest change of orientation": max_t |ssa(theta_i(t) -
  chi(t))|, chi the course of the path segment nearest to the USV, i.e. the largest swing of
  heading away from the path (a bend of the path itself costs no effort); also the total
  absolute heading change sum_t |ssa(theta_i(t+1) - theta_i(t))|; and the samples at which
  that swing is more than 90 degrees (the rule-aware mode's limit, issue 25, which lets the
  heading go only with land within d_io or a target at close quarters: this counts them);
* minimum distance to every moving obstacle [m] and a collision flag (d_m < 10 m, Section 4.1);
* distance travelled [m];
* the distance from the goal (the path's last point) at the run's last sample [m]: the
  leader's arrival (a run ends there) or the end of its time;
* how often the safety guard replaced a command (USV-ticks), when it ran;
* land, where the run's map is given: the closest the hull circle came to land
  (``min_land_clearance_m``: the centre's signed distance from land, ``LandField.clearance``,
  less the hull radius; negative where the circle overlaps land) and the time the centre was
  on a land cell (``aground_s``, each sample counting until the next). The simulator does not
  stop a hull on land (the paper's model has no grounding, and Eq. (8)'s nearest land point
  is the hull's own cell there): these say where a run sailed through it. NaN without a map.

``swing_over_90_ticks`` is summed over the USVs (USV-samples), and ``aground_s`` too
(USV-seconds).

Team values (the row fields): ``max_*`` and ``min_*`` are the extreme over the USVs; the mean
cross-track error and the total heading change are means over the USVs; the minimum inter-USV
distance is over all pairs; time to goal is the leader's (NaN when it never arrived), and
``reached_goal`` too; ``max_goal_distance_m``, the farthest any USV then is from the goal,
says whether the team arrived with it (a follower that lost the formation behind land, while
the leader reached the goal, is hundreds of metres off).
"""

import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from usv_guidance.path_geometry import project_to_polyline

ROW_FIELDS = (
    'max_cross_track_m', 'mean_cross_track_m', 'max_centroid_cross_track_m',
    'mean_centroid_cross_track_m', 'max_heading_change_rad',
    'total_heading_change_rad', 'min_obstacle_distance_m', 'collided',
    'min_inter_usv_distance_m', 'time_to_goal_s', 'reached_goal', 'max_goal_distance_m',
    'distance_travelled_m', 'guard_acted_ticks', 'guard_emergency_ticks',
    'swing_over_90_ticks', 'min_land_clearance_m', 'aground_s',
)
GUARD_ACTED = 2
"""Guard state indices >= this replaced the command (``safe`` 2, ``emergency`` 3)."""
SWING_LIMIT_RAD = math.pi / 2.0
"""A heading swing past this off the path's course is counted (``swing_over_90_ticks``) [rad]."""


def _wrap_array(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def usv_metrics(positions: np.ndarray, yaws: np.ndarray, obstacles: np.ndarray,
                path: np.ndarray, clearance: Optional[np.ndarray] = None) -> Dict[str, float]:
    """
    Return the metrics of one USV.

    :param positions: (T, 2) [m]. :param yaws: (T,) [rad].
    :param obstacles: (T, m, 2) [m], NaN where an obstacle is absent; m may be 0.
    :param path: (M, 2) planned path [m].
    :param clearance: (m,) per obstacle, the sum of this USV's and the obstacle's hull radii
        [m]: ``min_obstacle_distance_m`` is then between the hulls (centre distance less
        it). None: points, the centre distance (the paper).
    """
    xte, course = project_to_polyline(positions, path)
    swing = np.abs(_wrap_array(yaws - course))
    turns = np.abs(_wrap_array(np.diff(yaws)))
    steps = np.hypot(*np.diff(positions, axis=0).T)
    d = np.hypot(obstacles[..., 0] - positions[:, None, 0],
                 obstacles[..., 1] - positions[:, None, 1])
    if clearance is not None:
        d = d - np.asarray(clearance, dtype=float)[None, :]
    seen = d[np.isfinite(d)]
    d_min = float(seen.min()) if seen.size else math.inf
    return {
        'max_cross_track_m': float(xte.max()),
        'mean_cross_track_m': float(xte.mean()),
        'max_heading_change_rad': float(swing.max()),
        'total_heading_change_rad': float(turns.sum()),
        'swing_over_90_ticks': int(np.count_nonzero(swing > SWING_LIMIT_RAD)),
        'min_obstacle_distance_m': d_min,
        'distance_travelled_m': float(steps.sum()),
        'goal_distance_m': float(np.hypot(*(positions[-1] - path[-1]))),
    }


def nearest_distances(positions: np.ndarray,
                      obstacles: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return, at one instant, each USV's distance to its nearest moving obstacle and team mate.

    The same centre-to-centre distance as ``min_obstacle_distance_m`` and
    ``min_inter_usv_distance_m`` of :func:`run_metrics`, one tick at a time (the simulator
    publishes it as ``/usv_<i>/safety``).

    :param positions: (n, 2) the team [m]. :param obstacles: (m, 2) [m], m may be 0; NaN rows
        (an obstacle absent) are skipped.
    :returns: two (n,) arrays [m], inf where there is no obstacle / no team mate.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    d = np.hypot(obstacles[None, :, 0] - positions[:, None, 0],
                 obstacles[None, :, 1] - positions[:, None, 1])
    d_obstacle = np.where(np.isfinite(d), d, np.inf).min(axis=1, initial=np.inf)
    gaps = np.hypot(positions[None, :, 0] - positions[:, None, 0],
                    positions[None, :, 1] - positions[:, None, 1])
    np.fill_diagonal(gaps, np.inf)
    return d_obstacle, gaps.min(axis=1, initial=np.inf)


def open_water(points: np.ndarray) -> np.ndarray:
    """Return the signed distance from land of points (K, 2) where there is none: inf, (K,)."""
    return np.full(len(np.asarray(points).reshape(-1, 2)), math.inf)


def run_metrics(times_s: np.ndarray, positions: np.ndarray, yaws: np.ndarray,
                obstacles: np.ndarray, path: np.ndarray, goal_time_s: Optional[float],
                collision_distance_m: float = 10.0,
                guard: Optional[np.ndarray] = None,
                clearance: Optional[np.ndarray] = None,
                land: Optional[Callable[[np.ndarray], np.ndarray]] = None,
                hull_radii: Optional[Sequence[float]] = None) -> Dict[str, object]:
    """
    Return the team metrics of a run (the fields of :data:`ROW_FIELDS`) and ``per_usv``.

    :param times_s: (T,) sample times [s], increasing.
    :param positions: (T, n, 2) [m]. :param yaws: (T, n) [rad].
    :param obstacles: (T, m, 2) [m] ground truth of the moving obstacles (m may be 0).
    :param path: (M, 2) the planned path [m].
    :param goal_time_s: the time the leader reached the goal, or None.
    :param guard: (T, n) the guard's state index per tick and USV (NaN where none), or None.
    :param clearance: (n, m) the sum of USV i's and obstacle k's hull radii [m], or None
        (points): ``min_obstacle_distance_m`` and ``collided`` then count between the hulls,
        a collision being hulls closer than ``collision_distance_m`` (the safety margin).
    :param land: the signed distance [m] of points (K, 2) from land (``LandField.clearance``),
        or None: ``min_land_clearance_m`` and ``aground_s`` are then NaN.
    :param hull_radii: (n,) each USV's hull radius [m] for ``min_land_clearance_m`` (None:
        points).
    """
    positions = np.asarray(positions, dtype=float)
    yaws = np.asarray(yaws, dtype=float)
    obstacles = np.asarray(obstacles, dtype=float).reshape(len(times_s), -1, 2)
    path = np.asarray(path, dtype=float)
    n = positions.shape[1]
    per: List[Dict[str, float]] = [
        usv_metrics(positions[:, i], yaws[:, i], obstacles, path,
                    None if clearance is None else np.asarray(clearance, dtype=float)[i])
        for i in range(n)]
    if n > 1:
        iu, ju = np.triu_indices(n, 1)
        gaps = np.hypot(positions[:, iu, 0] - positions[:, ju, 0],
                        positions[:, iu, 1] - positions[:, ju, 1])
        min_gap = float(gaps.min())
    else:
        min_gap = math.inf
    # Each sample counts until the next (the last, the run's end, not at all).
    held = np.append(np.diff(np.asarray(times_s, dtype=float)), 0.0)
    radii = np.zeros(n) if hull_radii is None else np.asarray(hull_radii, dtype=float)
    for i, u in enumerate(per):
        if land is None:
            u['min_land_clearance_m'], u['aground_s'] = math.nan, math.nan
            continue
        sd = np.asarray(land(positions[:, i]), dtype=float)
        u['min_land_clearance_m'] = float(sd.min() - radii[i]) if sd.size else math.inf
        u['aground_s'] = float(held[sd < 0.0].sum())
    d_obs = min(u['min_obstacle_distance_m'] for u in per)
    centroid_xte, _ = project_to_polyline(positions.mean(axis=1), path)
    t0 = float(times_s[0])
    # NaN (no guard output at that tick) compares False: not counted.
    g = np.asarray([] if guard is None else guard, dtype=float)
    return {
        'max_cross_track_m': max(u['max_cross_track_m'] for u in per),
        'mean_cross_track_m': float(np.mean([u['mean_cross_track_m'] for u in per])),
        'max_centroid_cross_track_m': float(centroid_xte.max()),
        'mean_centroid_cross_track_m': float(centroid_xte.mean()),
        'max_heading_change_rad': max(u['max_heading_change_rad'] for u in per),
        'total_heading_change_rad': float(np.mean([u['total_heading_change_rad']
                                                   for u in per])),
        'min_obstacle_distance_m': d_obs,
        'collided': bool(d_obs < collision_distance_m),
        'min_inter_usv_distance_m': min_gap,
        'time_to_goal_s': (float(goal_time_s) - t0) if goal_time_s is not None else math.nan,
        'reached_goal': goal_time_s is not None,
        'max_goal_distance_m': max(u['goal_distance_m'] for u in per),
        'distance_travelled_m': float(np.mean([u['distance_travelled_m'] for u in per])),
        'guard_acted_ticks': int(np.count_nonzero(g >= GUARD_ACTED)),
        'guard_emergency_ticks': int(np.count_nonzero(g >= GUARD_ACTED + 1)),
        'swing_over_90_ticks': sum(u['swing_over_90_ticks'] for u in per),
        'min_land_clearance_m': min(u['min_land_clearance_m'] for u in per),
        'aground_s': float(sum(u['aground_s'] for u in per)),
        'per_usv': per,
    }


def effort_reduction_percent(effort: float, baseline: float) -> float:
    """Return the paper's effort reduction 100 (baseline - effort) / baseline [%]."""
    if not (math.isfinite(baseline) and baseline > 0.0):
        return math.nan
    return 100.0 * (baseline - effort) / baseline


def summarize(values: Sequence[float]) -> Dict[str, float]:
    """Return mean, min and max of the finite values (NaN when there are none)."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return {'mean': math.nan, 'min': math.nan, 'max': math.nan}
    return {'mean': float(arr.mean()), 'min': float(arr.min()), 'max': float(arr.max())}
