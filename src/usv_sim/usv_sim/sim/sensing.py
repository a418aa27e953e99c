"""
Detection of moving obstacles inside a USV's circular field of view of radius d (Section 2).

Ideal by default. As options (off by default) a detection's position gets zero-mean Gaussian
noise of ``noise_std_m`` per axis, and a detection is dropped with ``drop_probability``; both
draw only from the injected, seeded ``numpy.random.Generator``. ``latency_s`` delays every
detection within d (the world keeps them, :class:`usv_sim.sim.world.World`).

Own navigation (beyond the paper, off by default: :class:`NavigationConfig`): a USV knows its
position and heading only as its GNSS and compass give them. The detector within d is the
USV's own radar, which measures where a target is *relative to the hull*: its report in the
map frame is the estimated own position plus the true relative position turned by the
heading error (a radar's bearings are read off the compass), so own-position error shifts
the target with the USV and heading error turns it about the USV. AIS reports are the
targets' own GNSS positions and do not depend on the receiver's error.

AIS (beyond the paper, off unless ``ais_range_m`` > 0): a second source beside the radar-like
detection within d, as a ship's AIS receiver has it: every target within ``ais_range_m``
(several nautical miles) and beyond d is reported each tick, with noise
(``ais_noise_std_m``), dropouts (``ais_drop_probability``) and latency (``ais_latency_s``:
the report is of where the target was that long ago, stamped then; its position is taken
back along its present course and speed, exact for a target holding both). Within d the
radar's detection is the report, as before. The guidance's field still acts only within d;
the tracks (EAW's prediction, the rule-aware mode) take every report, the guard those within
its ``lookout_m`` (default d).
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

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
    :ivar latency_s: age of a detection within d when it arrives [s]: it is delivered that
        many seconds (rounded to ticks) after it was made, stamped when it was made.
    :ivar radar_range_m: the radar's range [m] (beyond the paper; 0, the default: the
        field's d, ``fov_radius_m``, as the paper detects). A ship's radar sees a small craft
        at nautical miles (IMO MSC.192(79), Table 2: a 10 m vessel without a radar reflector
        at 2 NM, X-band, clutter-free); the field still acts only within d, and "d" in this
        module's text is this range where it is set.
    """

    noise_std_m: float = 0.0
    drop_probability: float = 0.0
    ais_range_m: float = 0.0
    ais_noise_std_m: float = 0.0
    ais_drop_probability: float = 0.0
    ais_latency_s: float = 0.0
    latency_s: float = 0.0
    radar_range_m: float = 0.0


@dataclass(frozen=True)
class NavigationConfig:
    """
    Own-navigation errors: what a USV's GNSS and compass tell it of its pose.

    Each error is a first-order Gauss-Markov process per USV (x, y and heading apart), of
    stationary standard deviation ``*_std`` and correlation time ``correlation_time_s``:
    e_(k+1) = a e_k + sqrt(1 - a^2) sigma w_k, a = exp(-dt / tau), w_k ~ N(0, 1), drawn at
    tick 0 from the stationary N(0, sigma^2); tau = 0 gives white noise (a = 0). A GNSS
    receiver's error wanders over tens of seconds (a choice of the scenario; the default is
    white). Speed through the water and turn rate are reported exact (a log and a rate gyro
    are far better than the position fix).

    :ivar position_noise_std_m: sigma of the position error per axis [m] (0: exact).
    :ivar heading_noise_std_rad: sigma of the heading error [rad] (0: exact).
    :ivar correlation_time_s: tau [s] (0: white).
    """

    position_noise_std_m: float = 0.0
    heading_noise_std_rad: float = 0.0
    correlation_time_s: float = 0.0

    @property
    def enabled(self) -> bool:
        """Return True when either error is on."""
        return self.position_noise_std_m > 0.0 or self.heading_noise_std_rad > 0.0


NavError = Tuple[float, float, float]
"""A USV's navigation error (dx [m], dy [m], dpsi [rad]): estimate = truth + error."""


def detect(usv: UsvState, obstacles: Sequence[UsvState], obstacle_ids: Sequence[int],
           fov_radius_m: float, config: SensingConfig = SensingConfig(),
           rng: Optional[np.random.Generator] = None,
           nav_error: Optional[NavError] = None) -> List[ObstacleObservation]:
    """
    Return the detections one USV makes of the obstacles inside its FOV (d_m <= d).

    ``usv`` is the true state (what the radar sees from); with ``nav_error`` a detection
    within d is placed as the USV believes it (see the module docstring). AIS reports beyond
    d come in the same list, in the obstacles' order.

    :raises ValueError: noise or drops asked for without a generator.
    """
    return [ob for _, ob in detect_sources(usv, obstacles, obstacle_ids, fov_radius_m, config,
                                           rng, nav_error)]


def detect_sources(usv: UsvState, obstacles: Sequence[UsvState], obstacle_ids: Sequence[int],
                   fov_radius_m: float, config: SensingConfig = SensingConfig(),
                   rng: Optional[np.random.Generator] = None,
                   nav_error: Optional[NavError] = None
                   ) -> List[Tuple[bool, ObstacleObservation]]:
    """Return :func:`detect`'s reports, each with True for the radar's, False for AIS."""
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
                    out.append((False, report))
            continue
        x, y = ob.x, ob.y
        if nav_error is not None:
            dx, dy, dpsi = nav_error
            c, s = math.cos(dpsi), math.sin(dpsi)
            rx, ry = x - usv.x, y - usv.y
            x, y = usv.x + dx + c * rx - s * ry, usv.y + dy + s * rx + c * ry
        if noisy:
            if rng.random() < config.drop_probability:
                continue
            if config.noise_std_m > 0.0:
                nx, ny = rng.normal(0.0, config.noise_std_m, 2)
                x, y = x + float(nx), y + float(ny)
        out.append((True, ObstacleObservation(obstacle_id=int(oid), x=x, y=y,
                                              stamp_ns=usv.stamp_ns)))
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


class NavigationErrors:
    """The navigation errors of a team over a run (:class:`NavigationConfig`), tick by tick."""

    def __init__(self, config: NavigationConfig, usv_ids: Sequence[int], dt_s: float,
                 rng: np.random.Generator) -> None:
        """Draw every USV's tick-0 errors from the stationary distribution."""
        self.config = config
        self._rng = rng
        tau = config.correlation_time_s
        self._a = math.exp(-dt_s / tau) if tau > 0.0 else 0.0
        self._sigma = (config.position_noise_std_m, config.position_noise_std_m,
                       config.heading_noise_std_rad)
        self.errors = {int(i): self._draw() for i in usv_ids}

    def _draw(self) -> NavError:
        w = self._rng.normal(0.0, 1.0, 3)
        return (self._sigma[0] * float(w[0]), self._sigma[1] * float(w[1]),
                self._sigma[2] * float(w[2]))

    def advance(self) -> None:
        """Move every error on by one tick (the Gauss-Markov step of the class docstring)."""
        a, b = self._a, math.sqrt(1.0 - self._a * self._a)
        for i, e in self.errors.items():
            w = self._draw()
            self.errors[i] = (a * e[0] + b * w[0], a * e[1] + b * w[1], a * e[2] + b * w[2])

    def estimate(self, usv_id: int, truth: UsvState) -> UsvState:
        """Return what USV ``usv_id``'s navigation reports of its true state ``truth``."""
        dx, dy, dpsi = self.errors[int(usv_id)]
        yaw = math.remainder(truth.yaw + dpsi, 2.0 * math.pi)
        return UsvState(truth.x + dx, truth.y + dy, yaw, truth.speed, truth.yaw_rate,
                        truth.stamp_ns)
