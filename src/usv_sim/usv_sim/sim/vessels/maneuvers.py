"""
The standard maneuvers of a vessel model with its autopilot, and the t_r they imply.

On the model with its autopilot, in calm water, at dt = 0.1 s (the simulator's step):

- **speed step**: from rest, the speed command v_max: the largest surge acceleration over a
  step, and the time to 90 % of v_max;
- **turning circle**: at 80 % of v_max, then the largest turn rate command: the steady turn
  rate (the mean over the last 10 s of two circles' time at the reference rate), the advance
  (distance along the approach course when the heading has turned 90 degrees) and the
  tactical diameter (the lateral distance when it has turned 180 degrees), to port;
- **zig-zag 10/10** (IMO MSC.137(76) in its autopilot form: the turn-rate command at full,
  reversed each time the heading is 10 degrees off the approach course): the first and
  second overshoot angles.

The t_r the paper's limits would assign (Section 4.1: a_max = 20 / t_r, omega_max = 10 / t_r):
t_r,a = 20 / the acceleration reached, t_r,omega = 10 / the steady turn rate, and
``t_r_s``, the larger (a choice: the vessel reaches neither limit of a smaller t_r, so the
guidance, which plans with both, is told the slower). A scenario's ``t_r_s: measured`` takes
it (:func:`measured_t_r`, computed once per vessel and process).
"""

import functools
import math
from typing import Dict, List

from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_msgs_py.geometry import wrap_to_pi
from usv_sim.sim.vessels.catalog import spec_of
from usv_sim.sim.vessels.vessel import HullVessel

DT_S = 0.1
_ANY = UsvLimits(1.0, 1.0)  # the hull ignores the paper's limits


def speed_step(name: str, duration_s: float = 60.0) -> Dict[str, float]:
    """Return the speed step's largest acceleration [m/s^2] and time to 90 % [s]."""
    v = HullVessel(spec_of(name))
    top = v.spec.v_max_mps
    s, best, t90 = UsvState(0.0, 0.0, 0.0), 0.0, math.nan
    for k in range(int(round(duration_s / DT_S))):
        nxt = v.step(s, Command(top, 0.0), _ANY, DT_S)
        best = max(best, (nxt.speed - s.speed) / DT_S)
        s = nxt
        if math.isnan(t90) and s.speed >= 0.9 * top:
            t90 = (k + 1) * DT_S
    return {'a_max_mps2': best, 't90_s': t90, 'v_max_mps': top, 'final_mps': s.speed}


def _under_way(name: str, speed: float, settle_s: float = 60.0):
    v = HullVessel(spec_of(name))
    s = UsvState(0.0, 0.0, 0.0)
    for _ in range(int(round(settle_s / DT_S))):
        s = v.step(s, Command(speed, 0.0), _ANY, DT_S)
    return v, UsvState(0.0, 0.0, 0.0, s.speed, s.yaw_rate, s.stamp_ns)


def turning_circle(name: str) -> Dict[str, float]:
    """Return the steady turn rate [rad/s], advance and tactical diameter [m] to port."""
    spec = spec_of(name)
    turn_s = 2.0 * 2.0 * math.pi / spec.gains.r_max + 10.0  # two circles at the reference rate
    speed = 0.8 * spec.v_max_mps
    v, s = _under_way(name, speed)
    rates: List[float] = []
    turned, advance, tactical = 0.0, math.nan, math.nan
    steps = int(round(turn_s / DT_S))
    for k in range(steps):
        nxt = v.step(s, Command(speed, 1e3), _ANY, DT_S)
        turned += wrap_to_pi(nxt.yaw - s.yaw)
        s = nxt
        if math.isnan(advance) and turned >= math.pi / 2:
            advance = s.x
        if math.isnan(tactical) and turned >= math.pi:
            tactical = s.y
        if k >= steps - int(round(10.0 / DT_S)):
            rates.append(s.yaw_rate)
    return {'speed_mps': speed, 'turn_rate_rps': sum(rates) / len(rates),
            'advance_m': advance, 'tactical_diameter_m': tactical,
            'speed_in_turn_mps': s.speed}


def zigzag(name: str, angle_deg: float = 10.0, duration_s: float = 120.0) -> Dict[str, float]:
    """Return the zig-zag's first and second overshoot angles [deg] (nan if not reached)."""
    spec = spec_of(name)
    speed = 0.8 * spec.v_max_mps
    v, s = _under_way(name, speed)
    lim = math.radians(angle_deg)
    sign, psi, over = 1.0, 0.0, []
    tracking, peak = 0.0, 0.0  # the side whose overshoot is being measured (0: none)
    for _ in range(int(round(duration_s / DT_S))):
        nxt = v.step(s, Command(speed, sign * 1e3), _ANY, DT_S)
        psi += wrap_to_pi(nxt.yaw - s.yaw)
        s = nxt
        if tracking:
            peak = max(peak, tracking * psi)
            if tracking * s.yaw_rate <= 0.0:
                over.append(math.degrees(peak - lim))
                tracking = 0.0
        if sign * psi >= lim:
            tracking, peak, sign = sign, sign * psi, -sign
    return {'first_overshoot_deg': over[0] if over else math.nan,
            'second_overshoot_deg': over[1] if len(over) > 1 else math.nan}


def characterize(name: str) -> Dict[str, object]:
    """Return every maneuver's figures and the implied t_r [s]."""
    step, circle, zz = speed_step(name), turning_circle(name), zigzag(name)
    t_a = 20.0 / step['a_max_mps2']
    t_w = 10.0 / abs(circle['turn_rate_rps'])
    return {'vessel': name, 'title': spec_of(name).title, 'speed_step': step,
            'turning_circle': circle, 'zigzag_10_10': zz, 't_r_accel_s': t_a,
            't_r_turn_s': t_w, 't_r_s': max(t_a, t_w)}


@functools.lru_cache(maxsize=None)
def measured_t_r(name: str) -> float:
    """Return the t_r [s] a scenario's ``t_r_s: measured`` takes for vessel ``name``."""
    return float(characterize(name)['t_r_s'])
