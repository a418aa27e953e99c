"""
Fossen's 3-DOF maneuvering model: M nu_dot + C(nu_r) nu_r + D(nu_r) nu_r = tau, in surge-sway-yaw.

The state is the body-fixed velocity nu = (u, v, r) [m/s, m/s, rad/s] and the pose (x, y, psi)
in the map frame (REP 103: x east, y north, psi counter-clockwise from east; Fossen writes NED,
x north, y east, psi clockwise: the equations are the same in any right-handed horizontal frame
once z points the other way, so we keep the body frame x forward, y to **port**, and the yaw
rate positive to port; the Coriolis and damping terms are invariant under that mirror because
the hulls are port-starboard symmetric). Kinematics (Fossen 2021, Eq. 2.40 in 3 DOF):
x_dot = u cos(psi) - v sin(psi), y_dot = u sin(psi) + v cos(psi), psi_dot = r.

Terms (Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Wiley
2021, Chapters 3 and 6):

- M = M_RB + M_A, M_RB = [[m, 0, 0], [0, m, m x_g], [0, m x_g, I_z]] (Eq. 6.77 for a CG at
  (x_g, 0)); M_A = -[[X_udot, 0, 0], [0, Y_vdot, Y_rdot], [0, N_vdot, N_rdot]].
- C_RB(nu) = [[0, 0, -m (x_g r + v)], [0, 0, m u], [m (x_g r + v), -m u, 0]] (Eq. 6.99);
  C_A(nu_r) = [[0, 0, Y_vdot v + Y_rdot r], [0, 0, -X_udot u], [-(Y_vdot v + Y_rdot r),
  X_udot u, 0]] (Eq. 6.100); a model may drop C_A's yaw row (the Munk moment), as the Otter
  model of Fossen's Python Vehicle Simulator does.
- D(nu_r): linear plus the vessel's nonlinear terms (:class:`HullParams`), and optionally the
  cross-flow drag of strip theory (Eq. 6.130: 2-D drag coefficient from Hoerner's curve).
- Current: the hydrodynamic terms act on the velocity relative to the water, nu_r = nu -
  nu_c, with nu_c the current in the body frame (an irrotational, slowly varying current:
  Fossen 2021, Section 10.3; the rigid-body Coriolis term then acts on nu_r too).

Integration: the classical 4th-order Runge-Kutta over sub-steps of at most ``max_step_s``
(10 ms by default, a tenth of the Otter's 1 s yaw time constant), tau held over the sub-step.
"""

from dataclasses import dataclass
import math
from typing import Callable, Optional, Tuple

import numpy as np

RHO = 1025.0
"""Sea water density [kg/m^3]."""

_HOERNER_B2T = (0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
                0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031)
_HOERNER_CD = (1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
               0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593)


def hoerner_cd(beam_m: float, draft_m: float) -> float:
    """
    Return the 2-D cross-flow drag coefficient for a section of beam B and draft T.

    Hoerner's curve against B / (2 T), digitized by Leite et al. (Applied Ocean Research 20,
    1998) as tabulated in Fossen's MSS toolbox (``Hoerner.m``), linearly interpolated and
    held constant outside the table.
    """
    return float(np.interp(beam_m / (2.0 * draft_m), _HOERNER_B2T, _HOERNER_CD))


Damping = Callable[[float, float, float], Tuple[float, float, float]]
"""Nonlinear damping forces (X, Y, N) [N, N, N m] as a function of (u_r, v_r, r)."""


@dataclass(frozen=True)
class HullParams:
    """
    One hull's rigid-body, added-mass and damping data (SI units, body frame, CO origin).

    :ivar mass_kg: m. :ivar x_g_m: the CG's distance ahead of the origin [m].
    :ivar i_z: I_z about the origin [kg m^2].
    :ivar x_udot: X_udot [kg]. :ivar y_vdot: Y_vdot [kg]. :ivar y_rdot: Y_rdot [kg m].
    :ivar n_vdot: N_vdot [kg m]. :ivar n_rdot: N_rdot [kg m^2].
    :ivar x_u: X_u [kg/s]. :ivar y_v: Y_v [kg/s]. :ivar y_r: Y_r [kg m/s].
    :ivar n_v: N_v [kg m/s]. :ivar n_r: N_r [kg m^2/s] (the linear damping, each <= 0 on
        the diagonal).
    :ivar nonlinear: the further damping forces (X, Y, N) of (u_r, v_r, r), or None.
    :ivar munk: keep C_A's yaw row (the Munk moment).
    :ivar crossflow: (length, beam, draft) [m] of the strip-theory cross-flow drag, or None.
    """

    mass_kg: float
    x_g_m: float
    i_z: float
    x_udot: float
    y_vdot: float
    y_rdot: float
    n_vdot: float
    n_rdot: float
    x_u: float
    y_v: float
    y_r: float
    n_v: float
    n_r: float
    nonlinear: Optional[Damping] = None
    munk: bool = True
    crossflow: Optional[Tuple[float, float, float]] = None

    def mass_matrix(self) -> np.ndarray:
        """Return M = M_RB + M_A (3 x 3)."""
        m, xg = self.mass_kg, self.x_g_m
        return np.array([[m - self.x_udot, 0.0, 0.0],
                         [0.0, m - self.y_vdot, m * xg - self.y_rdot],
                         [0.0, m * xg - self.n_vdot, self.i_z - self.n_rdot]])


class Hull:
    """The 3-DOF equations of one hull, with its inverse mass matrix made once."""

    def __init__(self, params: HullParams, max_step_s: float = 0.01) -> None:
        """Precompute M^-1 and the cross-flow strips."""
        self.params = params
        self._mi = tuple(tuple(float(x) for x in row)
                         for row in np.linalg.inv(params.mass_matrix()))
        self.max_step_s = max_step_s
        self._strips: Tuple[float, ...] = ()
        if params.crossflow is not None:
            length, beam, draft = params.crossflow
            n = 20
            ends = np.linspace(-length / 2.0, length / 2.0, n + 1)
            self._strips = tuple(float(x) for x in ends)
            self._strip_k = 0.5 * RHO * draft * hoerner_cd(beam, draft) * (length / n)

    def _forces(self, u: float, v: float, r: float) -> Tuple[float, float, float]:
        p = self.params
        m, xg = p.mass_kg, p.x_g_m
        # Coriolis and centripetal: C_RB + C_A applied to nu_r.
        a = m * (xg * r + v)
        fx = a * r
        fy = -m * u * r
        fn = -a * u + m * u * v
        b = p.y_vdot * v + p.y_rdot * r
        fx -= b * r
        fy += p.x_udot * u * r
        if p.munk:
            fn += b * u - p.x_udot * u * v
        # Linear damping (the signs: D = -[[X_u, 0, 0], [0, Y_v, Y_r], [0, N_v, N_r]]).
        fx += p.x_u * u
        fy += p.y_v * v + p.y_r * r
        fn += p.n_v * v + p.n_r * r
        if p.nonlinear is not None:
            dx, dy, dn = p.nonlinear(u, v, r)
            fx, fy, fn = fx + dx, fy + dy, fn + dn
        if self._strips:
            qy = qn = 0.0
            for x in self._strips:
                w = v + x * r
                q = abs(w) * w
                qy += q
                qn += x * q
            fy -= self._strip_k * qy
            fn -= self._strip_k * qn
        return fx, fy, fn

    def _derivative(self, x: float, y: float, psi: float, u: float, v: float, r: float,
                    tau: Tuple[float, float, float], cx: float, cy: float):
        c, s = math.cos(psi), math.sin(psi)
        uc, vc = c * cx + s * cy, -s * cx + c * cy
        fx, fy, fn = self._forces(u - uc, v - vc, r)
        fx, fy, fn = fx + tau[0], fy + tau[1], fn + tau[2]
        mi = self._mi
        # M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r = tau (Fossen 2021, Section 10.3: for an
        # irrotational current constant in the map frame); nu, the velocity over ground, is
        # nu_r + nu_c, whose body-frame current turns with the hull: nu_c_dot = -S(r) nu_c.
        du = mi[0][0] * fx + mi[0][1] * fy + mi[0][2] * fn + r * vc
        dv = mi[1][0] * fx + mi[1][1] * fy + mi[1][2] * fn - r * uc
        dr = mi[2][0] * fx + mi[2][1] * fy + mi[2][2] * fn
        return c * u - s * v, s * u + c * v, r, du, dv, dr

    def step(self, pose: np.ndarray, nu: np.ndarray, tau: np.ndarray, dt_s: float,
             current_world: Tuple[float, float] = (0.0, 0.0)) -> Tuple[np.ndarray, np.ndarray]:
        """Return (pose, nu) ``dt_s`` later under the constant ``tau`` (RK4 sub-steps)."""
        n = max(1, int(math.ceil(dt_s / self.max_step_s - 1e-9)))
        h = dt_s / n
        t = tuple(float(q) for q in tau)
        cx, cy = float(current_world[0]), float(current_world[1])
        y0 = [float(q) for q in pose] + [float(q) for q in nu]
        f = self._derivative
        for _ in range(n):
            k1 = f(*y0, t, cx, cy)
            k2 = f(*[a + 0.5 * h * b for a, b in zip(y0, k1)], t, cx, cy)
            k3 = f(*[a + 0.5 * h * b for a, b in zip(y0, k2)], t, cx, cy)
            k4 = f(*[a + h * b for a, b in zip(y0, k3)], t, cx, cy)
            y0 = [a + (h / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                  for a, b1, b2, b3, b4 in zip(y0, k1, k2, k3, k4)]
        return np.array(y0[:3]), np.array(y0[3:])
