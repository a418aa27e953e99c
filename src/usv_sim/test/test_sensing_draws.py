"""Sensing's random errors are the seeded generator's draws, in a fixed order, and no others."""

import math

import numpy as np
import pytest
from usv_msgs_py.domain import UsvState
from usv_sim.sim.sensing import (ais_report, detect_sources, NavigationConfig, NavigationErrors,
                                 SensingConfig)

ME = UsvState(10.0, 20.0, 0.3, 4.0, 0.0, 7_000_000_000)
FOV = 100.0


def _obstacles():
    """Return obstacles: in the FOV, one exactly on its edge, beyond it (AIS only), far away."""
    at = [(40.0, 60.0), (10.0, 120.0), (-30.0, 10.0), (150.0, 20.0), (60.0, 30.0),
          (10.0, 400.0), (5000.0, 0.0)]
    ids = [11, 12, 13, 14, 15, 16, 17]
    return [UsvState(x, y, 0.5 * k, 5.0) for k, (x, y) in enumerate(at)], ids


def _same(got, want):
    """Return True when two lists of (id, x, y) hold the same ids, positions within 1e-9 m."""
    return ([g[0] for g in got] == [w[0] for w in want]
            and np.allclose([g[1:] for g in got], [w[1:] for w in want], rtol=0.0, atol=1e-9))


def _radar_by_hand(config, seed, nav_error=(0.0, 0.0, 0.0), ais_draws=0):
    """Replay the radar's draws: per obstacle within the FOV, a drop draw, then the noise."""
    rng = np.random.default_rng(seed)
    obstacles, ids = _obstacles()
    out = []
    for oid, ob in zip(ids, obstacles):
        if math.hypot(ob.x - ME.x, ob.y - ME.y) > FOV:
            continue
        dx, dy, dpsi = nav_error
        rng_rel, bearing = math.hypot(ob.x - ME.x, ob.y - ME.y), math.atan2(ob.y - ME.y,
                                                                            ob.x - ME.x)
        # What the radar measures is relative to the hull: placed from the estimated pose.
        x = ME.x + dx + rng_rel * math.cos(bearing + dpsi)
        y = ME.y + dy + rng_rel * math.sin(bearing + dpsi)
        if rng.random() < config.drop_probability:
            continue
        if config.noise_std_m > 0.0:
            n = rng.normal(0.0, config.noise_std_m, 2)
            x, y = x + n[0], y + n[1]
        out.append((oid, x, y))
    return out


def _radar(config, seed, nav_error=None):
    obstacles, ids = _obstacles()
    got = detect_sources(ME, obstacles, ids, FOV, config, np.random.default_rng(seed), nav_error)
    assert all(radar for radar, _ in got)
    assert all(o.stamp_ns == ME.stamp_ns for _, o in got)
    return [(o.obstacle_id, o.x, o.y) for _, o in got]


@pytest.mark.parametrize('config', [
    SensingConfig(noise_std_m=2.0, drop_probability=0.3),
    SensingConfig(noise_std_m=0.5),                     # noise alone (under 1 m)
    SensingConfig(drop_probability=0.4),                # drops alone: no noise is drawn
])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_the_radar_draws_a_drop_then_the_noise_per_target_in_order(config, seed):
    want = _radar_by_hand(config, seed)
    assert _same(_radar(config, seed), want)
    # The target exactly on the FOV's edge is seen (d <= the radius); a drop loses one target,
    # not the rest.
    assert 12 in [i for i, _, _ in _radar(SensingConfig(), 0)]


def test_the_radar_places_a_target_from_the_estimated_pose():
    nav = (1.0, -2.0, 0.1)
    config = SensingConfig(noise_std_m=2.0, drop_probability=0.3)
    for seed in (1, 2):
        assert _same(_radar(config, seed, nav), _radar_by_hand(config, seed, nav))


def test_noise_without_a_generator_is_refused_but_ais_noise_only_when_ais_is_on():
    obstacles, ids = _obstacles()
    with pytest.raises(ValueError, match='^sensing noise or drops need a seeded numpy Generator$'):
        detect_sources(ME, obstacles, ids, FOV, SensingConfig(drop_probability=0.1))
    with pytest.raises(ValueError, match='^AIS noise or drops need a seeded numpy Generator$'):
        detect_sources(ME, obstacles, ids, FOV, SensingConfig(ais_range_m=0.5,
                                                              ais_noise_std_m=3.0))
    # AIS off (range 0): its noise settings need nothing.
    got = detect_sources(ME, obstacles, ids, FOV, SensingConfig(ais_noise_std_m=3.0,
                                                                ais_drop_probability=0.5))
    assert [o.obstacle_id for _, o in got] == [11, 12, 13, 15]


def _ais_by_hand(config, seed):
    """Replay AIS beyond the FOV: per target within range, a drop draw, then the noise."""
    rng = np.random.default_rng(seed)
    noisy = config.ais_noise_std_m > 0.0 or config.ais_drop_probability > 0.0
    obstacles, ids = _obstacles()
    out = []
    for oid, ob in zip(ids, obstacles):
        d = math.hypot(ob.x - ME.x, ob.y - ME.y)
        if d <= FOV or d > config.ais_range_m:
            continue
        if noisy and rng.random() < config.ais_drop_probability:
            continue
        lag = config.ais_latency_s  # where the target was when it sent the report
        x, y = ob.x - 5.0 * math.cos(ob.yaw) * lag, ob.y - 5.0 * math.sin(ob.yaw) * lag
        if noisy and config.ais_noise_std_m > 0.0:
            n = rng.normal(0.0, config.ais_noise_std_m, 2)
            x, y = x + n[0], y + n[1]
        out.append((oid, x, y))
    return out


@pytest.mark.parametrize('config', [
    SensingConfig(ais_range_m=1000.0, ais_noise_std_m=3.0, ais_drop_probability=0.3,
                  ais_latency_s=2.0),
    SensingConfig(ais_range_m=1000.0, ais_noise_std_m=0.5),          # noise alone
    SensingConfig(ais_range_m=1000.0, ais_drop_probability=0.5),     # drops alone
    SensingConfig(ais_range_m=1000.0, ais_latency_s=3.0),            # clean, late
])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_ais_reports_beyond_the_fov_are_the_generators_draws(config, seed):
    obstacles, ids = _obstacles()
    got = detect_sources(ME, obstacles, ids, FOV, config, np.random.default_rng(seed))
    ais = [(o.obstacle_id, o.x, o.y) for radar, o in got if not radar]
    assert _same(ais, _ais_by_hand(config, seed))
    assert [o.obstacle_id for radar, o in got if radar] == [11, 12, 13, 15]
    lag_ns = int(round(config.ais_latency_s * 1e9))
    assert all(o.stamp_ns == ME.stamp_ns - lag_ns for radar, o in got if not radar)


def test_clean_ais_leaves_the_radars_draws_alone():
    # AIS in range but clean, the radar noisy: the radar's draws are the same as with no AIS.
    config = SensingConfig(noise_std_m=2.0, drop_probability=0.3)
    with_ais = SensingConfig(noise_std_m=2.0, drop_probability=0.3, ais_range_m=1000.0)
    obstacles, ids = _obstacles()
    order = [3, 0, 5, 1, 2, 4, 6]  # targets beyond the FOV come first
    obs, oids = [obstacles[k] for k in order], [ids[k] for k in order]
    a = detect_sources(ME, obs, oids, FOV, config, np.random.default_rng(4))
    b = detect_sources(ME, obs, oids, FOV, with_ais, np.random.default_rng(4))
    assert [r for r in b if r[0]] == a
    assert [o.obstacle_id for radar, o in b if not radar] == [14, 16]


def test_an_ais_report_without_a_generator_is_exact():
    ob = UsvState(100.0, 0.0, math.pi / 2.0, 4.0)  # heading north at 4 m/s
    r = ais_report(ME, ob, 3, SensingConfig(ais_noise_std_m=5.0, ais_drop_probability=0.9,
                                            ais_latency_s=1.5), None)
    assert (r.obstacle_id, r.x, r.y, r.stamp_ns) == (3, 100.0, pytest.approx(-6.0),
                                                     ME.stamp_ns - 1_500_000_000)


def test_navigation_errors_are_the_gauss_markov_steps_of_the_generators_draws():
    config = NavigationConfig(position_noise_std_m=2.0, heading_noise_std_rad=0.05,
                              correlation_time_s=0.5)
    nav = NavigationErrors(config, [3, 1], 0.1, np.random.default_rng(9))
    assert nav.config is config
    rng = np.random.default_rng(9)
    sigma = np.array([2.0, 2.0, 0.05])
    want = {3: sigma * rng.normal(0.0, 1.0, 3), 1: sigma * rng.normal(0.0, 1.0, 3)}
    for i in (3, 1):
        assert nav.errors[i] == pytest.approx(tuple(want[i]), abs=1e-12)
    a = math.exp(-0.1 / 0.5)
    b = math.sqrt(1.0 - a * a)
    for _ in range(2):
        nav.advance()
        for i in (3, 1):
            want[i] = a * want[i] + b * sigma * rng.normal(0.0, 1.0, 3)
            assert nav.errors[i] == pytest.approx(tuple(want[i]), abs=1e-12)
    truth = UsvState(5.0, 6.0, 3.0, 2.0, 0.1, 123)
    nav.errors[3] = (1.0, -1.0, 0.5)
    est = nav.estimate(3, truth)
    assert (est.x, est.y, est.speed, est.yaw_rate, est.stamp_ns) == (6.0, 5.0, 2.0, 0.1, 123)
    assert est.yaw == pytest.approx(3.5 - 2.0 * math.pi)  # wrapped into (-pi, pi]
