"""
One simulated vessel: the paper's unicycle, or a 3-DOF hull with its thrusters and autopilot.

:func:`make` gives, for a vessel name, an object with ``step(state, command, limits, dt_s,
current) -> UsvState``. ``unicycle`` is :func:`usv_sim.sim.dynamics.step` itself (a current
then drifts it: the water's velocity added to its motion over the step; with no current the
step is the paper's, bit for bit). A hull keeps its body velocity over ground (u, v, r) and
its thruster state between steps; the :class:`UsvState` it returns carries the surge speed
through the water u_r = u - u_c as ``speed`` and r as ``yaw_rate`` (the sway speed is the
hull's own, :attr:`HullVessel.nu`). The commanded speed is a speed through the water for
both models, as the unicycle's is (its current only drifts it): the autopilot's surge loop
holds u_r, as one on a log's speed would; a vessel told to stop drifts with the water.

Wind (the air's velocity over ground, east and north): on a hull its Blendermann forces
(:mod:`usv_sim.sim.vessels.wind`), evaluated at the start of each step and held over it as
the thrust is; the unicycle, which has no hull, drifts downwind at :data:`LEEWAY` of the wind
speed, as a small craft's leeway goes.
"""

import math
from typing import Tuple

import numpy as np
from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_msgs_py.geometry import wrap_to_pi
from usv_sim.sim import dynamics
from usv_sim.sim.vessels.actuators import lag
from usv_sim.sim.vessels.autopilot import Autopilot
from usv_sim.sim.vessels.catalog import spec_of, VesselSpec
from usv_sim.sim.vessels.hull import Hull
from usv_sim.sim.vessels.wind import wind_forces

UNICYCLE = 'unicycle'
"""The paper's vessel model (Eq. 1), the default."""

LEEWAY = 0.03
"""The unicycle's downwind drift as a share of the wind speed (a choice of ours: the leeway
of small craft in search-and-rescue practice is a few per cent of the wind speed)."""

Vector = Tuple[float, float]


class Unicycle:
    """The paper's unicycle with the limits of t_r, drifted by a current where there is one."""

    name = UNICYCLE

    def step(self, state: UsvState, command: Command, limits: UsvLimits, dt_s: float,
             current: Vector = (0.0, 0.0), wind: Vector = (0.0, 0.0)) -> UsvState:
        """Return the state ``dt_s`` later (:func:`dynamics.step`, then the drift)."""
        nxt = dynamics.step(state, command, limits, dt_s)
        if current == (0.0, 0.0) and wind == (0.0, 0.0):
            return nxt
        drift_x = current[0] + LEEWAY * wind[0]
        drift_y = current[1] + LEEWAY * wind[1]
        return UsvState(nxt.x + drift_x * dt_s, nxt.y + drift_y * dt_s, nxt.yaw,
                        nxt.speed, nxt.yaw_rate, nxt.stamp_ns)


class HullVessel:
    """A 3-DOF hull under its autopilot; see the module docstring."""

    def __init__(self, spec: VesselSpec, max_step_s: float = 0.01) -> None:
        """Start at rest with the thrusters stopped."""
        self.spec = spec
        self.name = spec.name
        self.hull = Hull(spec.hull, max_step_s)
        self.autopilot = Autopilot(spec)
        self.nu = np.zeros(3)
        self.actuator = spec.actuators.start()
        self._limits = (*spec.actuators.surge_range_n, spec.actuators.moment_max_nm)

    def step(self, state: UsvState, command: Command, limits: UsvLimits, dt_s: float,
             current: Vector = (0.0, 0.0), wind: Vector = (0.0, 0.0)) -> UsvState:
        """
        Return the state ``dt_s`` later: autopilot, thrusters, wind, then the hull's equations.

        ``limits`` (the paper's t_r limits) are the guidance's business, not the hull's: the
        hull does what its thrusters allow.
        """
        u_c = current[0] * math.cos(state.yaw) + current[1] * math.sin(state.yaw)
        if not self.nu.any() and state.speed > 0.0:
            self.nu[0] = state.speed + u_c  # a vessel placed under way
        tau_x, tau_n = self.autopilot.control(state.yaw, float(self.nu[0]) - u_c,
                                              float(self.nu[2]), command.speed,
                                              command.yaw_rate, dt_s, self._limits)
        target = self.spec.actuators.command(tau_x, tau_n)
        a = self.spec.actuators
        # The thruster state over the step: exactly its lag; the forces held at the mean of
        # the two ends (the lag's effect within 0.1 s is small beside the hull's inertia).
        before = self.actuator
        self.actuator = lag(before, target, a.time_constant_s, dt_s)
        tau = 0.5 * (a.forces(before) + a.forces(self.actuator))
        if self.spec.wind is not None and wind != (0.0, 0.0):
            tau = tau + np.array(wind_forces(self.spec.wind, state.yaw, float(self.nu[0]),
                                             float(self.nu[1]), wind))
        pose = np.array([state.x, state.y, state.yaw])
        pose, self.nu = self.hull.step(pose, self.nu, tau, dt_s, current)
        u_c = current[0] * math.cos(pose[2]) + current[1] * math.sin(pose[2])
        return UsvState(float(pose[0]), float(pose[1]), wrap_to_pi(float(pose[2])),
                        float(self.nu[0]) - u_c, float(self.nu[2]),
                        state.stamp_ns + dynamics.dt_ns(dt_s))


def make(name: str):
    """Return a fresh vessel of model ``name`` (``unicycle`` or one of the catalog)."""
    if name == UNICYCLE:
        return Unicycle()
    return HullVessel(spec_of(name))
