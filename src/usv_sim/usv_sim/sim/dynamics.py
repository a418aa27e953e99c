"""
Unicycle dynamics of Eq. (1) with the limits of Section 4.1, integrated exactly.

    x' = v cos(theta),  y' = v sin(theta),  v' = a,  theta' = omega

The command is a speed and a turn rate (what a Twist carries). Over one step of dt the
simulator applies the constant acceleration a = sat((v_cmd - v) / dt, a_max) toward the
commanded speed (itself clipped to [0, v_max]) and the constant turn rate
omega = sat(omega_cmd, omega_max), with a_max = 20 / t_r and omega_max = 10 / t_r. With a and
omega constant the unicycle has a closed-form solution, which :func:`step` evaluates, so the
limits hold exactly and a straight run or a constant turn matches its closed form to rounding.
"""

import math

from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_msgs_py.geometry import wrap_to_pi

# Below this |omega dt| the turn terms cancel badly; the straight-line limit is used instead,
# with the heading at mid-step (error O((omega dt)^2 v dt), far below a millimetre).
_SMALL_TURN = 1e-6


def dt_ns(dt_s: float) -> int:
    """Return the step dt [s] as integer nanoseconds (stamps advance by exactly this)."""
    return int(round(dt_s * 1e9))


def step(state: UsvState, command: Command, limits: UsvLimits, dt_s: float) -> UsvState:
    """
    Return the state one step ``dt_s`` [s] later under ``command``; the inputs are unchanged.

    Non-finite command components are taken as "hold": the current speed and no turn.
    """
    v0 = state.speed
    v_cmd = command.speed if math.isfinite(command.speed) else v0
    w_cmd = command.yaw_rate if math.isfinite(command.yaw_rate) else 0.0
    v_cmd = min(max(v_cmd, 0.0), limits.v_max_mps)
    a = min(max((v_cmd - v0) / dt_s, -limits.a_max), limits.a_max)
    w = min(max(w_cmd, -limits.w_max), limits.w_max)
    v1 = min(max(v0 + a * dt_s, 0.0), limits.v_max_mps)
    th0 = state.yaw
    th1 = th0 + w * dt_s
    if abs(w * dt_s) < _SMALL_TURN:
        dist = v0 * dt_s + 0.5 * a * dt_s * dt_s
        mid = th0 + 0.5 * w * dt_s
        dx, dy = dist * math.cos(mid), dist * math.sin(mid)
    else:
        s0, c0, s1, c1 = math.sin(th0), math.cos(th0), math.sin(th1), math.cos(th1)
        dx = (v1 * s1 - v0 * s0) / w + a * (c1 - c0) / (w * w)
        dy = (-v1 * c1 + v0 * c0) / w + a * (s1 - s0) / (w * w)
    return UsvState(x=state.x + dx, y=state.y + dy, yaw=wrap_to_pi(th1), speed=v1,
                    yaw_rate=w, stamp_ns=state.stamp_ns + dt_ns(dt_s))
