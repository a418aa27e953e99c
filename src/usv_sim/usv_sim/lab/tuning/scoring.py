"""A candidate's objectives and constraints, from the rows of its training runs."""

import math
from typing import Dict, List, Sequence

from usv_sim.lab.tuning.spec import OBJECTIVES, TuneSpec

Row = Dict[str, object]


def objective_values(spec: TuneSpec, rows: Sequence[Row]) -> List[float]:
    """
    Return the spec's objectives over the rows (each minimized), in the spec's order.

    ``worst_*`` is the largest value of the runs, ``mean_*`` their mean; a run that never
    reached the goal counts its ``time_to_goal_s`` as the scenario's duration (the metric is
    then infinite; the constraint ``all_at_goal`` is what refuses such runs).
    """
    out = []
    for name in spec.objectives:
        agg, field = OBJECTIVES[name]
        values = [float(r[field]) for r in rows]
        finite = [v for v in values if math.isfinite(v)] or [math.inf]
        out.append(max(finite) if agg == 'max' else sum(finite) / len(finite))
    return out


def constraint_values(spec: TuneSpec, rows: Sequence[Row]) -> List[float]:
    """
    Return the constraints in Optuna's convention: each value <= 0 when it is met.

    Always: the number of runs with a collision (d_m under the collision distance). Then,
    as the spec asks: ``min_obstacle_distance_m`` - the smallest obstacle distance of the
    runs [m]; ``min_inter_usv_distance_m`` - the smallest team-mate distance [m]; the number
    of runs whose leader did not reach the goal.
    """
    out = [float(sum(bool(r['collided']) for r in rows))]
    if spec.min_obstacle_distance_m is not None:
        d = min(float(r['min_obstacle_distance_m']) for r in rows)
        out.append(spec.min_obstacle_distance_m - (d if math.isfinite(d) else 1e9))
    if spec.min_inter_usv_distance_m is not None:
        d = min(float(r['min_inter_usv_distance_m']) for r in rows)
        out.append(spec.min_inter_usv_distance_m - (d if math.isfinite(d) else 1e9))
    if spec.all_at_goal:
        out.append(float(sum(not bool(r['reached_goal']) for r in rows)))
    return out


def constraint_names(spec: TuneSpec) -> List[str]:
    """Return the names of :func:`constraint_values`' entries."""
    out = ['collisions']
    if spec.min_obstacle_distance_m is not None:
        out.append(f'{spec.min_obstacle_distance_m:g} m - min obstacle distance')
    if spec.min_inter_usv_distance_m is not None:
        out.append(f'{spec.min_inter_usv_distance_m:g} m - min team-mate distance')
    if spec.all_at_goal:
        out.append('runs not at goal')
    return out


def feasible(constraints: Sequence[float]) -> bool:
    """Return whether every constraint is met."""
    return all(c <= 0.0 for c in constraints)


def pareto_front(points: Sequence[Sequence[float]]) -> List[int]:
    """Return the indices of the points no other point dominates (all minimized)."""
    out = []
    for i, p in enumerate(points):
        dominated = any(all(a <= b for a, b in zip(q, p)) and any(a < b for a, b in zip(q, p))
                        for j, q in enumerate(points) if j != i)
        if not dominated:
            out.append(i)
    return out


def choose(points: Sequence[Sequence[float]], scale: Sequence[float]) -> int:
    """
    Return the index of the point with the smallest sum of objectives over ``scale``.

    The chosen candidate of a multi-objective study: on the front of the feasible candidates,
    the one whose objectives, each divided by the baseline's (the defaults'), sum least;
    a scale of 0 or none counts as 1.
    """
    s = [v if v and math.isfinite(v) else 1.0 for v in scale]
    return min(range(len(points)), key=lambda i: (sum(a / b for a, b in zip(points[i], s)), i))
