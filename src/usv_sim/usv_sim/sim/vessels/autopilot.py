"""
The low-level controllers under the guidance: a heading autopilot and a surge speed controller.

The guidance commands what the paper's interface carries, a speed and a turn rate (a Twist).
The references:

- heading: psi_d advances by the commanded turn rate, limited to the vessel's ``r_max``
  (r_d = sat(omega_cmd), a_d = (r_d - r_d,prev) / dt), and is kept within LEASH_RAD of the
  heading (a reference the hull cannot follow is pulled back, not wound up);
- speed: u_d moves toward the commanded speed (clipped to [0, v_max]) at most ``a_ref``
  (``a_ref_share`` of the acceleration full thrust gives from rest), a_d its rate.

The heading autopilot is Fossen's PID with pole placement on the linear yaw model
m_r r_dot + d_r r = tau_N (Fossen 2021, Algorithm 15.1; m_r = M[2, 2] with added inertia,
d_r = -N_r): tau_N = m_r a_d + d_r r_d - K_p e - K_d (r - r_d) - K_i z, with K_p = m_r w_n^2,
K_d = 2 zeta w_n m_r - d_r, K_i = w_n / 10 K_p, e = wrap(psi - psi_d), z its integral. The
speed controller: tau_X = m_u a_d + X_damp(u_d) + m_u (2 zeta_u w_u (u_d - u) + w_u^2 z_u),
the damping at u_d fed forward. Both integrators stop while their command saturates
(conditional integration: no wind-up).
"""

from dataclasses import dataclass
import math
from typing import Tuple

from usv_msgs_py.geometry import wrap_to_pi
from usv_sim.sim.vessels.catalog import VesselSpec

LEASH_RAD = math.radians(30.0)
"""The heading reference stays within this of the heading [rad]."""


@dataclass
class Autopilot:
    """The two controllers of one vessel, with their reference and integrator states."""

    spec: VesselSpec
    psi_d: float = math.nan
    r_d: float = 0.0
    u_d: float = 0.0
    z_psi: float = 0.0
    z_u: float = 0.0

    def __post_init__(self) -> None:
        """Make the gains from the hull (pole placement) and the design numbers."""
        h, g = self.spec.hull, self.spec.gains
        m = h.mass_matrix()
        self.m_r, self.d_r, self.m_u = float(m[2, 2]), -h.n_r, float(m[0, 0])
        self.kp = self.m_r * g.heading_wn ** 2
        self.kd = 2.0 * g.heading_zeta * g.heading_wn * self.m_r - self.d_r
        self.ki = g.heading_wn / 10.0 * self.kp
        self.a_ref = g.a_ref_share * self.spec.actuators.surge_range_n[1] / self.m_u

    def _surge_damping(self, u: float) -> float:
        h = self.spec.hull
        extra = h.nonlinear(u, 0.0, 0.0)[0] if h.nonlinear is not None else 0.0
        return -(h.x_u * u + extra)

    def control(self, psi: float, u: float, r: float, speed_cmd: float, rate_cmd: float,
                dt_s: float, limits: Tuple[float, float, float]) -> Tuple[float, float]:
        """
        Return (tau_X [N], tau_N [N m]) for this step; advance the references.

        :param psi: heading [rad]. :param u: surge speed [m/s]. :param r: turn rate [rad/s].
        :param limits: (tau_X min, tau_X max, |tau_N| max) of the thrusters, for the
            conditional integration.
        """
        g = self.spec.gains
        if not math.isfinite(self.psi_d):
            self.psi_d = psi
        r_new = min(max(rate_cmd if math.isfinite(rate_cmd) else 0.0, -g.r_max), g.r_max)
        a_d = (r_new - self.r_d) / dt_s
        self.r_d = r_new
        self.psi_d = psi + min(max(wrap_to_pi(self.psi_d + r_new * dt_s - psi), -LEASH_RAD),
                               LEASH_RAD)
        e = wrap_to_pi(psi - self.psi_d)
        tau_n = (self.m_r * a_d + self.d_r * self.r_d - self.kp * e - self.kd * (r - self.r_d)
                 - self.ki * self.z_psi)
        if abs(tau_n) < limits[2]:
            self.z_psi += e * dt_s
        v_cmd = min(max(speed_cmd if math.isfinite(speed_cmd) else u, 0.0),
                    self.spec.v_max_mps)
        step = min(max(v_cmd - self.u_d, -self.a_ref * dt_s), self.a_ref * dt_s)
        self.u_d += step
        a_u = step / dt_s
        err = self.u_d - u
        tau_x = (self.m_u * a_u + self._surge_damping(self.u_d)
                 + self.m_u * (2.0 * g.surge_zeta * g.surge_wn * err
                               + g.surge_wn ** 2 * self.z_u))
        if limits[0] < tau_x < limits[1]:
            self.z_u += err * dt_s
        return tau_x, tau_n
