"""
Detection of moving obstacles inside a USV's circular field of view of radius d (Section 2).

Ideal by default. As options (off by default) a detection's position gets zero-mean Gaussian
noise of ``noise_std_m`` per axis, and a detection is dropped with ``drop_probability``; both
draw only from the injected, seeded ``numpy.random.Generator``.
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence

import numpy as np
from usv_msgs_py.domain import ObstacleObservation, UsvState


@dataclass(frozen=True)
class SensingConfig:
    """
    Options of the simulated detector.

    :ivar noise_std_m: standard deviation of the position noise per axis [m] (0: exact).
    :ivar drop_probability: chance a detection is lost, in [0, 1).
    """

    noise_std_m: float = 0.0
    drop_probability: float = 0.0


def detect(usv: UsvState, obstacles: Sequence[UsvState], obstacle_ids: Sequence[int],
           fov_radius_m: float, config: SensingConfig = SensingConfig(),
           rng: Optional[np.random.Generator] = None) -> List[ObstacleObservation]:
    """
    Return the detections one USV makes of the obstacles inside its FOV (d_m <= d).

    :raises ValueError: noise or drops asked for without a generator.
    """
    noisy = config.noise_std_m > 0.0 or config.drop_probability > 0.0
    if noisy and rng is None:
        raise ValueError('sensing noise or drops need a seeded numpy Generator')
    out = []
    for oid, ob in zip(obstacle_ids, obstacles):
        if math.hypot(ob.x - usv.x, ob.y - usv.y) > fov_radius_m:
            continue
        x, y = ob.x, ob.y
        if noisy:
            if rng.random() < config.drop_probability:
                continue
            if config.noise_std_m > 0.0:
                nx, ny = rng.normal(0.0, config.noise_std_m, 2)
                x, y = x + float(nx), y + float(ny)
        out.append(ObstacleObservation(obstacle_id=int(oid), x=x, y=y, stamp_ns=usv.stamp_ns))
    return out
