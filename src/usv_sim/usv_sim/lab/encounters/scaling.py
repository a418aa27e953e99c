"""The rule that sizes the encounter-dependent guidance parameters from speeds and hulls."""

from typing import Dict

from usv_guidance.params import GuidanceParams

FOV_TIME_S = 10.0
"""d = FOV_TIME_S x (v_usv + v_obstacle) + hull radii: the field of view covers ten seconds of
closing at the fastest head-on closing speed, measured from the hulls. The paper's S1 (7 m/s
USVs, an 8 m/s vessel, points) gives its 150 m exactly."""
PREDICTION_TIME_S = 98.74 / 8.0
"""Delta s = PREDICTION_TIME_S x v_obstacle: EAW predicts the obstacle's path this many
seconds ahead. The calibrated 98.74 m at the paper's 8 m/s is 12.34 s."""


def encounter_guidance(base: GuidanceParams, v_usv_mps: float, v_obstacle_mps: float,
                       hull_clearance_m: float) -> Dict[str, float]:
    """
    Return the overrides of ``fov_radius_m`` and ``delta_s_m`` for an encounter.

    The rule, one setting for harbor and open water (d_repel = ``repel_ratio`` d follows d,
    the guard's horizon is already in units of t_r):

        d = max(d_base, FOV_TIME_S (v_usv + v_obstacle) + r_usv + r_obstacle)
        Delta s = max(Delta s_base, PREDICTION_TIME_S v_obstacle)

    At the shipped harbor scenarios' speeds (7 + 8 m/s, points) the rule gives the shipped
    150 m and 98.74 m, so the max() changes nothing there; at sea, with 10-20 kn ships of
    50-180 m, d grows to 200-300 m.

    :param v_usv_mps: the USVs' top speed; :param v_obstacle_mps: the fastest obstacle's.
    :param hull_clearance_m: the largest sum of a USV's and an obstacle's hull radii [m].
    """
    d = max(base.fov_radius_m, FOV_TIME_S * (v_usv_mps + v_obstacle_mps) + hull_clearance_m)
    ds = max(base.delta_s_m, PREDICTION_TIME_S * v_obstacle_mps)
    return {'fov_radius_m': round(d, 3), 'delta_s_m': round(ds, 3)}
