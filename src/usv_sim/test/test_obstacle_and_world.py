"""The erratic obstacle turns once on detection; worlds and trials are reproducible."""

import math

import numpy as np
import pytest
from usv_msgs_py.domain import UsvState
from usv_sim.sim.obstacle import MovingObstacle, ObstacleConfig
from usv_sim.sim.scenario import load_scenario, Region
from usv_sim.sim.sensing import detect, SensingConfig
from usv_sim.sim.world import obstacle_configs, sample_region


def cruise(ob, usvs, seconds):
    headings = []
    for _ in range(int(seconds / 0.1)):
        ob.step(usvs, 0.1, 100_000_000)
        headings.append(ob.state.yaw)
    return headings


def test_erratic_turn_happens_once_on_detection_then_heading_returns():
    c = ObstacleConfig(1, (0.0, 1000.0), (0.0, 0.0), 8.0, 1.4, 'erratic', 0.8, 5.0, 150.0)
    ob = MovingObstacle(c)
    far = [UsvState(0.0, -2000.0, 0.0)]
    assert cruise(ob, far, 10.0)[-1] == ob.base_heading and ob.triggered_at_ns < 0
    near = [UsvState(0.0, ob.state.y - 140.0, 0.0)]
    headings = cruise(ob, near, 20.0)
    assert ob.triggered_at_ns > 0
    turned = max(h - ob.base_heading for h in headings)
    assert math.isclose(turned, 0.8, abs_tol=1e-9)  # the full turn, once
    assert math.isclose(headings[-1], ob.base_heading, abs_tol=1e-9)  # back on course
    assert all(abs(b - a) <= 1.4 * 0.1 + 1e-12 for a, b in zip(headings, headings[1:]))
    first = ob.triggered_at_ns
    cruise(ob, near, 20.0)
    assert ob.triggered_at_ns == first and ob.phase == 'done'  # never again
    assert ob.state.speed == 8.0


def test_straight_obstacle_never_turns():
    c = ObstacleConfig(1, (0.0, 1000.0), (0.0, 0.0), 8.0, 1.4, 'straight')
    ob = MovingObstacle(c)
    headings = cruise(ob, [UsvState(0.0, 900.0, 0.0)], 10.0)
    assert all(h == ob.base_heading for h in headings)


def test_sensing_fov_and_seeded_noise():
    usv = UsvState(0.0, 0.0, 0.0, stamp_ns=5)
    obs = [UsvState(100.0, 0.0, 0.0), UsvState(0.0, 151.0, 0.0)]
    assert [d.obstacle_id for d in detect(usv, obs, [3, 4], 150.0)] == [3]
    noisy = SensingConfig(noise_std_m=2.0)
    a = detect(usv, obs, [3, 4], 150.0, noisy, np.random.default_rng(1))
    b = detect(usv, obs, [3, 4], 150.0, noisy, np.random.default_rng(1))
    assert a == b and a[0].x != 100.0


def test_trials_draw_obstacle_starts_from_lambda_by_seed():
    sc = load_scenario('s1_n3')
    nominal = obstacle_configs(sc, 0, 0)[0]
    assert nominal == sc.obstacles[0].config
    t1, t1b, t2 = (obstacle_configs(sc, t, 7)[0] for t in (1, 1, 2))
    assert t1 == t1b and t1.start != t2.start
    assert t1.behavior == 'straight' and t1.goal == nominal.goal
    region = sc.obstacles[0].region
    rng = np.random.default_rng(0)
    for _ in range(200):
        x, y = sample_region(region, rng)
        u, v = x - region.center[0], y - region.center[1]
        c, s = math.cos(region.angle_rad), math.sin(region.angle_rad)
        a, b = region.semi_axes_m
        assert ((c * u + s * v) / a) ** 2 + ((-s * u + c * v) / b) ** 2 <= 1 + 1e-9
    assert isinstance(region, Region)


def _quadrants(points, region):
    u = points[:, 0] - region.center[0]
    v = points[:, 1] - region.center[1]
    c, s = math.cos(region.angle_rad), math.sin(region.angle_rad)
    a, b = region.semi_axes_m
    p, q = (c * u + s * v) / a, (-s * u + c * v) / b  # the ellipse's own unit frame
    return p, q


def test_region_draws_are_uniform_over_a_rotated_ellipse():
    region = Region((300.0, -200.0), (40.0, 120.0), 0.6)
    rng = np.random.default_rng(11)
    pts = np.array([sample_region(region, rng) for _ in range(4000)])
    p, q = _quadrants(pts, region)
    r2 = p ** 2 + q ** 2
    assert r2.max() <= 1 + 1e-9 and r2.max() > 0.99
    # Uniform in area: a quarter inside half the radius, a quarter in each quadrant.
    assert np.mean(r2 <= 0.25) == pytest.approx(0.25, abs=0.03)
    for sp, sq in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        assert np.mean((sp * p > 0) & (sq * q > 0)) == pytest.approx(0.25, abs=0.03)


def test_family_lane_shift_and_turn_side_follow_the_course():
    from usv_sim.sim.scenario import Family
    from usv_sim.sim.world import family_config

    rng = np.random.default_rng(0)
    # Heading east from (100, 50): port is north, so the lane moves by +offset in y.
    base = ObstacleConfig(9, (100.0, 50.0), (900.0, 50.0), speed_mps=6.0)
    fam = Family(('swerve',), (120.0, 120.0), (0.7, 0.7), 'starboard', (5.0, 5.0),
                 lane_offset_m=(12.0, 12.0))
    c = family_config(base, fam, rng)
    assert c.obstacle_id == 9 and c.turn_rad == -0.7 and c.hold_s == 5.0
    assert c.start == pytest.approx((100.0, 62.0)) and c.goal == pytest.approx((900.0, 62.0))
    # Heading north-east from (10, 20): port is north-west.
    base = ObstacleConfig(3, (10.0, 20.0), (110.0, 120.0))
    fam = Family(('zigzag',), (120.0, 120.0), (0.5, 0.5), 'port', (5.0, 5.0),
                 lane_offset_m=(-10.0, -10.0))
    c = family_config(base, fam, rng)
    k = 10.0 / math.sqrt(2.0)
    assert c.turn_rad == 0.5 and c.behavior == 'zigzag'
    assert c.start == pytest.approx((10.0 + k, 20.0 - k))
    assert c.goal == pytest.approx((110.0 + k, 120.0 - k))


def test_trials_draw_from_seed_plus_trial_and_keep_every_obstacle():
    sc = load_scenario('s1_n3_two_obstacles')
    assert obstacle_configs(sc, 2, 7) == obstacle_configs(sc, 1, 8)
    assert obstacle_configs(sc, 2, 7) != obstacle_configs(sc, 3, 7)
    for family in (False, True):
        drawn = obstacle_configs(sc, 3, 7, family)
        assert [c.obstacle_id for c in drawn] == [o.config.obstacle_id for o in sc.obstacles]
    # A lambda draw moves the start only; the scalar keys stay the nominal ones.
    nominal, drawn = sc.obstacles[0].config, obstacle_configs(sc, 3, 7)[0]
    assert (drawn.turn_rad, drawn.hold_s, drawn.trigger_range_m) == (
        nominal.turn_rad, nominal.hold_s, nominal.trigger_range_m)


def test_the_team_starts_in_formation_facing_the_first_leg_at_rest():
    from usv_msgs_py.domain import WaypointPath
    from usv_sim.sim.world import start_states

    sc = load_scenario('s1_n3')
    path = WaypointPath.from_points([(100.0, 200.0), (130.0, 240.0), (0.0, 500.0)])
    states = start_states(sc, path)
    course = math.atan2(40.0, 30.0)
    c, s = 0.6, 0.8
    for u in sc.usvs:
        along, across = u.offset_m
        st = states[u.usv_id]
        assert (st.x, st.y) == pytest.approx((100.0 + c * along - s * across,
                                              200.0 + s * along + c * across))
        assert st.yaw == pytest.approx(course)
        assert (st.speed, st.yaw_rate, st.stamp_ns) == (0.0, 0.0, sc.start_ns)
    assert (states[sc.leader_id].x, states[sc.leader_id].y) == (100.0, 200.0)
    assert len({(round(st.x, 6), round(st.y, 6)) for st in states.values()}) == 3


def test_world_ticks_observes_the_true_state_and_failsafes_a_usv_without_command():
    from usv_msgs_py.domain import Command, WaypointPath
    from usv_sim.sim.world import World

    sc = load_scenario('s1_n3')
    path = WaypointPath.from_points([(1961.0, 2490.0), (1664.0, 3859.0)])
    world = World(sc, path, trial=1)
    assert world.obstacles[0].config == obstacle_configs(sc, 1, sc.seed)[0]  # not the family
    assert World(sc, path).obstacles[0].config == sc.obstacles[0].config  # trial 0: nominal
    family = World(sc, path, trial=1, family=True)
    assert family.obstacles[0].config == obstacle_configs(sc, 1, sc.seed, True)[0]
    assert family.obstacles[0].config != world.obstacles[0].config
    # Tick 0 is the scenario's start_time (2025-01-01T12:00:00Z by default), in ns.
    assert sc.start_ns == 1_735_732_800 * 1_000_000_000
    assert (world.tick, world.stamp_ns, world.time_s) == (0, sc.start_ns, 0.0)
    for _ in range(20):
        world.step({i: Command(5.0, 0.01) for i in sc.usv_ids})
    obs = world.observe()
    assert world.tick == 20 and obs.stamp_ns == sc.start_ns + 20 * 100_000_000
    assert obs.time_s == world.time_s == pytest.approx(2.0)
    assert all(o.state.stamp_ns == obs.stamp_ns for o in world.obstacles)
    assert world.goal_time_s is None
    for i in sc.usv_ids:
        true, seen = obs.truth[i], obs.team[i]
        assert true == world.states[i] and true.speed > 0.0
        assert (seen.x, seen.y, seen.speed, seen.yaw_rate, seen.stamp_ns) == (
            true.x, true.y, true.speed, true.yaw_rate, true.stamp_ns)
        assert seen.yaw == pytest.approx(true.yaw, abs=1e-15)
    before = {i: s.speed for i, s in world.states.items()}
    world.step({1: Command(5.0, 0.0)})          # 2 and 3 have no command: failsafe
    assert world.states[1].speed == 5.0
    for i in (2, 3):
        assert world.states[i].speed < before[i] and world.states[i].yaw_rate == 0.0


def test_sensing_noise_is_reproducible_per_seed_and_trial():
    import dataclasses

    from usv_msgs_py.domain import WaypointPath
    from usv_sim.sim.world import World

    sc = load_scenario('s1_n3')
    sc = dataclasses.replace(sc, sensing=SensingConfig(noise_std_m=3.0))
    path = WaypointPath.from_points([(1961.0, 2490.0), (1664.0, 3859.0)])

    def seen(trial):
        world = World(sc, path, trial=trial)
        world.states = {i: dataclasses.replace(s, x=1620.0, y=3700.0)
                        for i, s in world.states.items()}
        return world.observe().detections[1]

    a, b = seen(0), seen(0)
    assert a and a == b and a != seen(1)


def test_the_run_does_not_depend_on_the_date_of_tick_0():
    """Stamps are ns since the epoch; the core's clock counts from the hour (time origin)."""
    from dataclasses import replace

    import numpy as np
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import parse_start_time

    sc = replace(load_scenario('s1_n3'), duration_s=110.0)
    base = run(replace(sc, start_ns=0), 'eaw', trial=1).trace.arrays()
    noon = run(sc, 'eaw', trial=1).trace.arrays()
    odd = run(replace(sc, start_ns=parse_start_time('2031-03-04T05:06:07.891Z')), 'eaw',
              trial=1).trace.arrays()
    assert np.array_equal(noon['times_s'], base['times_s'])
    assert base['times_s'][0] == 0.0 and base['times_s'][-1] == pytest.approx(110.0)
    # On a whole hour the arithmetic is that of tick 0 = 0 exactly; elsewhere within rounding.
    assert np.array_equal(noon['positions'], base['positions'])
    assert np.allclose(odd['positions'], base['positions'], rtol=0.0, atol=1e-6)
    assert np.max(base['w_s'][:-1]) > 0.0  # the obstacle was seen (predictions used time)
