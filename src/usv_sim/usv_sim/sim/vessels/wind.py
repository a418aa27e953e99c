"""
Wind on a hull: Blendermann's (1994) coefficients, as Fossen's Handbook (2021) gives them.

Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Wiley 2021,
Section 10.1 (and ``blendermann94.m`` of his MSS toolbox), in NED body axes:

- the relative wind u_rw = u - u_w, v_rw = v - v_w (the vessel's velocity over ground less
  the air's, both in body axes), V_rw = |(u_rw, v_rw)|, the angle gamma_rw = -atan2(v_rw, u_rw);
- tau_X = q C_X A_Fw, tau_Y = q C_Y A_Lw, tau_N = q C_N A_Lw L_oa, q = rho_a V_rw^2 / 2;
- C_X = -CD_l,AF cos(gamma) / den, C_Y = CD_t sin(gamma) / den,
  den = 1 - delta / 2 (1 - CD_l / CD_t) sin^2(2 gamma), CD_l = CD_l,AF A_Fw / A_Lw, with
  CD_l,AF the bow value for |gamma| <= 90 deg and the stern value beyond;
- C_N = (s_L / L_oa - 0.18 (gamma - pi / 2)) C_Y, s_L the centroid of A_Lw ahead of the
  main section.

Blendermann's C_N is written for 0 <= gamma <= pi; for the port half we take its mirror image
(C_N odd in gamma: ``abs(gamma)`` in the bracket), as a port-starboard symmetric hull needs
(a choice: the toolbox applies the bracket to negative angles as written, which turns a wind
on the port beam the other way from one on the starboard beam). This project's body frame
has y to port and the yaw counter-clockwise (see :mod:`usv_sim.sim.vessels.hull`), so the
sway force and the yaw moment change sign on the way in and out.
"""

from dataclasses import dataclass, replace
import math
from typing import Tuple

RHO_AIR = 1.224
"""Density of air at 20 C [kg/m^3] (the MSS toolbox's value)."""


@dataclass(frozen=True)
class WindParams:
    """
    A hull's above-water shape for the wind, and its Blendermann coefficients.

    :ivar frontal_area_m2: A_Fw. :ivar lateral_area_m2: A_Lw. :ivar length_m: L_oa.
    :ivar centroid_m: s_L, the centroid of A_Lw ahead of the main section [m].
    :ivar cd_t: CD_t. :ivar cd_l_bow: CD_l,AF for a wind from ahead of the beam.
    :ivar cd_l_stern: CD_l,AF for a wind from abaft it. :ivar delta: the cross-force
        parameter delta. :ivar kind: which row of Blendermann's table the numbers are.
    """

    frontal_area_m2: float
    lateral_area_m2: float
    length_m: float
    centroid_m: float
    cd_t: float
    cd_l_bow: float
    cd_l_stern: float
    delta: float
    kind: str

    def scaled(self, lam: float) -> 'WindParams':
        """Return the same shape ``lam`` times larger (areas lam^2, lengths lam)."""
        return replace(self, frontal_area_m2=self.frontal_area_m2 * lam ** 2,
                       lateral_area_m2=self.lateral_area_m2 * lam ** 2,
                       length_m=self.length_m * lam, centroid_m=self.centroid_m * lam)


def coefficients(p: WindParams, gamma: float) -> Tuple[float, float, float]:
    """Return (C_X, C_Y, C_N) at the relative wind angle ``gamma`` [rad] (NED, Fossen's)."""
    cd_l_af = p.cd_l_bow if abs(gamma) <= math.pi / 2.0 else p.cd_l_stern
    cd_l = cd_l_af * p.frontal_area_m2 / p.lateral_area_m2
    den = 1.0 - 0.5 * p.delta * (1.0 - cd_l / p.cd_t) * math.sin(2.0 * gamma) ** 2
    c_x = -cd_l_af * math.cos(gamma) / den
    c_y = p.cd_t * math.sin(gamma) / den
    c_n = (p.centroid_m / p.length_m - 0.18 * (abs(gamma) - math.pi / 2.0)) * c_y
    return c_x, c_y, c_n


def wind_forces(p: WindParams, yaw: float, u: float, v: float,
                wind_world: Tuple[float, float]) -> Tuple[float, float, float]:
    """
    Return the wind's (X, Y, N) on the hull [N, N, N m] in this project's body frame.

    :param yaw: heading (REP 103, counter-clockwise from east) [rad].
    :param u: surge, :param v: sway (to port) speed over ground [m/s].
    :param wind_world: the air's velocity (east, north) [m/s].
    """
    wx, wy = wind_world
    if wx == 0.0 and wy == 0.0:
        return 0.0, 0.0, 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    u_w, v_w = c * wx + s * wy, -s * wx + c * wy  # the air in body axes, y to port
    u_rw, v_rw_ned = u - u_w, -(v - v_w)  # NED body axes: y to starboard
    gamma = -math.atan2(v_rw_ned, u_rw)
    q = 0.5 * RHO_AIR * (u_rw * u_rw + v_rw_ned * v_rw_ned)
    c_x, c_y, c_n = coefficients(p, gamma)
    return (q * c_x * p.frontal_area_m2, -q * c_y * p.lateral_area_m2,
            -q * c_n * p.lateral_area_m2 * p.length_m)
