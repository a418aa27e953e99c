"""
The published vessels the simulator can sail: their hulls, thrusters and autopilot gains.

- ``otter``: the Maritime Robotics Otter USV (L = 2.0 m, 55 kg and a 25 kg payload, two
  fixed propellers), the 3-DOF part (surge, sway, yaw) of the model of Fossen's Python Vehicle
  Simulator (``vehicles/otter.py``; Fossen, Handbook of Marine Craft Hydrodynamics and Motion
  Control, 2nd ed., Wiley 2021): its rigid-body matrix computed as that model computes it,
  its added mass ("best practice" shares of the mass and inertia), its damping (X_u from the
  bollard pull at 6 knots, N_r from a 1 s yaw time constant, the quadratic yaw term, the
  cross-flow drag of one pontoon), its propellers (bollard-pull thrust coefficients, a 1 s
  shaft time constant) and its heading autopilot's pole placement (omega_n 1.2 rad/s,
  zeta 0.8, reference turn rate at most 10 deg/s). Heave, roll and pitch are left out with
  their restoring forces and the trim moment.
- ``cybership2``: NTNU's CyberShip II, a 1:70 model of a supply ship (L = 1.255 m, 23.8 kg),
  with the nonlinear surge-sway-yaw model identified by Skjetne, Smogeli and Fossen
  ("Modeling, identification, and adaptive maneuvering of CyberShip II: a complete design
  with experiments", IFAC CAMS 2004; the coefficients as tabulated there), thrust limits of
  2 N in surge and 1.5 N m in yaw as in the CommonRoad vessel models' CyberShip II
  (Krasowski et al. 2022, ``parameters_vessel_3``, estimated from the model's thrusters).
- ``cybership2_25m``: CyberShip II Froude-scaled to 25 m (lambda = 25 / 1.255: masses
  lambda^3, lengths lambda, times and speeds sqrt(lambda)), a slow-turning vessel of a harbor
  pilot boat's size: exactly the model's motions, slower.

Choices of ours (no source gives them): the surge controller's bandwidth, the thrusters'
time constant of CyberShip II (0.3 s at model scale) and the share of full thrust the
speed reference accelerates at; documented in :class:`AutopilotGains` and below. The wind
areas too (:mod:`usv_sim.sim.vessels.wind`): neither source gives the above-water shape, so
they are estimated from the vessels' dimensions and pictures, with the row of Blendermann's
table nearest each vessel (:func:`otter`, :func:`cybership2`).
"""

from dataclasses import dataclass, replace
import math
from typing import Callable, Dict, Optional, Tuple, Union

import numpy as np
from usv_sim.sim.vessels.actuators import GeneralizedForces, TwinPropellers
from usv_sim.sim.vessels.hull import HullParams, RHO
from usv_sim.sim.vessels.wind import WindParams

G = 9.81
"""Gravity [m/s^2] (as the Otter model uses it)."""


@dataclass(frozen=True)
class AutopilotGains:
    """
    The low-level controllers' design numbers (gains follow from the hull, see autopilot).

    :ivar heading_wn: heading loop natural frequency [rad/s]. :ivar heading_zeta: damping.
    :ivar surge_wn: speed loop natural frequency [rad/s]. :ivar surge_zeta: its damping.
    :ivar r_max: the largest turn rate the reference asks for [rad/s].
    :ivar a_ref_share: the speed reference's largest acceleration, as a share of what full
        thrust gives from rest (X_max / M[0, 0]): 0.8, a choice, so that the autopilot, not
        its reference, is what a speed step measures.
    """

    heading_wn: float
    heading_zeta: float
    surge_wn: float
    surge_zeta: float
    r_max: float
    a_ref_share: float = 0.8


@dataclass(frozen=True)
class VesselSpec:
    """
    One vessel: hull, thrusters, autopilot and what it is.

    :ivar name: the key of ``vessel:``. :ivar title: one line. :ivar length_m: L.
    :ivar beam_m: B. :ivar v_max_mps: the top speed its thrust gives in calm water [m/s].
    """

    name: str
    title: str
    length_m: float
    beam_m: float
    v_max_mps: float
    hull: HullParams
    actuators: Union[TwinPropellers, GeneralizedForces]
    gains: AutopilotGains
    wind: Optional[WindParams] = None
    """The hull's windage (None: the wind does not act on it)."""


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def otter() -> VesselSpec:
    """Return the Otter USV (3-DOF part of Fossen's Python Vehicle Simulator model)."""
    length, beam = 2.0, 1.08
    m, mp = 55.0, 25.0
    rp = np.array([0.0, 0.0, -0.35])
    rg = (m * np.array([0.2, 0.0, -0.2]) + mp * rp) / (m + mp)
    r66 = 0.25 * length
    ig_cg = m * np.diag([(0.4 * beam) ** 2, (0.25 * length) ** 2, r66 ** 2])
    s_rg, s_rp = _skew(rg), _skew(rp)
    ig = ig_cg - m * s_rg @ s_rg - mp * s_rp @ s_rp
    # M_RB = H(r_g)^T diag((m + mp) I3, I_g) H(r_g): in surge-sway-yaw the mass, the
    # coupling (m + mp) x_g and I_z = I_g,zz + (m + mp) (x_g^2 + y_g^2).
    mt = m + mp
    i_z = float(ig[2, 2] + mt * (rg[0] ** 2 + rg[1] ** 2))
    n_rdot = -1.7 * float(ig[2, 2])
    u_max = 6 * 0.5144
    m66 = i_z - n_rdot
    t_yaw = 1.0
    b_pont = 0.25
    draft = (mt / RHO) / (2 * 0.4 * b_pont * length)
    d66 = m66 / t_yaw

    def yaw_quadratic(u: float, v: float, r: float) -> Tuple[float, float, float]:
        return 0.0, 0.0, -10.0 * d66 * abs(r) * r

    hull = HullParams(mass_kg=mt, x_g_m=float(rg[0]), i_z=i_z, x_udot=-0.1 * m,
                      y_vdot=-1.5 * m, y_rdot=0.0, n_vdot=0.0, n_rdot=n_rdot,
                      x_u=-24.4 * G / u_max, y_v=0.0, y_r=0.0, n_v=0.0, n_r=-d66,
                      nonlinear=yaw_quadratic, munk=False,
                      crossflow=(length, b_pont, draft))
    k_pos, k_neg = 0.02216 / 2, 0.01289 / 2
    props = TwinPropellers(k_pos=k_pos, k_neg=k_neg,
                           n_max=math.sqrt(0.5 * 24.4 * G / k_pos),
                           n_min=-math.sqrt(0.5 * 13.6 * G / k_neg), lever_m=0.395,
                           time_constant_s=1.0)
    gains = AutopilotGains(heading_wn=1.2, heading_zeta=0.8, surge_wn=0.5, surge_zeta=1.0,
                           r_max=math.radians(10.0))
    # Windage (ours): the two pontoons and the deck box, about 0.35 m above the water over the
    # length and 0.4 m over the beam; centroid amidships; Blendermann's speed boat row.
    wind = WindParams(frontal_area_m2=0.4 * beam, lateral_area_m2=0.35 * length,
                      length_m=length, centroid_m=0.0, cd_t=0.90, cd_l_bow=0.55,
                      cd_l_stern=0.60, delta=0.60, kind='speed boat (Blendermann 1994)')
    return VesselSpec('otter', 'Otter USV (Maritime Robotics), L = 2.0 m, twin propellers',
                      length, beam, u_max, hull, props, gains, wind)


CS2_DAMPING = {
    'X_|u|u': -1.32742, 'X_uuu': -5.86643,
    'Y_|v|v': -36.47287, 'Y_|r|v': -0.805, 'Y_|v|r': -0.845, 'Y_|r|r': -3.450,
    'N_|v|v': 3.95645, 'N_|r|v': 0.130, 'N_|v|r': 0.080, 'N_|r|r': -0.750,
}
"""CyberShip II's nonlinear damping coefficients (Skjetne et al. 2004), SI, model scale."""


def _cs2_nonlinear(u: float, v: float, r: float) -> Tuple[float, float, float]:
    d = CS2_DAMPING
    return (d['X_|u|u'] * abs(u) * u + d['X_uuu'] * u ** 3,
            d['Y_|v|v'] * abs(v) * v + d['Y_|r|v'] * abs(r) * v + d['Y_|v|r'] * abs(v) * r
            + d['Y_|r|r'] * abs(r) * r,
            d['N_|v|v'] * abs(v) * v + d['N_|r|v'] * abs(r) * v + d['N_|v|r'] * abs(v) * r
            + d['N_|r|r'] * abs(r) * r)


def _top_speed(hull: HullParams, thrust_n: float) -> float:
    """Return the calm-water speed at which the surge damping equals ``thrust_n`` [m/s]."""
    lo, hi = 0.0, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        drag = -(hull.x_u * mid + (hull.nonlinear(mid, 0.0, 0.0)[0] if hull.nonlinear else 0.0))
        lo, hi = (mid, hi) if drag < thrust_n else (lo, mid)
    return 0.5 * (lo + hi)


def cybership2() -> VesselSpec:
    """Return CyberShip II at model scale (Skjetne, Smogeli and Fossen 2004)."""
    hull = HullParams(mass_kg=23.8, x_g_m=0.046, i_z=1.760, x_udot=-2.0, y_vdot=-10.0,
                      y_rdot=0.0, n_vdot=0.0, n_rdot=-1.0, x_u=-0.72253, y_v=-0.88965,
                      y_r=-7.250, n_v=0.03130, n_r=-1.900, nonlinear=_cs2_nonlinear)
    forces = GeneralizedForces(x_min_n=-2.0, x_max_n=2.0, n_max_nm=1.5, time_constant_s=0.3)
    # r_max: 0.2 rad/s, a turn radius of about 2 L at 0.46 m/s; at 0.3 rad/s and more the
    # model's Coriolis terms (m v r, Y_vdot v r) outgrow its 2 N of thrust and the surge speed
    # falls through zero in the turn.
    gains = AutopilotGains(heading_wn=1.0, heading_zeta=0.9, surge_wn=0.5, surge_zeta=1.0,
                           r_max=0.2)
    # Windage (ours): a supply ship of 88 m at 1:70, with a freeboard and forward
    # accommodation of about 9 m over the length and 14 m over its 20 m beam (A_Lw 790 m^2,
    # A_Fw 270 m^2 at full scale), the centroid a tenth of the length ahead of amidships;
    # Blendermann's offshore supply vessel row.
    wind = WindParams(frontal_area_m2=270.0 / 70.0 ** 2, lateral_area_m2=790.0 / 70.0 ** 2,
                      length_m=1.255, centroid_m=0.1255, cd_t=0.90, cd_l_bow=0.55,
                      cd_l_stern=0.80, delta=0.55,
                      kind='offshore supply vessel (Blendermann 1994)')
    return VesselSpec('cybership2', 'CyberShip II (NTNU), 1:70 supply ship model, L = 1.255 m',
                      1.255, 0.29, _top_speed(hull, 2.0), hull, forces, gains, wind)


def froude_scaled(spec: VesselSpec, length_m: float, name: str) -> VesselSpec:
    """
    Return ``spec`` Froude-scaled to ``length_m`` (lambda = length_m / spec.length_m).

    Masses scale as lambda^3, lengths lambda, times sqrt(lambda): every coefficient by its
    dimensions (kg^a m^b s^c -> lambda^(3a + b + c / 2)), the nonlinear damping as a function
    (forces lambda^3, moments lambda^4, of speeds / sqrt(lambda) and rates * sqrt(lambda)).
    """
    lam = length_m / spec.length_m
    sq = math.sqrt(lam)
    h = spec.hull
    inner: Callable = h.nonlinear

    def scaled_nonlinear(u: float, v: float, r: float) -> Tuple[float, float, float]:
        fx, fy, fn = inner(u / sq, v / sq, r * sq)
        return fx * lam ** 3, fy * lam ** 3, fn * lam ** 4

    hull = replace(h, mass_kg=h.mass_kg * lam ** 3, x_g_m=h.x_g_m * lam, i_z=h.i_z * lam ** 5,
                   x_udot=h.x_udot * lam ** 3, y_vdot=h.y_vdot * lam ** 3,
                   y_rdot=h.y_rdot * lam ** 4, n_vdot=h.n_vdot * lam ** 4,
                   n_rdot=h.n_rdot * lam ** 5, x_u=h.x_u * lam ** 2.5, y_v=h.y_v * lam ** 2.5,
                   y_r=h.y_r * lam ** 3.5, n_v=h.n_v * lam ** 3.5, n_r=h.n_r * lam ** 4.5,
                   nonlinear=None if inner is None else scaled_nonlinear,
                   crossflow=None if h.crossflow is None else tuple(x * lam for x in h.crossflow))
    a = spec.actuators
    if not isinstance(a, GeneralizedForces):
        raise ValueError(f'{spec.name}: only generalized-force thrusters are scaled')
    forces = GeneralizedForces(a.x_min_n * lam ** 3, a.x_max_n * lam ** 3,
                               a.n_max_nm * lam ** 4, a.time_constant_s * sq)
    g = spec.gains
    gains = replace(g, heading_wn=g.heading_wn / sq, surge_wn=g.surge_wn / sq,
                    r_max=g.r_max / sq)
    return VesselSpec(name, f'{spec.title.split(",")[0]} Froude-scaled to L = {length_m:g} m',
                      length_m, spec.beam_m * lam, spec.v_max_mps * sq, hull, forces, gains,
                      None if spec.wind is None else spec.wind.scaled(lam))


CATALOG: Dict[str, Callable[[], VesselSpec]] = {
    'otter': otter,
    'cybership2': cybership2,
    'cybership2_25m': lambda: froude_scaled(cybership2(), 25.0, 'cybership2_25m'),
}
"""The vessel models by name (``unicycle``, the paper's, is not a hull: see vessels.vessel)."""


def spec_of(name: str) -> VesselSpec:
    """Return the vessel named ``name``; a ValueError lists the names otherwise."""
    try:
        return CATALOG[name]()
    except KeyError:
        raise ValueError(f'unknown vessel {name!r}; known: unicycle, '
                         + ', '.join(sorted(CATALOG))) from None
