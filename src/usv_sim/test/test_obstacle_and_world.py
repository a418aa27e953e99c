"""The erratic obstacle turns once on detection; worlds and trials are reproducible."""

import math

import numpy as np
from usv_msgs_py.domain import UsvState
from usv_sim.obstacle import MovingObstacle, ObstacleConfig
from usv_sim.scenario import load_scenario, Region
from usv_sim.sensing import detect, SensingConfig
from usv_sim.world import obstacle_configs, sample_region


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
