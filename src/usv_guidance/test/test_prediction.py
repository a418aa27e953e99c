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
    track.add(30.0, 1.0, 2.0)
    assert track.motion() == (1.0, 2.0, 0.0, 0.0, 0.0)
    track.add(30.5, 2.0, 2.0)
    assert track.motion() == pytest.approx((2.0, 2.0, 2.0, 0.0, 0.0))
    track.add(31.5, 2.0, 5.0)  # the newest two only: 3 m north in 1 s
    assert track.motion() == pytest.approx((2.0, 5.0, 0.0, 3.0, 0.0))


def _turning(track, n, t0=0.0, dt=0.1, v=8.0, radius=60.0):
    w = v / radius
    for k in range(n):
        t = t0 + dt * k
        track.add(t, 100.0 + radius * math.sin(w * t), -50.0 + radius * (1 - math.cos(w * t)))
    return track


def test_window_of_four_is_enough_and_three_is_refused_saying_why():
    assert _turning(ObstacleTrack(3, window=4), 4).predict(30.0, 3) is not None
    with pytest.raises(ValueError, match='window of >= 4 detections, got 3'):
        ObstacleTrack(1, window=3)
    assert ObstacleTrack(42).obstacle_id == 42


def test_a_full_window_slides_and_predicts_as_a_fresh_track_of_its_last_detections():
    w = 8.0 / 60.0
    pts = [(0.1 * k, 100.0 + 60.0 * math.sin(w * 0.1 * k),
            -50.0 + 60.0 * (1 - math.cos(w * 0.1 * k))) for k in range(40)]
    long = ObstacleTrack(1, window=6)
    for n, p in enumerate(pts, start=1):
        long.add(*p)
        # At every addition (the buffer is compacted every few): the newest min(n, 6).
        assert len(long) == min(n, 6)
        fresh = ObstacleTrack(1, window=6)
        for q in pts[max(0, n - 6):n]:
            fresh.add(*q)
        assert long.motion() == fresh.motion()
        for model in ('cubic', 'ctr'):
            a, b = long.predict(40.0, 4, model), fresh.predict(40.0, 4, model)
            assert (a is None and b is None) or np.array_equal(a, b), n
    assert len(_turning(ObstacleTrack(2), 30)) == 20  # the default window


def test_the_cached_fit_is_renewed_by_each_new_detection():
    track = _turning(ObstacleTrack(1, window=20), 8)
    first = track.predict(40.0, 4)
    again = _turning(ObstacleTrack(1, window=20), 9)
    track.add(0.8, *again._xy[again._end - 1])
    assert not np.array_equal(track.predict(40.0, 4), first)
    assert np.array_equal(track.predict(40.0, 4), again.predict(40.0, 4))


def test_uneven_detection_times_fit_the_same_path():
    # Detections at uneven times on one straight line: the prediction stays on it.
    track = ObstacleTrack(1)
    for t in (0.0, 0.3, 0.35, 0.9, 1.0, 1.6):
        track.add(t + 40.0, 10.0 + 3.0 * t, 20.0 - 4.0 * t)
    for z, (x, y) in enumerate(track.predict(50.0, 5), start=1):
        assert (x, y) == pytest.approx((10.0 + 4.8 + 0.6 * 10 * z, 20.0 - 6.4 - 0.8 * 10 * z),
                                       abs=1e-6)


def test_motion_of_four_detections_reads_the_turn_from_the_fit():
    track = _turning(ObstacleTrack(1), 4, dt=0.5)
    m = track.motion()
    assert m.turn_rate == pytest.approx(8.0 / 60.0, rel=0.05)
    assert math.hypot(m.vx, m.vy) == pytest.approx(8.0, rel=0.01)


def test_a_slow_obstacle_is_predicted_and_one_at_rest_has_no_turn_rate():
    slow = ObstacleTrack(1)
    for k in range(6):
        slow.add(0.1 * k, 0.05 * k, 0.0)  # 0.5 m/s east
    pts = slow.predict(10.0, 2)
    assert pts == pytest.approx(np.array([[5.25, 0.0], [10.25, 0.0]]), abs=1e-6)
    still = ObstacleTrack(2)
    for k in range(6):
        still.add(0.1 * k, 5.0, 5.0)
    assert still.motion().turn_rate == 0.0
    # A slow turn (0.5 m/s, speed^2 < 1) still has its turn rate.
    turn = _turning(ObstacleTrack(3), 10, v=0.5, radius=5.0)
    assert turn.motion().turn_rate == pytest.approx(0.1, rel=0.05)


def test_the_default_model_is_the_papers_cubic_and_others_are_refused():
    track = _turning(ObstacleTrack(1), 12)
    assert np.array_equal(track.predict(40.0, 4), track.predict(40.0, 4, 'cubic'))
    assert not np.array_equal(track.predict(40.0, 4), track.predict(40.0, 4, 'ctr'))
    with pytest.raises(ValueError, match="got 'spline'"):
        track.predict(40.0, 4, 'spline')


def test_cubic_points_are_equidistant_in_arc_length_from_the_newest_detection():
    track = _turning(ObstacleTrack(1), 20)
    m = track.motion()
    pts = np.vstack([[m.x, m.y], track.predict(60.0, 6)])
    chords = np.hypot(*np.diff(pts, axis=0).T)
    # 10 m of arc between stations on a 60 m radius: chords 2 R sin(5 / R), within a few mm.
    assert chords == pytest.approx(np.full(6, 120.0 * math.sin(5.0 / 60.0)), abs=0.005)


def test_arc_points_on_slow_and_zero_speeds():
    from usv_guidance.prediction import arc_points

    s = np.array([1.0, 2.0])
    # 0.5 m/s turning at 0.1 rad/s: curvature 0.2 /m, a real arc.
    pts = arc_points(0.0, 0.0, 0.0, 0.1, 0.5, s)
    assert pts == pytest.approx(np.array([[math.sin(0.2) / 0.2, (1 - math.cos(0.2)) / 0.2],
                                          [math.sin(0.4) / 0.2, (1 - math.cos(0.4)) / 0.2]]))
    # At rest no curvature can be told: a straight line along the course.
    pts = arc_points(1.0, 2.0, math.pi / 2, 0.3, 0.0, s)
    assert pts == pytest.approx(np.array([[1.0, 3.0], [1.0, 4.0]]))


def test_below_1_cm_per_s_no_turn_rate_is_told():
    # 5 mm/s on a 5 cm circle (0.1 rad/s): too slow to tell a turn (speed^2 < 1e-4 m^2/s^2).
    track = _turning(ObstacleTrack(1), 12, v=0.005, radius=0.05)
    assert track.motion().turn_rate == 0.0
