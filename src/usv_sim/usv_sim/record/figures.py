"""
Paper-style figures (Figures 5-7 of the paper) from run traces, for usv-batch and usv-analyze.

Each figure compares the methods of one scenario on the same axes: w_s (Figure 5), cross-track
error, inter-USV force, obstacle force, orientation and distance to the obstacle against time
(Figures 6 and 7 d-h), and a time-lapse of the paths over the harbor map (Figures 6 and 7 a-c).
Matplotlib runs with the non-interactive Agg backend; no display is needed.
"""

import os
from typing import Dict, List, Mapping, Optional

import numpy as np

COLORS = ('tab:blue', 'tab:orange', 'tab:green', 'tab:purple', 'tab:brown', 'tab:pink')
STYLES = {'unweighted': '-', 'aw': '--', 'eaw': '-.', 'sbmpc': ':', 'vo': (0, (5, 1, 1, 1))}

SERIES = (
    ('w_s', 'w_s', 'adaptive weight w_s (Fig. 5)'),
    ('cross_track', 'cross_track_m', 'cross-track error [m] (Fig. 6/7 d)'),
    ('inter_usv_force', 'force_inter', 'inter-USV force [m/s^2] (Fig. 6/7 e)'),
    ('obstacle_force', 'force_moving', 'moving-obstacle force [m/s^2] (Fig. 6/7 f)'),
    ('orientation', 'yaws', 'orientation [rad] (Fig. 6/7 g)'),
    ('obstacle_distance', 'obstacle_distance', 'distance to obstacle [m] (Fig. 6/7 h)'),
)


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _series(arrays: Mapping[str, np.ndarray], key: str) -> np.ndarray:
    if key == 'obstacle_distance':
        pos, obs = arrays['positions'], arrays['obstacles']
        if obs.size == 0 or obs.shape[1] == 0:
            return np.full(pos.shape[:2], np.nan)
        d = np.hypot(obs[:, None, :, 0] - pos[:, :, None, 0],
                     obs[:, None, :, 1] - pos[:, :, None, 1])
        return np.nanmin(d, axis=2)
    if key == 'yaws':
        return np.unwrap(arrays['yaws'], axis=0)
    return arrays[key]


def write_figures(out_dir: str, title: str, runs: Mapping[str, Mapping[str, np.ndarray]],
                  usv_ids: List[int], harbor=None, path: Optional[np.ndarray] = None,
                  predictions: Optional[Mapping[str, list]] = None) -> Dict[str, str]:
    """
    Write one PNG per series and the time-lapse; return {figure name: file path}.

    :param runs: {method: arrays of a trace (``RunTrace.arrays()`` or the analyzer's)}.
    :param harbor: a HarborMap to draw under the time-lapse (optional).
    :param path: (M, 2) planned path [m].
    :param predictions: {method: [(t, usv_id, points, weights), ...]} EAW points to draw.
    """
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    written = {}
    for name, key, label in SERIES:
        fig, ax = plt.subplots(figsize=(8, 3.6), dpi=110)
        for method, arrays in runs.items():
            # At most about 1500 points a line: the figure looks the same, draws 3x faster.
            step = max(1, len(arrays['times_s']) // 1500)
            t = arrays['times_s'][::step]
            values = _series(arrays, key)[::step]
            for j, uid in enumerate(usv_ids):
                ax.plot(t, values[:, j], linestyle=STYLES.get(method, '-'),
                        color=COLORS[j % len(COLORS)], lw=1.1,
                        label=f'{method} usv_{uid}')
        ax.set_xlabel('time [s]')
        ax.set_ylabel(label.split(' (')[0])
        ax.set_title(f'{title}: {label}')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=3)
        fig.tight_layout()
        file = os.path.join(out_dir, f'{name}.png')
        fig.savefig(file)
        plt.close(fig)
        written[name] = file
    written['timelapse'] = write_timelapse(os.path.join(out_dir, 'timelapse.png'), title, runs,
                                           usv_ids, harbor, path, predictions)
    return written


def write_timelapse(file: str, title: str, runs: Mapping[str, Mapping[str, np.ndarray]],
                    usv_ids: List[int], harbor=None, path: Optional[np.ndarray] = None,
                    predictions: Optional[Mapping[str, list]] = None) -> str:
    """Draw each method's paths over the map in its own panel (Figures 6/7 a-c)."""
    plt = _plt()
    methods = list(runs)
    fig, axes = plt.subplots(1, len(methods), figsize=(4.2 * len(methods), 6), dpi=110,
                             squeeze=False)
    allpos = np.concatenate([np.asarray(a['positions']).reshape(-1, 2) for a in runs.values()])
    lo, hi = np.nanmin(allpos, axis=0) - 150.0, np.nanmax(allpos, axis=0) + 150.0
    for ax, method in zip(axes[0], methods):
        a = runs[method]
        if harbor is not None:
            # Only the cells in view (the map's yaw is taken as 0 for the underlay).
            ox, oy, _ = harbor.origin
            res = harbor.resolution
            rows, cols = harbor.shape
            c0, c1 = (int(np.clip((v - ox) / res, 0, cols)) for v in (lo[0], hi[0] + res))
            r0, r1 = (int(np.clip((v - oy) / res, 0, rows)) for v in (lo[1], hi[1] + res))
            if c1 > c0 and r1 > r0:
                extent = (ox + c0 * res, ox + c1 * res, oy + r0 * res, oy + r1 * res)
                ax.imshow(harbor.water[r0:r1, c0:c1], origin='lower', extent=extent,
                          cmap='Blues_r', vmin=-1, vmax=1.5, interpolation='nearest')
        if path is not None:
            ax.plot(path[:, 0], path[:, 1], 'b-', lw=1.0, alpha=0.6, label='planned path')
        pos = np.asarray(a['positions'])
        for j, uid in enumerate(usv_ids):
            ax.plot(pos[:, j, 0], pos[:, j, 1], '-', color=COLORS[j % len(COLORS)], lw=1.2,
                    label=f'usv_{uid}')
        obs = np.asarray(a['obstacles'])
        if obs.size:
            for k in range(obs.shape[1]):
                ax.plot(obs[:, k, 0], obs[:, k, 1], 'r-', lw=1.0,
                        label='obstacle' if k == 0 else None)
        t = np.asarray(a['times_s'])
        for idx in np.linspace(0, len(t) - 1, 8).astype(int):
            ax.plot(pos[idx, :, 0], pos[idx, :, 1], 'k.', ms=3)
            if obs.size:
                ax.plot(obs[idx, :, 0], obs[idx, :, 1], 'rx', ms=4)
        if predictions and predictions.get(method):
            pts = predictions[method][::25]
            for _, _, p, w in pts:
                ax.scatter(p[:, 0], p[:, 1], s=4 + 60 * np.asarray(w), c='m', alpha=0.3)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect('equal')
        ax.set_title(f'{title}: {method}')
        ax.set_xlabel('x east [m]')
        ax.set_ylabel('y north [m]')
        ax.legend(fontsize=6, loc='lower left')
    fig.tight_layout()
    fig.savefig(file)
    plt.close(fig)
    return file
