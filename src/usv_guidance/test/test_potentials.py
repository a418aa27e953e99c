"""Each analytic gradient of Eqs. (5)-(8) equals a central finite difference of its potential."""

import numpy as np
import pytest
from usv_guidance import potentials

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
