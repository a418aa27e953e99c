"""Cubic path prediction: exact on straight runs, close on turns, silent when it cannot tell."""

import math

import numpy as np
import pytest
from usv_guidance.prediction import ObstacleTrack


def test_straight_track_is_extrapolated_exactly():
    track = ObstacleTrack(1, window=20)
    v, heading = 8.0, math.radians(-100.0)
    for k in range(20):
        t = 10.0 + 0.1 * k
        track.add(t, 500.0 + v * math.cos(heading) * t, 300.0 + v * math.sin(heading) * t)
    pts = track.predict(delta_s_m=120.0, z_points=6)
    t_last = 10.0 + 1.9
    x0 = 500.0 + v * math.cos(heading) * t_last
    y0 = 300.0 + v * math.sin(heading) * t_last
    for z, (x, y) in enumerate(pts, start=1):
        s = 120.0 * z / 6
        assert math.hypot(x - (x0 + s * math.cos(heading)), y - (y0 + s * math.sin(heading))) \
            < 1e-6


def test_constant_turn_within_tolerance():
    # 8 m/s on a 200 m radius (0.04 rad/s): predicted 60 m ahead within 1 m of the circle.
    track = ObstacleTrack(1, window=20)
    v, radius = 8.0, 200.0
    w = v / radius
    for k in range(20):
        t = 0.1 * k
        track.add(t, radius * math.sin(w * t), radius * (1 - math.cos(w * t)))
    pts = track.predict(delta_s_m=60.0, z_points=3)
    t_last = 1.9
    for z, (x, y) in enumerate(pts, start=1):
        a = w * t_last + (60.0 * z / 3) / radius
        assert math.hypot(x - radius * math.sin(a), y - radius * (1 - math.cos(a))) < 1.0


def test_too_few_points_or_at_rest_gives_none():
    track = ObstacleTrack(1)
    for k in range(3):
        assert track.add(float(k), 1.0 * k, 0.0)
    assert track.predict(100.0, 5) is None
    still = ObstacleTrack(2)
    for k in range(6):
        still.add(float(k), 5.0, 5.0)
    assert still.predict(100.0, 5) is None


def test_out_of_order_and_non_finite_detections_are_refused():
    track = ObstacleTrack(1)
    assert track.add(1.0, 0.0, 0.0)
    assert not track.add(1.0, 1.0, 0.0)
    assert not track.add(0.5, 1.0, 0.0)
    assert not track.add(2.0, math.nan, 0.0)
    assert not track.add(math.inf, 0.0, 0.0)
    assert len(track) == 1


def test_window_must_fit_a_cubic():
    with pytest.raises(ValueError):
        ObstacleTrack(1, window=3)


def test_noisy_track_stays_finite():
    rng = np.random.default_rng(3)
    track = ObstacleTrack(1, window=20)
    for k in range(20):
        track.add(0.1 * k, 8.0 * 0.1 * k + rng.normal(0, 2), rng.normal(0, 2))
    pts = track.predict(100.0, 5)
    assert pts is not None and np.isfinite(pts).all()


def _turning_track(v=8.0, radius=60.0, samples=20):
    track = ObstacleTrack(1, window=20)
    w = v / radius
    for k in range(samples):
        t = 0.1 * k
        track.add(t, radius * math.sin(w * t), radius * (1 - math.cos(w * t)))
    return track, w, 0.1 * (samples - 1)


def test_ctr_model_follows_a_steady_turn_where_the_cubic_drifts():
    # A sharp turn (60 m radius at 8 m/s, 0.13 rad/s), predicted 100 m (12.5 s) ahead.
    track, w, t_last = _turning_track()
    radius = 60.0
    truth = []
    for z in range(1, 6):
        a = w * t_last + (100.0 * z / 5) / radius
        truth.append((radius * math.sin(a), radius * (1 - math.cos(a))))
    truth = np.array(truth)
    ctr = track.predict(100.0, 5, model='ctr')
    cubic = track.predict(100.0, 5, model='cubic')
    err_ctr = np.hypot(*(ctr - truth).T).max()
    err_cubic = np.hypot(*(cubic - truth).T).max()
    assert err_ctr < 1.0  # 1 % of the 100 m predicted
    assert err_cubic > 5.0 * err_ctr  # 3.7 m against 0.53 m here


def test_ctr_model_is_exact_on_a_straight_run_and_motion_reads_the_fit():
    track = ObstacleTrack(1, window=20)
    for k in range(20):
        t = 0.1 * k
        track.add(t, 100.0 + 6.0 * t, 50.0 - 8.0 * t)
    m = track.motion()
    assert (m.vx, m.vy, m.turn_rate) == pytest.approx((6.0, -8.0, 0.0), abs=1e-6)
    assert (m.x, m.y) == pytest.approx((100.0 + 6.0 * 1.9, 50.0 - 8.0 * 1.9))
    pts = track.predict(50.0, 5, model='ctr')
    for z, (x, y) in enumerate(pts, start=1):
        s = 10.0 * z
        assert (x, y) == pytest.approx((m.x + 0.6 * s, m.y - 0.8 * s), abs=1e-6)


def test_motion_of_short_tracks():
    track = ObstacleTrack(1)
    assert track.motion() is None
    track.add(0.0, 1.0, 2.0)
    assert track.motion() == (1.0, 2.0, 0.0, 0.0, 0.0)
    track.add(0.5, 2.0, 2.0)
    assert track.motion() == pytest.approx((2.0, 2.0, 2.0, 0.0, 0.0))
