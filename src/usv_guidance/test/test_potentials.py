"""Each analytic gradient of Eqs. (5)-(8) equals a central finite difference of its potential."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from usv_guidance import potentials
from usv_guidance.metrics import nearest_distances

RNG = np.random.default_rng(7)


def fd_gradient(fun, r, h=1e-6):
    g = np.zeros(2)
    for k in range(2):
        e = np.zeros(2)
        e[k] = h * max(1.0, abs(r[k]))
        g[k] = (fun(r + e) - fun(r - e)) / (2 * e[k])
    return g


def check(fun_with_grad, r):
    _, grad = fun_with_grad(r)
    fd = fd_gradient(lambda x: fun_with_grad(x)[0], r)
    scale = max(np.linalg.norm(grad), 1e-12)
    assert np.linalg.norm(grad - fd) / scale < 1e-6, (r, grad, fd)


def points_around(centre, radii):
    out = []
    for rho in radii:
        a = RNG.uniform(-np.pi, np.pi)
        out.append(centre + rho * np.array([np.cos(a), np.sin(a)]))
    return out


D_IJ = 50.0
OTHERS = np.array([[0.0, 0.0], [80.0, 10.0], [-30.0, 60.0]])


@pytest.mark.parametrize('r', points_around(np.zeros(2),
                                            list(RNG.uniform(5, 400, 30))
                                            + [D_IJ - 1e-3, D_IJ + 1e-3, D_IJ * 1.01, 2.0]))
def test_inter_usv_gradient(r):
    check(lambda x: potentials.inter_usv(x, OTHERS[:1], 2.0, 0.02, D_IJ), r)
    check(lambda x: potentials.inter_usv(x, OTHERS, 2.0, 0.02, D_IJ), r + 1.0)


def test_inter_usv_equilibrium_has_zero_force():
    _, grad = potentials.inter_usv(np.array([D_IJ, 0.0]), np.zeros((1, 2)), 2.0, 0.02, D_IJ)
    assert np.linalg.norm(grad) < 1e-15
    _, inside = potentials.inter_usv(np.array([0.5 * D_IJ, 0.0]), np.zeros((1, 2)), 2.0, 0.02,
                                     D_IJ)
    _, outside = potentials.inter_usv(np.array([2 * D_IJ, 0.0]), np.zeros((1, 2)), 2.0, 0.02,
                                      D_IJ)
    assert inside[0] < 0 < outside[0]  # F = -grad: repels inside d_ij, attracts outside


@pytest.mark.parametrize('r', points_around(np.array([100.0, -50.0]), RNG.uniform(0.1, 500, 20)))
def test_waypoint_gradient(r):
    check(lambda x: potentials.waypoint_attraction(x, np.array([100.0, -50.0]), 0.05), r)


D_REPEL = 160.0
SERIES = np.array([[0.0, 0.0], [10.0, -5.0], [20.0, -12.0], [31.0, -20.0]])
W = np.array([0.2, 0.12, 0.07, 0.04])


@pytest.mark.parametrize('r', points_around(np.zeros(2), list(RNG.uniform(1, 159, 25))
                                            + [D_REPEL - 1e-3, D_REPEL - 0.5]))
def test_moving_repulsion_gradient(r):
    check(lambda x: potentials.moving_repulsion(x, SERIES[:1], W[:1], 0.05, D_REPEL), r)
    check(lambda x: potentials.moving_repulsion(x, SERIES, W, 0.05, D_REPEL), r + 0.3)


def test_moving_repulsion_switches_on_at_d_repel_and_repels():
    u, grad = potentials.moving_repulsion(np.array([D_REPEL + 1.0, 0.0]), SERIES[:1], W[:1],
                                          0.05, D_REPEL)
    assert u == 0.0 and not grad.any()
    _, grad = potentials.moving_repulsion(np.array([50.0, 0.0]), SERIES[:1], W[:1], 0.05,
                                          D_REPEL)
    assert grad[0] < 0  # F = -grad points away from the obstacle


D_IO = 60.0


@pytest.mark.parametrize('r', points_around(np.zeros(2), list(RNG.uniform(2, 59, 25))
                                            + [D_IO - 1e-3, D_IO - 0.2]))
def test_static_repulsion_gradient(r):
    check(lambda x: potentials.static_repulsion(x, np.zeros((1, 2)), 2000.0, D_IO), r)


def test_coincident_points_give_finite_force():
    for fun in (lambda r: potentials.inter_usv(r, np.zeros((1, 2)), 2.0, 0.02, D_IJ),
                lambda r: potentials.moving_repulsion(r, np.zeros((1, 2)), W[:1], 0.05,
                                                      D_REPEL),
                lambda r: potentials.static_repulsion(r, np.zeros((1, 2)), 2000.0, D_IO)):
        u, grad = fun(np.zeros(2))
        assert np.isfinite(u) and np.isfinite(grad).all()


# Known answers, by hand, so a potential and its gradient cannot drift together (the finite
# difference checks above only tie each gradient to its own potential).

def test_eq5_inter_usv_known_values():
    # rho = 20 m from the origin, d_ij = 50 m, eta_11 = 2, eta_12 = 0.002.
    u, g = potentials.inter_usv(np.array([12.0, 16.0]), np.array([[0.0, 0.0]]), 2.0, 0.002,
                                50.0)
    assert u == pytest.approx(0.5 * 2.0 * (np.log(20.0) + 50.0 / 20.0)
                              + 0.5 * 0.002 * 30.0 ** 2)
    # dU/drho = 1/2 eta_11 (1/rho - d/rho^2) + eta_12 (rho - d) = (0.05 - 0.125) - 0.06
    assert g == pytest.approx(-0.135 * np.array([0.6, 0.8]))
    # At the equilibrium distance the force vanishes (the quadratic and log terms balance).
    _, g0 = potentials.inter_usv(np.array([50.0, 0.0]), np.array([[0.0, 0.0]]), 2.0, 0.002,
                                 50.0)
    assert np.linalg.norm(g0) < 1e-15


def test_eq6_waypoint_known_values():
    u, g = potentials.waypoint_attraction(np.array([3.0, 4.0]), np.array([0.0, 0.0]), 0.1)
    assert u == pytest.approx(0.5 * 0.1 * 25.0) and g == pytest.approx([0.3, 0.4])


def test_eq7_moving_known_values_and_the_series():
    # Two points at 30 m and 100 m, d_repel = 120 m, eta_3 = 0.02, weights 0.4 and 0.1.
    r = np.array([0.0, 0.0])
    pts = np.array([[30.0, 0.0], [0.0, 100.0]])
    u, g = potentials.moving_repulsion(r, pts, np.array([0.4, 0.1]), 0.02, 120.0)
    assert u == pytest.approx(0.5 * 0.4 * 0.02 * 90.0 ** 2 + 0.5 * 0.1 * 0.02 * 20.0 ** 2)
    # grad = -w eta_3 (d_repel - rho) (r - m) / rho: the USV is pushed away from each point.
    assert g == pytest.approx([0.4 * 0.02 * 90.0, 0.1 * 0.02 * 20.0])
    # Beyond d_repel: nothing.
    u, g = potentials.moving_repulsion(r, np.array([[121.0, 0.0]]), np.array([1.0]), 0.02,
                                       120.0)
    assert u == 0.0 and np.all(g == 0.0)


def test_eq8_static_known_values():
    # rho = 10 m, d_io = 20 m, eta_4 = 1000: U = 1/2 1000 (0.1 - 0.05)^2 = 1.25.
    u, g = potentials.static_repulsion(np.array([10.0, 0.0]), np.array([[0.0, 0.0]]), 1000.0,
                                       20.0)
    assert u == pytest.approx(1.25)
    # grad = -eta_4 (1/rho - 1/d_io) / rho^2 (r - o)/rho = -1000 0.05 / 100 = -0.5 (x).
    assert g == pytest.approx([-0.5, 0.0])


def test_every_point_counts_whatever_the_order_of_those_out_of_range():
    # Points beyond their range are skipped, not the end of the sum: out-of-range first.
    r = np.array([0.0, 0.0])
    u, g = potentials.moving_repulsion(r, np.array([[500.0, 0.0], [0.0, 60.0]]),
                                       np.array([1.0, 0.5]), 0.02, 120.0)
    assert u == pytest.approx(0.5 * 0.5 * 0.02 * 60.0 ** 2)
    assert g == pytest.approx([0.0, 0.5 * 0.02 * 60.0])
    # Eq. (8) sums over every land point in range, too.
    pts = np.array([[500.0, 0.0], [6.0, 8.0], [-8.0, -6.0]])
    u, g = potentials.static_repulsion(r, pts, 1000.0, 20.0)
    assert u == pytest.approx(2 * 1.25)
    # Each pulls the gradient 0.5 toward its point (away from it is the force).
    assert g == pytest.approx([0.5 * (0.6 - 0.8), 0.5 * (0.8 - 0.6)])


def test_coincident_points_push_east_and_the_cut_off_is_at_rho_min():
    # Closer than RHO_MIN_M the offset is taken as RHO_MIN_M due east (a fixed, finite push).
    _, g = potentials.moving_repulsion(np.array([5.0, 5.0]), np.array([[5.0, 5.0]]),
                                       np.array([1.0]), 0.02, 120.0)
    assert g[0] < 0.0 and g[1] == 0.0
    # Exactly at RHO_MIN_M the true direction is kept (here due north).
    rho = potentials.RHO_MIN_M
    _, g = potentials.moving_repulsion(np.array([0.0, rho]), np.array([[0.0, 0.0]]),
                                       np.array([1.0]), 0.02, 120.0)
    assert g[0] == 0.0 and g[1] < 0.0


def test_eq6_pulls_toward_a_waypoint_off_both_axes():
    u, g = potentials.waypoint_attraction(np.array([1.0, 2.0]), np.array([7.0, -6.0]), 0.5)
    assert u == pytest.approx(0.5 * 0.5 * 100.0) and g == pytest.approx([-3.0, 4.0])


def test_closest_offset_known_values():
    # Head-on at 2 m/s relative, 100 m apart: the horizon cuts the approach (30 s: 40 m) or
    # the pair meets within it (60 s: at t* = 50 s, the offset is zero).
    assert potentials.closest_offset(100.0, 0.0, -2.0, 0.0, 30.0) == (40.0, 0.0)
    assert potentials.closest_offset(100.0, 0.0, -2.0, 0.0, 60.0) == (0.0, 0.0)
    # Crossing: the closest approach (t* = 25 s) is inside the horizon, 10 m abeam.
    assert potentials.closest_offset(10.0, -50.0, 0.0, 2.0, 30.0) == (10.0, 0.0)
    # Opening, at rest relative to each other, or no horizon: the present offset.
    assert potentials.closest_offset(10.0, -50.0, 0.0, -2.0, 30.0) == (10.0, -50.0)
    assert potentials.closest_offset(10.0, -50.0, 0.0, 0.0, 30.0) == (10.0, -50.0)
    assert potentials.closest_offset(100.0, 0.0, -2.0, 0.0, 0.0) == (100.0, 0.0)
    # A short horizon and a slow closing speed count (0.5 s at 2 m/s; 100 s at 0.5 m/s).
    assert potentials.closest_offset(100.0, 0.0, -2.0, 0.0, 0.5) == (99.0, 0.0)
    assert potentials.closest_offset(100.0, 0.0, -0.5, 0.0, 100.0) == (50.0, 0.0)


@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(-200.0, 200.0)] * 4), st.floats(0.0, 100.0))
def test_closest_offset_is_the_nearest_point_of_the_horizon(pair, horizon):
    dx, dy, dvx, dvy = pair
    ox, oy = potentials.closest_offset(dx, dy, dvx, dvy, horizon)
    # On the pair's relative line within the horizon, and no sampled instant is nearer.
    vv = dvx * dvx + dvy * dvy
    if vv > 0.0:
        at = ((ox - dx) * dvx + (oy - dy) * dvy) / vv
        assert -1e-9 <= at <= horizon + 1e-9
        assert (ox, oy) == pytest.approx((dx + at * dvx, dy + at * dvy), abs=1e-6)
    t = np.linspace(0.0, horizon, 401)
    nearest = np.hypot(dx + t * dvx, dy + t * dvy).min()
    assert math.hypot(ox, oy) <= nearest + 1e-6 * (1.0 + nearest)
    assert math.hypot(ox, oy) <= math.hypot(dx, dy) + 1e-9


def test_the_team_equilibrium_of_eq5():
    # Two and three vessels settle at d_ij exactly (a pair, an equilateral triangle).
    for n in (2, 3):
        p = potentials.team_equilibrium(n, 50.0, 2.0, 0.002)
        d = [math.dist(p[i], p[j]) for i in range(n) for j in range(i + 1, n)]
        assert d == pytest.approx([50.0] * len(d), abs=1e-4)
    # Six cannot all keep d_ij: the nearest pairs settle closer (at 35 m, five round a
    # centre vessel, each 24.9 m from it).
    p = potentials.team_equilibrium(6, 35.0, 2.0, 0.002)
    assert _nearest(p) == pytest.approx(24.9, abs=0.05)
    d = sorted(math.dist(p[i], p[j]) for i in range(6) for j in range(i + 1, 6))
    assert d[:5] == pytest.approx([d[0]] * 5, abs=1e-3) and d[5] > d[0] + 1.0
    # It is a rest point: every vessel's Eq. (5) gradient vanishes there, and it is centred.
    for i in range(6):
        _, g = potentials.inter_usv(p[i], np.delete(p, i, axis=0), 2.0, 0.002, 35.0)
        assert np.hypot(*g) < 1e-6
    assert p.mean(axis=0) == pytest.approx([0.0, 0.0], abs=1e-9)
    # No lower potential nearby: small random displacements only raise it.
    base = _team_potential(p, 35.0)
    for _ in range(20):
        assert _team_potential(p + RNG.normal(0.0, 0.5, p.shape), 35.0) > base
    assert potentials.team_equilibrium(1, 35.0, 2.0, 0.002).shape == (1, 2)
    assert potentials.team_equilibrium(0, 35.0, 2.0, 0.002).shape == (0, 2)


def _team_potential(p, d_ij):
    return sum(potentials.inter_usv(p[i], p[i + 1:], 2.0, 0.002, d_ij)[0]
               for i in range(len(p) - 1))


def test_the_array_form_of_eq7_counts_the_hulls_clearance():
    r, pts, w = np.array([0.0, 0.0]), np.array([[100.0, 0.0]]), np.array([1.0])
    u0, g0 = potentials.moving_repulsion(r, pts, w, 0.02, 120.0)
    u, g = potentials.moving_repulsion(r, pts, w, 0.02, 120.0, clearance=30.0)
    # 70 m between the hulls instead of 100 m: a larger gap to d_repel, pushed harder west.
    assert u0 == pytest.approx(0.5 * 0.02 * 20.0 ** 2) and u == pytest.approx(
        0.5 * 0.02 * 50.0 ** 2)
    assert g == pytest.approx([0.02 * 50.0, 0.0]) and g0 == pytest.approx([0.02 * 20.0, 0.0])


def _nearest(p):
    return float(nearest_distances(p, np.empty((0, 2)))[1].min())
