"""
``usv-prediction-study``: how far EAW's predicted points miss an erratic obstacle's true path.

    usv-prediction-study [--delta-s 60] [--z 5] [--window 20]

The S1 obstacle (8 m/s, 1.4 rad/s turn-rate limit) cruises, turns 0.8 rad on detection, holds
16 s and turns back. Every 0.1 s its track (as a USV sees it, exact detections) predicts Z
points over Delta s; each point z is compared with where the obstacle really is once it has
covered that arc length (constant speed: s_z / v later), and the direction from the obstacle
to the first predicted point with its true course at that instant. Prints, per model
(``cubic``, ``ctr``) and behaviour, the worst and mean error of the farthest point while
manoeuvring (from the start of a turn until one fit window after it ends; before a turn no
prediction can know it is coming) and after, the worst heading error while manoeuvring, and
for how long the heading is more than 0.2 rad off.
"""

import argparse
import sys
from typing import Dict, List, Optional

import numpy as np
from usv_guidance.prediction import ObstacleTrack
from usv_msgs_py.domain import UsvState
from usv_sim.sim.obstacle import MovingObstacle, ObstacleConfig

DT_S = 0.1


def turn_study(model: str, delta_s_m: float = 60.0, z_points: int = 5, window: int = 20,
               behavior: str = 'erratic', turn_rad: float = 0.8,
               hold_s: float = 16.0) -> Dict[str, np.ndarray]:
    """
    Return per tick: time [s], the phase, and each predicted point's error [m] (T, Z).

    Ticks without a prediction (fewer than four detections) or whose truth runs past the
    simulated span are left out.
    """
    config = ObstacleConfig(1, (0.0, 0.0), (0.0, 10_000.0), 8.0, 1.4, behavior, turn_rad,
                            hold_s, 1e9)
    ob = MovingObstacle(config)
    trigger = [UsvState(0.0, 0.0, 0.0)]
    total = int(80.0 / DT_S)
    states, phases = [], []
    for _ in range(total):
        states.append(ob.state)
        phases.append(ob.phase)
        ob.step(trigger if len(states) > 100 else [], DT_S, int(DT_S * 1e9))
    xy = np.array([(s.x, s.y) for s in states])
    speed = config.speed_mps
    track = ObstacleTrack(1, window)
    stations = delta_s_m * np.arange(1, z_points + 1) / z_points
    lag = np.rint(stations / speed / DT_S).astype(int)
    times, errors, kept, heading = [], [], [], []
    for k, s in enumerate(states):
        track.add(k * DT_S, s.x, s.y)
        if k + lag[-1] >= total:
            break
        pts = track.predict(delta_s_m, z_points, model)
        if pts is None:
            continue
        times.append(k * DT_S)
        errors.append(np.hypot(*(pts - xy[k + lag]).T))
        kept.append(phases[k])
        d = np.arctan2(pts[0, 1] - s.y, pts[0, 0] - s.x) - s.yaw
        heading.append(abs((d + np.pi) % (2 * np.pi) - np.pi))
    return {'times_s': np.array(times), 'errors_m': np.array(errors),
            'phases': np.array(kept), 'heading_error_rad': np.array(heading)}


def summarize(study: Dict[str, np.ndarray], window_s: float) -> Dict[str, float]:
    """Return the farthest point's worst and mean error by phase, and the heading error."""
    t, err, ph = study['times_s'], study['errors_m'][:, -1], study['phases']
    turning = np.isin(ph, ('turn', 'back', 'return', 'zig', 'zag'))
    # "during" runs until one fit window after the last turning tick of each manoeuvre.
    during = turning.copy()
    for k in np.flatnonzero(turning):
        during |= (t > t[k]) & (t <= t[k] + window_s)
    before = (~during) & (t < t[np.argmax(turning)]) if turning.any() else ~during
    after = ~during & ~before
    out = {}
    for name, mask in (('before', before), ('during', during), ('after', after)):
        out[f'{name}_max_m'] = float(err[mask].max()) if mask.any() else float('nan')
        out[f'{name}_mean_m'] = float(err[mask].mean()) if mask.any() else float('nan')
    head = study['heading_error_rad']
    out['during_heading_max_rad'] = float(head[during].max()) if during.any() else 0.0
    out['heading_off_s'] = float(np.count_nonzero(head > 0.2) * DT_S)
    return out


def main(argv: Optional[List[str]] = None) -> int:
    """Print the study's table."""
    p = argparse.ArgumentParser(prog='usv-prediction-study', description=__doc__.split('\n\n')[1])
    p.add_argument('--delta-s', type=float, default=60.0, help='Delta s [m]')
    p.add_argument('--z', type=int, default=5, help='Z, predicted points')
    p.add_argument('--window', type=int, default=20, help='detections in the fit')
    args = p.parse_args(argv)
    print(f'Delta s = {args.delta_s:g} m, Z = {args.z}, window = {args.window} detections '
          f'({args.window * DT_S:.1f} s); error of the farthest point [m]')
    print(f'{"behaviour":>9} {"model":>6} {"during max":>10} {"during mean":>11} '
          f'{"after max":>9} {"heading max [rad]":>17} {"> 0.2 rad [s]":>13}')
    for behavior in ('erratic', 'swerve', 'zigzag'):
        for model in ('cubic', 'ctr'):
            s = summarize(turn_study(model, args.delta_s, args.z, args.window, behavior),
                          args.window * DT_S)
            print(f'{behavior:>9} {model:>6} {s["during_max_m"]:>10.1f} '
                  f'{s["during_mean_m"]:>11.1f} {s["after_max_m"]:>9.2f} '
                  f'{s["during_heading_max_rad"]:>17.2f} {s["heading_off_s"]:>13.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
