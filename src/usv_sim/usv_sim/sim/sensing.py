"""
Detection of moving obstacles inside a USV's circular field of view of radius d (Section 2).

Ideal by default. As options (off by default) a detection's position gets zero-mean Gaussian
noise of ``noise_std_m`` per axis, and a detection is dropped with ``drop_probability``; both
draw only from the injected, seeded ``numpy.random.Generator``.

AIS (beyond the paper, off unless ``ais_range_m`` > 0): a second source beside the radar-like
detection within d, as a ship's AIS receiver has it: every target within ``ais_range_m``
(several nautical miles) and beyond d is reported each tick, with noise
(``ais_noise_std_m``), dropouts (``ais_drop_probability``) and latency (``ais_latency_s``:
the report is of where the target was that long ago, stamped then; its position is taken
back along its present course and speed, exact for a target holding both). Within d the
radar's detection is the report, as before. The guidance's field still acts only within d;
the tracks (EAW's prediction, the guard, the rule-aware mode) take every report.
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
    :ivar ais_range_m: AIS reports of every target within this range [m] (0: no AIS).
    :ivar ais_noise_std_m: standard deviation of an AIS position per axis [m].
    :ivar ais_drop_probability: chance an AIS report is lost, in [0, 1).
    :ivar ais_latency_s: age of an AIS report when it arrives [s].
    """

    noise_std_m: float = 0.0
    drop_probability: float = 0.0
    ais_range_m: float = 0.0
    ais_noise_std_m: float = 0.0
    ais_drop_probability: float = 0.0
    ais_latency_s: float = 0.0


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
    ais_noisy = config.ais_noise_std_m > 0.0 or config.ais_drop_probability > 0.0
    if ais_noisy and config.ais_range_m > 0.0 and rng is None:
        raise ValueError('AIS noise or drops need a seeded numpy Generator')
    out = []
    for oid, ob in zip(obstacle_ids, obstacles):
        d = math.hypot(ob.x - usv.x, ob.y - usv.y)
        if d > fov_radius_m:
            if d <= config.ais_range_m:
                report = ais_report(usv, ob, int(oid), config, rng if ais_noisy else None)
                if report is not None:
                    out.append(report)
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


def ais_report(usv: UsvState, ob: UsvState, oid: int, config: SensingConfig,
               rng: Optional[np.random.Generator]) -> Optional[ObstacleObservation]:
    """Return the AIS report of obstacle ``ob`` as ``usv`` receives it now, or None: lost."""
    if rng is not None and rng.random() < config.ais_drop_probability:
        return None
    lag = config.ais_latency_s
    x = ob.x - ob.speed * math.cos(ob.yaw) * lag
    y = ob.y - ob.speed * math.sin(ob.yaw) * lag
    if rng is not None and config.ais_noise_std_m > 0.0:
        nx, ny = rng.normal(0.0, config.ais_noise_std_m, 2)
        x, y = x + float(nx), y + float(ny)
    return ObstacleObservation(obstacle_id=oid, x=x, y=y,
                               stamp_ns=usv.stamp_ns - int(round(lag * 1e9)))
