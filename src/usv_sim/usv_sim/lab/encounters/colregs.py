"""The COLREGs scorecard of a run: CPA, TCPA, give-way and stand-on behaviour, what it cost."""

import math
from typing import Any, Dict, List, Sequence

import numpy as np
from usv_guidance.path_geometry import cross_track_error
from usv_guidance.rules.supervisor import cpa
from usv_msgs_py.geometry import wrap_to_pi

GIVE_WAY = ('head-on', 'crossing-give-way', 'overtaking-give-way')
STAND_ON = ('crossing-stand-on', 'overtaking-stand-on')
STARBOARD_REQUIRED = ('head-on', 'crossing-give-way')
ALTER_DEG = 5.0
"""A heading more than this off the route's course is an alteration [deg]."""
READABLE_DEG = 30.0
"""Rule 8(b): an alteration of course 'large enough to be readily apparent to another vessel
observing visually or by radar' [deg]: 30 degrees, the figure the guidance on Rule 8 gives for
a course change (e.g. Cockcroft and Lameijer, A Guide to the Collision Avoidance Rules, 7th
ed., 2012, on Rule 8(b): 'probably at least 30 degrees'), or a speed change of at least half
(READABLE_SPEED)."""
READABLE_SPEED = 0.5
"""Rule 8(b), speed: the leader's speed at or below this share of its cruise speed [1]."""
READABLE_15_DEG = 15.0
"""The scorecard's former, laxer 'readable' (15 degrees, or the speed at or below
READABLE_15_SPEED of cruise), still reported as ``readable_15``."""
READABLE_15_SPEED = 0.7
EARLY_TR = 5.0
"""Rule 16: 'early' = the alteration began at least this many t_r before the closest approach
(30 s for t_r = 6 s: the team's own scale; a ship's bridge would count minutes). The range
and the TCPA at the onset are reported too (``onset_range_m``, ``onset_tcpa_s``)."""
STAND_ON_TR = 10.0
"""Rule 17(a)(ii): a stand-on vessel keeps course and speed until the give-way vessel is
plainly not acting, taken as the TCPA at the onset of its alteration (at the velocities then)
this many t_r or less (half the 20 t_r
at which the rule-aware mode sees a risk; the same convention as its ``act_tr``, so the
scorecard and the mode agree on when acting is allowed; a choice, the Rules name no time).
Before detection the stand-on vessel cannot know (the scorecard's first version's bound)."""
RETURN_XTE_M = 25.0
"""The return to the path: the leader within this of the route [m], its heading within
ALTER_DEG of the route's course, after the closest approach (``returned_s``)."""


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
    :param fov_radius_m: the sensing range [m] (the team cannot act on what it does not see):
        d, or the AIS range where the team has AIS (``sensing.ais_range_m``).
    :param cruise_mps: the leader's cruise speed [m/s].

    Per target: ``cpa_m`` (closest hull distance of any USV), ``tcpa_s`` (its time from the
    run's start), ``detected_s`` (first time within d of a USV), the leader's alteration
    in the window from detection to the closest approach: ``onset_s`` (first heading more than
    ALTER_DEG off the route's course), ``onset_range_m`` and ``onset_tcpa_s`` (the hull
    distance between the leader and the target, and the TCPA at constant velocities, at the
    onset, the leader's velocity taken as the route's course at cruise speed, the one it was
    acting on: how early, Rule 16), ``alteration_deg`` (the largest deviation, signed by the
    side it first turned to: + port, - starboard), ``min_speed_ratio``; ``readable`` (Rule 8(b):
    READABLE_DEG or a speed ratio of READABLE_SPEED), ``readable_15`` (the former 15 degrees
    or 0.7), ``passed_astern`` (at the closest approach the leader was abaft the target's beam),
    ``returned_s`` (first time after the closest approach the leader was back on its route,
    RETURN_XTE_M and ALTER_DEG; None if never), ``max_swing_deg`` (the run's largest
    deviation of the leader's heading from the route's course, from when it first reached
    90 % of cruise speed); and the verdicts ``gave_way`` (a give-way vessel, Rules 13-16:
    acted readably, early, to starboard where Rules 14-15 ask it, astern of a crossing target
    (Rule 15: 'avoid crossing ahead'), and stayed clear) or ``stood_on`` (a stand-on vessel,
    Rule 17: kept course and speed until it could see the give-way vessel not acting, i.e.
    until detection, and altered only once the TCPA was STAND_ON_TR t_r or less, and did not
    turn to port for a vessel on its own port side; ``stand_on_faults`` names what failed),
    ``clear`` (hulls never closer than the safety margin); ``excused_by``: see
    :func:`excuse_multi_vessel`.
    """
    t = np.asarray(arrays['times_s'], dtype=float) - float(arrays['times_s'][0])
    pos = np.asarray(arrays['positions'], dtype=float)
    yaw = np.asarray(arrays['yaws'], dtype=float)[:, leader]
    speed = np.asarray(arrays['speeds'], dtype=float)[:, leader]
    obs = np.asarray(arrays['obstacles'], dtype=float)
    seg = route[1] - route[0]
    course = math.atan2(seg[1], seg[0])
    dev = np.degrees(wrap_to_pi(yaw - course))  # (elementwise on the array)
    lead = pos[:, leader]
    xte = cross_track_error(lead, np.asarray(route, dtype=float))
    up = np.nonzero(speed >= 0.9 * cruise_mps)[0]
    swing = float(np.abs(dev[int(up[0]):]).max()) if up.size else 0.0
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
        readable_15 = abs(alteration) >= READABLE_15_DEG or ratio <= READABLE_15_SPEED
        vel = _velocities(t, obs[:, k])
        on_range = on_tcpa = None
        if onset is not None:
            i_on = int(window.start) + int(off[0])
            on_range = float(hull[i_on, leader])
            # At the velocity it was sailing before it turned (the route's course at cruise):
            # its own turn, 5 degrees in already, would move the CPA it was acting on.
            own_v = cruise_mps * np.array([math.cos(course), math.sin(course)])
            on_tcpa = _tcpa(obs[i_on, k] - lead[i_on], vel[i_on] - own_v)
        # At the closest approach: the leader abaft the target's beam (behind it)?
        astern = bool(np.dot(lead[i_cpa] - obs[i_cpa, k], vel[i_cpa]) < 0.0)
        back = np.nonzero((np.arange(len(t)) > i_cpa) & (xte <= RETURN_XTE_M)
                          & (np.abs(dev) <= ALTER_DEG))[0]
        early = onset is not None and row['tcpa_s'] - onset >= EARLY_TR * t_r_s
        clear = row['cpa_m'] >= safety_margin_m
        # Where the target lies from the leader at detection: + port, - starboard.
        ref = i_det if i_det is not None else i_cpa
        lx, ly = pos[ref, leader]
        bearing = math.degrees(wrap_to_pi(math.atan2(obs[ref, k, 1] - ly, obs[ref, k, 0] - lx)
                                          - float(yaw[ref])))
        row.update({'onset_s': onset,
                    'onset_before_cpa_s': None if onset is None else row['tcpa_s'] - onset,
                    'onset_range_m': on_range, 'onset_tcpa_s': on_tcpa,
                    'alteration_deg': alteration, 'min_speed_ratio': ratio,
                    'relative_bearing_deg': float(bearing), 'readable': bool(readable),
                    'readable_15': bool(readable_15), 'early': bool(early),
                    'passed_astern': astern, 'clear': bool(clear),
                    'returned_s': float(t[back[0]]) if back.size else None,
                    'max_swing_deg': swing})
        if kind in GIVE_WAY:
            side_ok = kind not in STARBOARD_REQUIRED or alteration < 0.0 or (
                abs(alteration) < READABLE_DEG and ratio <= READABLE_SPEED)
            astern_ok = kind != 'crossing-give-way' or astern
            row['gave_way'] = bool(readable and early and clear and side_ok and astern_ok)
            row['stood_on'] = None
        elif kind in STAND_ON:
            to_port_for_port = onset is not None and alteration > READABLE_15_DEG and bearing > 0
            # And after it: an alteration only once the give-way vessel was plainly not acting
            # (Rule 17(a)(ii)): the TCPA at its onset at most STAND_ON_TR t_r. (With the AIS
            # range the target is seen from the start, and detection alone bounds nothing.)
            too_soon = on_tcpa is not None and on_tcpa > STAND_ON_TR * t_r_s
            faults = [why for why, bad in (('altered before detection', altered_before),
                                           ('too soon', too_soon),
                                           ('to port for a vessel on the port side',
                                            to_port_for_port), ('not clear', not clear))
                      if bad]
            row['stood_on'] = not faults
            row['stand_on_faults'] = ', '.join(faults)
            row['gave_way'] = None
        else:
            row['gave_way'] = row['stood_on'] = None
        rows.append(row)
    return excuse_multi_vessel(rows)


def excuse_multi_vessel(rows: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """
    Mark the stand-on rows of one run whose only fault is an alteration made for another ship.

    COLREGs name the duties toward one other vessel at a time; a vessel that must give way to
    one ship cannot keep its course for a second one, and the rules leave such a meeting to
    Rule 2(b) (special circumstances, a departure from the rules where necessary). Our
    reading, a choice: a stand-on row whose only fault is ``too soon`` (no alteration before
    detection, not to port for a vessel on the port side, clear) is *excused* when the
    leader's alteration is the one it made for another target of the run, i.e. the same
    onset, where that target's row is a kept give-way (``gave_way``) or a permitted stand-on
    action (``stood_on`` with an onset). ``excused_by`` is that target's number (None
    otherwise); ``stood_on`` stays the strict verdict; the tables report both.
    """
    for row in rows:
        row.setdefault('excused_by', None)
        row.setdefault('stand_on_faults', None)
        if row.get('stood_on') is not False or row.get('stand_on_faults') != 'too soon':
            continue
        for other in rows:
            if other is row or other['onset_s'] is None or other['onset_s'] != row['onset_s']:
                continue
            if other.get('gave_way') or other.get('stood_on'):
                row['excused_by'] = other['target']
                break
    return rows


def _velocities(t: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Return the velocities (T, 2) [m/s] of a sampled track (one-sided at the ends)."""
    if len(t) < 2:
        return np.zeros((len(t), 2))
    return np.gradient(xy, t, axis=0)


def _tcpa(r: np.ndarray, v: np.ndarray) -> float:
    """Return the time [s] to the closest approach of relative position r and velocity v."""
    return cpa(float(r[0]), float(r[1]), float(v[0]), float(v[1]))[1]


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
