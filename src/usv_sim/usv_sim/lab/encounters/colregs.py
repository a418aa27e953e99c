"""The COLREGs scorecard of a run: CPA, TCPA, give-way and stand-on behaviour, what it cost."""

import math
from typing import Any, Dict, List, Sequence

import numpy as np
from usv_msgs_py.geometry import wrap_to_pi

GIVE_WAY = ('head-on', 'crossing-give-way', 'overtaking-give-way')
STAND_ON = ('crossing-stand-on', 'overtaking-stand-on')
STARBOARD_REQUIRED = ('head-on', 'crossing-give-way')
ALTER_DEG = 5.0
"""A heading more than this off the route's course is an alteration [deg]."""
READABLE_DEG = 15.0
"""Rule 16/8(b): an alteration 'large enough to be readily apparent' [deg] (or the speed
below READABLE_SPEED of the cruise speed)."""
READABLE_SPEED = 0.7
EARLY_TR = 5.0
"""Rule 16: 'early' = the alteration began at least this many t_r before the closest approach
(30 s for t_r = 6 s: the team's own scale; a ship's bridge would count minutes)."""


def scorecard(arrays: Dict[str, np.ndarray], usv_hulls: Sequence[float],
              target_hulls: Sequence[float], types: Sequence[str], leader: int,
              route: np.ndarray, fov_radius_m: float, t_r_s: float, cruise_mps: float,
              safety_margin_m: float = 10.0) -> List[Dict[str, Any]]:
    """
    Return one scorecard row per target ship of a run.

    :param arrays: the run's arrays (``times_s`` (T,), ``positions`` (T, n, 2), ``yaws`` and
        ``speeds`` (T, n), ``obstacles`` (T, m, 2)), as :meth:`RunTrace.arrays` gives them.
    :param usv_hulls: (n,) and :param target_hulls: (m,) hull radii [m].
    :param types: (m,) trafficgen's encounter type of each target.
    :param leader: the leader's index in the team arrays.
    :param route: (M, 2) the team's route (the own ship's) [m].
    :param fov_radius_m: the sensing range d [m] (the team cannot act on what it does not see).
    :param cruise_mps: the leader's cruise speed [m/s].

    Per target: ``cpa_m`` (closest hull distance of any USV), ``tcpa_s`` (its time from the
    run's start), ``detected_s`` (first time within d of a USV), the leader's alteration
    in the window from detection to the closest approach: ``onset_s`` (first heading more than
    ALTER_DEG off the route's course), ``alteration_deg`` (the largest deviation, signed by
    the side it first turned to: + port, - starboard), ``min_speed_ratio``; and the verdicts
    ``gave_way`` (a give-way vessel, Rules 13-16: acted readably, early, to starboard where
    Rules 14-15 ask it, and stayed clear) or ``stood_on`` (a stand-on vessel, Rule 17: kept
    course and speed until it could see the give-way vessel not acting, i.e. until
    detection, and did not turn to port for a vessel on its own port side), ``clear`` (hulls
    never closer than the safety margin).
    """
    t = np.asarray(arrays['times_s'], dtype=float) - float(arrays['times_s'][0])
    pos = np.asarray(arrays['positions'], dtype=float)
    yaw = np.asarray(arrays['yaws'], dtype=float)[:, leader]
    speed = np.asarray(arrays['speeds'], dtype=float)[:, leader]
    obs = np.asarray(arrays['obstacles'], dtype=float)
    seg = route[1] - route[0]
    course = math.atan2(seg[1], seg[0])
    dev = np.degrees(wrap_to_pi(yaw - course))  # (elementwise on the array)
    rows = []
    for k, kind in enumerate(types):
        centre = np.hypot(pos[:, :, 0] - obs[:, None, k, 0], pos[:, :, 1] - obs[:, None, k, 1])
        hull = centre - (np.asarray(usv_hulls)[None, :] + float(target_hulls[k]))
        team = hull.min(axis=1)
        i_cpa = int(np.nanargmin(team))
        seen = np.nonzero((centre <= fov_radius_m).any(axis=1))[0]
        i_det = int(seen[0]) if seen.size else None
        row: Dict[str, Any] = {'target': k + 1, 'type': kind, 'cpa_m': float(team[i_cpa]),
                               'tcpa_s': float(t[i_cpa]),
                               'detected_s': None if i_det is None else float(t[i_det])}
        # Before detection, from when the leader first reached 90 % of its cruise speed (the
        # team starts from rest): did it keep course and speed?
        up = np.nonzero(speed >= 0.9 * cruise_mps)[0]
        before = slice(int(up[0]) if up.size else 0, i_det if i_det is not None else i_cpa)
        altered_before = bool(np.any(np.abs(dev[before]) > ALTER_DEG)
                              or np.any(speed[before] < 0.9 * cruise_mps))
        window = slice(i_det if i_det is not None else i_cpa, i_cpa + 1)
        w_dev, w_t = dev[window], t[window]
        off = np.nonzero(np.abs(w_dev) > ALTER_DEG)[0]
        onset = float(w_t[off[0]]) if off.size else None
        largest = float(np.abs(w_dev).max()) if w_dev.size else 0.0
        # The side is the one it first turned to (a field that pushes a USV right round makes
        # the largest deviation +-180 degrees, which names no side).
        first = float(w_dev[off[0]]) if off.size else 0.0
        alteration = math.copysign(largest, first) if off.size else 0.0
        ratio = float(speed[window].min() / cruise_mps) if w_dev.size else 1.0
        readable = abs(alteration) >= READABLE_DEG or ratio <= READABLE_SPEED
        early = onset is not None and row['tcpa_s'] - onset >= EARLY_TR * t_r_s
        clear = row['cpa_m'] >= safety_margin_m
        # Where the target lies from the leader at detection: + port, - starboard.
        ref = i_det if i_det is not None else i_cpa
        lx, ly = pos[ref, leader]
        bearing = math.degrees(wrap_to_pi(math.atan2(obs[ref, k, 1] - ly, obs[ref, k, 0] - lx)
                                          - float(yaw[ref])))
        row.update({'onset_s': onset,
                    'onset_before_cpa_s': None if onset is None else row['tcpa_s'] - onset,
                    'alteration_deg': alteration, 'min_speed_ratio': ratio,
                    'relative_bearing_deg': float(bearing), 'readable': bool(readable),
                    'early': bool(early), 'clear': bool(clear)})
        if kind in GIVE_WAY:
            side_ok = kind not in STARBOARD_REQUIRED or alteration < 0.0 or (
                abs(alteration) < READABLE_DEG and ratio <= READABLE_SPEED)
            row['gave_way'] = bool(readable and early and clear and side_ok)
            row['stood_on'] = None
        elif kind in STAND_ON:
            to_port_for_port = onset is not None and alteration > READABLE_DEG and bearing > 0
            row['stood_on'] = bool(not altered_before and not to_port_for_port and clear)
            row['gave_way'] = None
        else:
            row['gave_way'] = row['stood_on'] = None
        rows.append(row)
    return rows


def route_costs(arrays: Dict[str, np.ndarray], leader: int, route: np.ndarray,
                cruise_mps: float, time_to_goal_s: float,
                acceptance_m: float = 0.0) -> Dict[str, float]:
    """
    Return what the encounter cost the leader against sailing its route straight.

    The straight run: the route's length less the goal's acceptance radius (the leader is at
    its goal that far from the last waypoint), at the cruise speed. ``time_lost_s``: time to
    the goal less that (inf if it never arrived; the start from rest counts a few seconds);
    ``distance_lost_m``: distance sailed less that length.
    """
    p = np.asarray(arrays['positions'], dtype=float)[:, leader]
    sailed = float(np.hypot(*np.diff(p, axis=0).T).sum())
    length = float(np.hypot(*np.diff(route, axis=0).T).sum()) - acceptance_m
    return {'time_lost_s': float(time_to_goal_s) - length / cruise_mps,
            'distance_lost_m': sailed - length}
