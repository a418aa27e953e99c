"""The trackers: consistent on the motion they model, the IMM on a turn, and the track rules."""

import math

import numpy as np
import pytest
from scipy import stats
from usv_guidance.params import GuidanceParams
from usv_guidance.tracking import KalmanTrack, MIN_UPDATES

DT = 0.1


def _straight(rng, n=300, speed=(6.0, -3.0), accel_std=0.5):
    """Return a target of white-noise acceleration (the CV model's truth), its detections."""
    x = np.array([100.0, -50.0, *speed])
    truth, seen = [], []
    q = accel_std ** 2
    cov = q * np.array([[DT ** 3 / 3, DT ** 2 / 2], [DT ** 2 / 2, DT]])
    for _ in range(n):
        for axis in (0, 1):
            noise = rng.multivariate_normal([0.0, 0.0], cov)
            x[axis] += x[axis + 2] * DT + noise[0]
            x[axis + 2] += noise[1]
        truth.append(x.copy())
        seen.append(x[:2] + rng.normal(0.0, 1.0, 2))
    return truth, seen


def test_the_kf_is_consistent_on_the_motion_it_models():
    # NEES of position and velocity over 40 Monte Carlo runs, averaged per step after the
    # start: within the two-sided 99 % chi-square bounds (Bar-Shalom et al. 2001, 5.4.2).
    rng = np.random.default_rng(11)
    runs, steps = 40, 200
    nees = np.zeros((runs, steps))
    nis = []
    for k in range(runs):
        truth, seen = _straight(rng, steps)
        tr = KalmanTrack(1, 'kf', meas_std_m=1.0, accel_std=0.5)
        for i, ((x, y), t) in enumerate(zip(seen, truth)):
            assert tr.add(i * DT, x, y)
            est, cov = tr.estimate()
            e = est[:4] - t
            nees[k, i] = float(e @ np.linalg.inv(cov[:4, :4]) @ e)
            if i >= 20:
                nis.append(tr.last_nis)
    mean = nees[:, 50:].mean(axis=0)  # past the start, per step, over the runs
    lo, hi = stats.chi2.ppf([0.005, 0.995], 4 * runs) / runs
    assert np.mean((mean > lo) & (mean < hi)) > 0.95
    assert 1.9 < np.mean(nis) < 2.1  # 2 measured coordinates


def _turn(rate, n=400, speed=8.0, noise=1.0, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    x = 500.0 + speed / rate * np.sin(rate * t)
    y = 200.0 - speed / rate * (np.cos(rate * t) - 1.0)
    return t, x + rng.normal(0.0, noise, n), y + rng.normal(0.0, noise, n), (x, y)


def test_the_imm_follows_a_steady_turn_and_predicts_it_better_than_the_kf():
    rate = 0.15
    t, xs, ys, (tx, ty) = _turn(rate)
    tracks = {m: KalmanTrack(1, m) for m in ('kf', 'imm')}
    for k in range(300):
        for tr in tracks.values():
            tr.add(t[k], xs[k], ys[k])
    imm = tracks['imm']
    assert imm.mu[1] > 0.9  # the coordinated-turn model
    assert imm.motion().turn_rate == pytest.approx(rate, rel=0.2)  # mixed with the CV model
    # 50 m ahead along the true arc (speed 8 m/s: 6.25 s after the last detection, at 29.9 s).
    truth = np.array([tx[299 + 62], ty[299 + 62]])
    err = {m: np.hypot(*(tr.predict(50.0, 5)[-1] - truth)) for m, tr in tracks.items()}
    # (the KF's straight line is 33 m off; the IMM's mixed turn rate, 15 % low, about 7 m)
    assert err['imm'] < 10.0 and err['imm'] < 0.3 * err['kf'], err


def test_the_imm_on_a_straight_run_keeps_to_the_cv_model_and_a_straight_prediction():
    rng = np.random.default_rng(5)
    truth, seen = _straight(rng, 300, accel_std=0.05)
    tr = KalmanTrack(1, 'imm')
    for i, (x, y) in enumerate(seen):
        tr.add(i * DT, x, y)
    m = tr.motion()
    assert abs(m.turn_rate) < 0.01
    assert math.hypot(m.vx - truth[-1][2], m.vy - truth[-1][3]) < 0.5
    pts = tr.predict(60.0, 3)
    heading = math.atan2(m.vy, m.vx)
    for k, p in enumerate(pts, start=1):
        assert math.hypot(p[0] - m.x, p[1] - m.y) == pytest.approx(20.0 * k, rel=0.01)
        assert math.atan2(p[1] - m.y, p[0] - m.x) == pytest.approx(heading, abs=0.02)


@pytest.mark.parametrize('model', ['kf', 'imm'])
def test_the_track_rules_of_the_cubic_track_hold(model):
    tr = KalmanTrack(7, model)
    assert tr.motion() is None and tr.predict(50.0, 5) is None and len(tr) == 0
    assert tr.last_time_s == -math.inf
    for k in range(MIN_UPDATES - 1):
        assert tr.add(k * DT, 10.0 * k * DT, 0.0)
        assert tr.predict(50.0, 5) is None
    assert not tr.add(0.0, 1.0, 1.0)  # not after the newest
    assert not tr.add(5.0, math.nan, 1.0) and not tr.add(math.inf, 1.0, 1.0)
    assert len(tr) == MIN_UPDATES - 1
    assert tr.add(MIN_UPDATES * DT, 10.0 * MIN_UPDATES * DT, 0.0)
    assert tr.predict(50.0, 5).shape == (5, 2)
    still = KalmanTrack(8, model)
    for k in range(20):
        still.add(k * DT, 3.0, 4.0)
    assert still.predict(50.0, 5) is None  # at rest: no direction of travel


def test_bad_tracker_parameters_are_refused_by_name():
    for kw, name in (({'model': 'ukf'}, 'tracker'), ({'meas_std_m': 0.0}, 'meas_std_m'),
                     ({'accel_std': math.nan}, 'accel_std'),
                     ({'switch_prob': 1.0}, 'switch_prob')):
        with pytest.raises(ValueError, match=name):
            KalmanTrack(1, **kw)
    assert GuidanceParams(prediction_model='imm').prediction_model == 'imm'
    for bad in ({'prediction_model': 'ukf'}, {'track_meas_std_m': 0.0},
                {'track_accel_std': -1.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            GuidanceParams(**bad)


# The models by themselves: the coordinated turn by geometry, its Jacobian by finite
# differences, the process noise by hand.
@pytest.mark.parametrize('w', [0.3, -0.05, 2e-7, 0.0])
def test_the_coordinated_turn_is_a_circle_and_its_jacobian_the_derivative(w):
    from usv_guidance.tracking import _ct

    x0 = np.array([10.0, -4.0, 3.0, 1.5, w])
    dt = 2.0
    nxt, jac = _ct(x0, dt)
    speed = math.hypot(3.0, 1.5)
    # The speed is kept and the velocity turned by w dt; the position stays on the circle of
    # radius speed / w about its centre (for w != 0), or moves on the chord.
    assert math.hypot(nxt[2], nxt[3]) == pytest.approx(speed, rel=1e-12)
    turned = math.atan2(nxt[3], nxt[2]) - math.atan2(1.5, 3.0)
    assert turned == pytest.approx(w * dt, abs=1e-12) and nxt[4] == w
    if abs(w) > 1e-3:
        centre = x0[:2] + np.array([-1.5, 3.0]) / w  # to the left of the velocity for w > 0
        assert np.linalg.norm(nxt[:2] - centre) == pytest.approx(speed / abs(w), rel=1e-12)
    else:
        assert nxt[:2] == pytest.approx(x0[:2] + dt * np.array([3.0, 1.5]), abs=1e-5)
    # The Jacobian equals central differences of the step (in w with a step of 1e-4 rad/s,
    # which near w = 0 spans the first-order branch and the exact one).
    for k in range(5):
        h = 1e-4 if k == 4 else 1e-5
        e = np.zeros(5)
        e[k] = h
        numeric = (_ct(x0 + e, dt)[0] - _ct(x0 - e, dt)[0]) / (2.0 * h)
        assert jac[:, k] == pytest.approx(numeric, rel=1e-4, abs=1e-6), k


def test_the_cv_model_and_its_process_noise_by_hand():
    from usv_guidance.tracking import _cv, _q_cv

    f = _cv(2.0)
    want = np.eye(5)
    want[0, 2] = want[1, 3] = 2.0
    want[4, 4] = 0.0
    assert np.array_equal(f, want)
    q = _q_cv(2.0, 0.25)
    # Continuous white acceleration of intensity 0.25: per axis [[dt^3/3, dt^2/2], [dt^2/2, dt]].
    per_axis = 0.25 * np.array([[8.0 / 3.0, 2.0], [2.0, 2.0]])
    for i, j in ((0, 2), (1, 3)):
        assert q[np.ix_([i, j], [i, j])] == pytest.approx(per_axis, rel=1e-12)
    assert q[0, 1] == q[0, 3] == q[1, 2] == q[2, 3] == 0.0 and not q[4].any()


@pytest.mark.parametrize('name, kwargs', [
    ('meas_std_m', {'meas_std_m': 0.0}), ('accel_std', {'accel_std': -1.0}),
    ('turn_std', {'turn_std': math.nan}), ('init_speed_std', {'init_speed_std': math.inf})])
def test_a_tracker_names_the_bad_parameter(name, kwargs):
    with pytest.raises(ValueError, match=rf'^{name} must be a finite number > 0, got '):
        KalmanTrack(1, **kwargs)


def test_a_new_track_by_hand():
    t = KalmanTrack(7, model='kf', meas_std_m=2.0, accel_std=0.5, turn_std=0.03,
                    switch_prob=0.0, init_speed_std=4.0)  # no switching is allowed
    assert t.obstacle_id == 7 and math.isnan(t.last_nis) and t.estimate() is None
    assert np.array_equal(t.r, 4.0 * np.eye(2)) and t.q == 0.25
    assert t.q_w == pytest.approx(0.0009) and t.init_speed_var == 16.0
    assert KalmanTrack(1).init_speed_var == 100.0  # 10 m/s by default
    # The first detection: at rest where it was seen, position variance the measurement's,
    # velocity the initial one's; a CV track has no turn rate to be unsure of (the IMM 0.1).
    assert t.add(1.0, 30.0, -5.0) and not t.add(1.0, 31.0, -5.0)  # the same instant: refused
    x, p = t.estimate()
    assert np.array_equal(x, [30.0, -5.0, 0.0, 0.0, 0.0])
    assert np.array_equal(p, np.diag([4.0, 4.0, 16.0, 16.0, 0.0]))
    imm = KalmanTrack(7, model='imm', meas_std_m=2.0, init_speed_std=4.0)
    imm.add(1.0, 30.0, -5.0)
    assert np.array_equal(imm.estimate()[1], np.diag([4.0, 4.0, 16.0, 16.0, 0.1]))


def test_the_imms_combined_estimate_is_the_mixtures_moments():
    t = KalmanTrack(1, model='imm')
    t.add(0.0, 0.0, 0.0)
    t.mu = np.array([0.25, 0.75])
    t.x = [np.array([1.0, 0.0, 0.0, 0.0, 0.0]), np.array([3.0, 0.0, 0.0, 0.0, 0.2])]
    t.p = [np.eye(5), 2.0 * np.eye(5)]
    x, p = t.estimate()
    assert x == pytest.approx([2.5, 0.0, 0.0, 0.0, 0.15])
    # P = sum mu_i (P_i + (x_i - x)(x_i - x)^T): spread added to each model's own.
    assert p[0, 0] == pytest.approx(0.25 * (1.0 + 2.25) + 0.75 * (2.0 + 0.25))
    assert p[4, 4] == pytest.approx(0.25 * (1.0 + 0.0225) + 0.75 * (2.0 + 0.0025))
    assert p[0, 4] == pytest.approx(0.25 * (-1.5 * -0.15) + 0.75 * (0.5 * 0.05))
    assert p[1, 1] == pytest.approx(0.25 * 1.0 + 0.75 * 2.0)
    # The turn rate of its motion is the CT model's share of it; a CV track has none.
    assert t.motion().turn_rate == pytest.approx(0.75 * 0.2)
    kf = KalmanTrack(1, model='kf')
    for k in range(5):
        kf.add(float(k), 3.0 * k, 1.0 * k)
    assert kf.motion().turn_rate == 0.0
