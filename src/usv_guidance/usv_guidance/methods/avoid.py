"""
How SB-MPC and the velocity obstacle sit in a USV's guidance: on top of its field's command.

For ``method: sbmpc`` or ``vo`` the field of :class:`usv_guidance.guidance.UsvGuidance` is the
unweighted one without its moving-obstacle terms: the leader follows the path by its LOS
point, the followers keep the formation by the inter-USV terms and the consensus, and land
repels as in the paper. That command's course (the force's direction) and speed are the
desired ones; the method then avoids the tracked moving obstacles for this USV alone (each
vessel of the team runs its own, as both methods are per-vessel methods; team mates are not
targets, the formation's terms keep them apart). When the method keeps the desired course
and speed the command is the field's, to the bit; otherwise the chosen course is steered to
as the command law steers (K_heading times the heading error, within omega_max) and the
chosen speed approached within a_max.
"""

import math
from typing import Callable, Optional, Sequence, Tuple

from usv_guidance.methods.sbmpc import Sbmpc, SbmpcParams
from usv_guidance.methods.vo import choose, VoParams
from usv_guidance.rules.supervisor import Target
from usv_msgs_py.domain import Command, UsvLimits, UsvState
from usv_msgs_py.geometry import wrap_to_pi

AVOIDERS = ('sbmpc', 'vo')
"""The methods of this room (beside the paper's unweighted, aw, eaw)."""


class Avoider:
    """One USV's SB-MPC or velocity obstacle over the run."""

    def __init__(self, method: str, sbmpc: SbmpcParams = SbmpcParams(),
                 vo: VoParams = VoParams()) -> None:
        """Set up ``method`` (one of :data:`AVOIDERS`)."""
        if method not in AVOIDERS:
            raise ValueError(f'no avoider {method!r}; known: {", ".join(AVOIDERS)}')
        self.method = method
        self.sbmpc = Sbmpc(sbmpc)
        self.vo = vo

    def command(self, me: UsvState, force: Sequence[float], nominal: Command, now_s: float,
                targets: Sequence[Target], limits: UsvLimits, cap_mps: float,
                k_heading: float, dt_s: float,
                land_distance: Optional[Callable[[float, float], float]] = None
                ) -> Tuple[Command, Optional[float]]:
        """
        Return the command after avoidance and the heading change it steers toward [rad].

        (``nominal`` itself and None when the method keeps the desired course and speed.)
        """
        if not targets and self.method == 'vo':
            return nominal, None
        course_d = math.atan2(force[1], force[0]) if math.hypot(*force) > 0.0 else me.yaw
        speed_now = min(max(me.speed, 0.0), cap_mps)
        if self.method == 'sbmpc':
            b = self.sbmpc.behaviour(now_s, me.x, me.y, me.yaw, speed_now, course_d,
                                     nominal.speed, limits.w_max, limits.a_max, targets,
                                     land_distance)
            if b.chi_rad == 0.0 and b.speed_factor == 1.0:
                return nominal, None
            course, speed = course_d + b.chi_rad, b.speed_factor * nominal.speed
        else:
            course, speed, _ = choose(me.x, me.y, me.yaw, speed_now, course_d, nominal.speed,
                                      cap_mps, limits.w_max, limits.a_max, targets, self.vo)
            if course == course_d and speed == min(max(nominal.speed, 0.0), cap_mps):
                return nominal, None
        dpsi = wrap_to_pi(course - me.yaw)
        yaw_rate = min(max(k_heading * dpsi, -limits.w_max), limits.w_max)
        step = limits.a_max * dt_s
        speed = min(max(speed, speed_now - step, 0.0), speed_now + step, cap_mps)
        return Command(speed=speed, yaw_rate=yaw_rate, stamp_ns=nominal.stamp_ns), dpsi
