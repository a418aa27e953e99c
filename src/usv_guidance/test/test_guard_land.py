"""The guard's land check over ``land_horizon_s`` (a hull that turns slowly near a shore)."""

import math

import numpy as np
import pytest
from usv_guidance.guard import GuardParams, SafetyGuard
from usv_guidance.prediction import Motion
from usv_msgs_py.domain import Command, UsvLimits, UsvState

LIMITS = UsvLimits(t_r_s=60.0, v_max_mps=2.5)  # omega_max 1/6 rad/s, a_max 1/3 m/s^2
HORIZON_S = math.pi / 20.0 * 60.0              # a quarter turn: 9.42 s


def shore(x_land):
    """Land east of x = ``x_land``: the signed distance from it [m] (inf: none)."""
    return lambda pts: x_land - np.asarray(pts, dtype=float).reshape(-1, 2)[:, 0]


def guard(x_land, **kw):
    params = GuardParams(**{'land_horizon_s': HORIZON_S, 'land_margin_m': 10.0, **kw})
    return SafetyGuard(params, LIMITS, 1.0, None, shore(x_land))


def me(x=0.0, y=0.0, yaw=0.0, speed=2.5, stamp_ns=0):
    return UsvState(x, y, yaw, speed, 0.0, stamp_ns)


def ahead(speed=2.5):
    return Command(speed=speed, yaw_rate=0.0, stamp_ns=0)


def test_a_command_onto_a_shore_within_a_quarter_turn_is_replaced_to_starboard():
    g = guard(30.0, hold_s=1.0)  # (held: the chosen maneuver can be read back)
    # Straight on at 2.5 m/s, every other sample to 8.5 s: 21.25 m, 8.75 m off (< 10 m).
    straight = g.rollout(me(), np.array([0.0]), np.array([2.5]))
    assert g.land_slack(me(), straight)[0] == pytest.approx(30.0 - 10.0 - 21.25)
    r = g.check(me(), ahead(), 0.0, [])
    assert r.state == 'safe' and r.command.yaw_rate < 0.0
    heading, speed, _ = g._held
    chosen = g.rollout(me(), np.array([heading]), np.array([speed]))
    assert g.land_slack(me(), chosen)[0] >= 0.0
    # The guard as it was (land_horizon_s 0): nothing tracked, nothing checked.
    old = SafetyGuard(GuardParams(land_margin_m=10.0), LIMITS, 1.0, None, shore(30.0))
    assert old.check(me(), ahead(), 0.0, []).state == 'pass'
    assert old.land_slack(me(), straight)[0] == math.inf


def test_a_shore_beyond_the_quarter_turn_or_astern_lets_the_command_pass():
    assert guard(60.0).check(me(), ahead(), 0.0, []).state == 'pass'  # 36 m left
    g = guard(30.0)
    # Inside the margin (5 m off) but sailing away, or along it at 5 m: no closer than now.
    assert g.check(me(25.0, yaw=math.pi), ahead(), 0.0, []).state == 'pass'
    assert g.check(me(25.0, yaw=math.pi / 2), ahead(), 0.0, []).state == 'pass'
    # ... but not a hair toward it.
    assert g.check(me(25.0, yaw=math.pi / 2 - 0.05), ahead(), 0.0, []).state != 'pass'


def test_aground_the_guard_takes_the_maneuver_that_goes_least_deep():
    g = guard(30.0)
    r = g.check(me(35.0), ahead(), 0.0, [])  # 5 m onto land, heading further in
    assert r.state == 'emergency'
    slack = g.land_slack(me(35.0), g.rollout(me(35.0), g.dpsi, g.speeds))
    best = int(np.argmax(slack))
    assert g.speeds[best] == 0.0 and abs(g.dpsi[best]) == pytest.approx(math.radians(120.0))
    assert r.command.speed == 0.0 and abs(r.command.yaw_rate) == pytest.approx(1.0 / 6.0)


def test_an_obstacle_to_give_way_to_with_the_shore_to_starboard_gives_way_to_port():
    # Northbound 15 m off a shore to the east; a 3 m/s craft dead ahead, southbound.
    here = me(15.0, 0.0, math.pi / 2)
    obstacle = Motion(15.0, 150.0, 0.0, -3.0, 0.0)
    kw = {'horizon_tr': 0.5, 'cpa_extension_tr': 0.0}
    blind = SafetyGuard(GuardParams(**kw), LIMITS, 1.0)
    r = blind.check(here, ahead(), 0.0, [obstacle])
    assert r.state == 'safe' and r.command.yaw_rate < 0.0  # starboard: into the shore
    g = guard(30.0, **kw)
    r = g.check(here, ahead(), 0.0, [obstacle])
    assert r.state == 'safe' and r.command.yaw_rate > 0.0  # port, clear of the shore


def test_a_held_maneuver_that_now_runs_onto_land_is_dropped():
    g = guard(1000.0, hold_s=30.0)
    obstacle = Motion(0.0, 150.0, 0.0, -3.0, 0.0)
    here = me(0.0, 0.0, math.pi / 2)
    first = g.check(here, ahead(), 0.0, [obstacle])
    assert first.state == 'safe' and g._held is not None
    # The same moment with a shore 12 m to the held turn's side: judged afresh.
    side = 1.0 if first.command.yaw_rate < 0.0 else -1.0  # starboard: east
    g.land_clearance = lambda pts: 12.0 - side * np.asarray(pts, float).reshape(-1, 2)[:, 0]
    again = g.check(here, ahead(), 0.0, [obstacle])
    assert np.sign(again.command.yaw_rate) != np.sign(first.command.yaw_rate)


def test_an_emergency_keeps_off_land_before_it_keeps_the_obstacles_margin():
    # Northbound 15 m off a shore to the east; a craft close ahead, closing: no maneuver
    # keeps 30 m from it, and the blind guard's best margin runs onto the shore.
    here = me(15.0, 0.0, math.pi / 2)
    obstacle = Motion(10.0, 25.0, -0.5, -3.0, 0.0)
    kw = {'horizon_tr': 0.5, 'cpa_extension_tr': 0.0}
    g = guard(30.0, **kw)
    paths = g.rollout(here, g.dpsi, g.speeds)
    slack = g.land_slack(here, paths)
    ob, _, _ = g.obstacle_paths([obstacle])
    closest = np.hypot(paths[:, None, :, 0] - ob[None, :, :, 0],
                       paths[:, None, :, 1] - ob[None, :, :, 1]).min(axis=(1, 2))
    assert closest.max() < 30.0
    blind = SafetyGuard(GuardParams(**kw), LIMITS, 1.0)
    r = blind.check(here, ahead(), 0.0, [obstacle])
    k_blind = int(np.argmax(closest))
    assert r.state == 'emergency' and r.command == blind._command(here, k_blind)
    assert slack[k_blind] < 0.0
    r = g.check(here, ahead(), 0.0, [obstacle])
    clear = np.nonzero(slack >= 0.0)[0]
    k = int(clear[np.argmax(closest[clear])])
    assert r.state == 'emergency' and r.command == g._command(here, k)
    # With the shore everywhere too close, the least close of all.
    r = g.check(me(35.0), ahead(), 0.0, [obstacle])
    assert r.command == g._command(me(35.0), int(np.argmax(
        g.land_slack(me(35.0), g.rollout(me(35.0), g.dpsi, g.speeds)))))


def test_the_guidance_drifts_the_land_check_with_its_short_window_estimate():
    # A leader heading north on a path that runs north-north-east, crabbing along it: it
    # slides east at 1 m/s across its heading (a hull after a hard turn, or a current). A
    # shore 60 m east; only the 10 s drift estimate sees it coming within the horizon.
    from usv_guidance.guidance import UsvGuidance
    from usv_guidance.land import LandField
    from usv_guidance.params import GuidanceParams
    from usv_msgs_py.domain import WaypointPath
    from usv_planner.map_io import HarborMap

    occ = np.zeros((400, 400), dtype=np.int8)
    occ[:, 260:] = 100                              # land from x = 60 m (1 m cells)
    land = LandField(HarborMap(occ, 1.0, (-200.0, -200.0, 0.0)))
    path = WaypointPath.from_points([(-40.0, -200.0), (0.0, -100.0), (76.0, 90.0)])

    def states(window_s):
        guard_ = GuardParams(land_horizon_s=HORIZON_S * 3.0, land_margin_m=10.0,
                             land_drift_window_s=window_s)
        g = UsvGuidance(1, 1, LIMITS, 'eaw', GuidanceParams(), path, 0.1, land, guard_)
        out = []
        for k in range(150):                        # 15 s; x from 0 to 15 m, on the path
            t_ns = k * 100_000_000
            me = UsvState(0.1 * k, -100.0 + 0.25 * k, math.pi / 2, 2.5, 0.0, t_ns)
            out.append(g.step({1: me}, []).guard_state)
        return out

    slid = states(10.0)
    assert set(slid[:100]) == {'pass'}              # the estimate needs its 10 s
    assert 'pass' not in slid[110:]                 # then the shore comes by the drift
    assert set(states(0.0)) == {'pass'}             # along heading: it never comes


def test_the_land_samples_every_other_one_within_the_horizon():
    # Times 0.5, 1.0, 1.5 s within 1.5 s (exactly): samples 0 and 2; a short horizon
    # still checks (any land_horizon_s > 0 turns the check on).
    g = SafetyGuard(GuardParams(land_horizon_s=1.5, step_s=0.5), LIMITS, 1.0, None, shore(9.0))
    assert list(g._land_steps) == [0, 2]
    g = SafetyGuard(GuardParams(land_horizon_s=0.5, land_margin_m=0.0), LIMITS, 1.0, None,
                    shore(1.0))
    assert list(g._land_steps) == [0] and g.land_clearance is not None
    # 0.5 s at 2.5 m/s: 1.25 m, past the shore at 1 m.
    assert g.check(me(), ahead(), 0.0, []).state != 'pass'


def test_the_land_check_drifts_with_the_land_drift_not_the_rollouts():
    g = guard(30.0)
    north = me(0.0, 0.0, math.pi / 2)               # along the shore, 30 m off
    assert g.check(north, ahead(), 0.0, []).state == 'pass'
    # Sliding east at 3 m/s (the short estimate): 25.5 m east in 8.5 s, too close.
    r = g.check(north, ahead(), 0.0, [], land_drift=(3.0, 0.0))
    assert r.state == 'safe' and r.command.yaw_rate > 0.0  # to port, away from the shore
    # The rollouts' drift is replaced, not added to: judged with the land drift alone.
    assert g.check(north, ahead(), 0.0, [], drift=(3.0, 0.0),
                   land_drift=(0.0, 0.0)).state == 'pass'
    assert g.check(north, ahead(), 0.0, [], drift=(0.0, 3.0),
                   land_drift=(3.0, 3.0)).state != 'pass'
    # ... in both axes: a shore to the north, sailing east along it.
    h = SafetyGuard(GuardParams(land_horizon_s=HORIZON_S, land_margin_m=10.0), LIMITS, 1.0,
                    None, lambda p: 30.0 - np.asarray(p, float).reshape(-1, 2)[:, 1])
    east = me(0.0, 15.0, 0.0)                       # 15 m off
    assert h.check(east, ahead(), 0.0, []).state == 'pass'
    assert h.check(east, ahead(), 0.0, [], drift=(0.0, 3.0),
                   land_drift=(0.0, 0.0)).state == 'pass'
    assert h.check(east, ahead(), 0.0, [], drift=(3.0, 0.0),
                   land_drift=(0.0, 3.0)).state != 'pass'


def test_a_held_maneuver_clear_of_land_is_kept_after_the_obstacle_is_gone():
    g = guard(1000.0, hold_s=30.0)
    here = me(0.0, 0.0, math.pi / 2)
    first = g.check(here, ahead(), 0.0, [Motion(0.0, 150.0, 0.0, -3.0, 0.0)])
    assert first.state == 'safe'
    # Nothing tracked now: without the hold the field's command would pass.
    again = g.check(here, ahead(), 0.0, [], land_drift=(0.0, 0.0))
    assert again.state == 'safe' and again.command == first.command


def test_the_emergency_choices_off_the_first_maneuver_of_the_grid():
    # The mirror image of the emergency above (the shore to port) and an aground hull
    # heading 17 degrees off the shore's normal: neither answer is the grid's first.
    kw = {'horizon_tr': 0.5, 'cpa_extension_tr': 0.0}
    here = me(-15.0, 0.0, math.pi / 2)
    obstacle = Motion(-10.0, 25.0, 0.5, -3.0, 0.0)
    g = SafetyGuard(GuardParams(land_horizon_s=HORIZON_S, land_margin_m=10.0, **kw), LIMITS,
                    1.0, None, lambda p: np.asarray(p, float).reshape(-1, 2)[:, 0] + 30.0)
    paths = g.rollout(here, g.dpsi, g.speeds)
    slack = g.land_slack(here, paths)
    ob, _, _ = g.obstacle_paths([obstacle])
    closest = np.hypot(paths[:, None, :, 0] - ob[None, :, :, 0],
                       paths[:, None, :, 1] - ob[None, :, :, 1]).min(axis=(1, 2))
    clear = np.nonzero(slack >= 0.0)[0]
    k = int(clear[np.argmax(closest[clear])])
    assert k != 0 and slack[int(np.argmax(closest))] < 0.0
    r = g.check(here, ahead(), 0.0, [obstacle])
    assert r.state == 'emergency' and r.command == g._command(here, k)
    g = guard(30.0)
    aground = me(35.0, yaw=0.3)
    slack = g.land_slack(aground, g.rollout(aground, g.dpsi, g.speeds))
    k = int(np.argmax(slack))
    assert k != 0 and g.dpsi[k] > 0.0 and g.speeds[k] == 0.0
    r = g.check(aground, ahead(), 0.0, [])
    assert r.state == 'emergency' and r.command == g._command(aground, k)
