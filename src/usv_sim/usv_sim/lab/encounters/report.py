"""The encounter set's summary tables and one figure per situation (tracks, hulls, CPAs)."""

import math
from typing import Any, Dict, List, Sequence

import numpy as np

TYPES = ('head-on', 'crossing-give-way', 'crossing-stand-on', 'overtaking-give-way',
         'overtaking-stand-on')


def _mean(values: Sequence[float]) -> float:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return sum(v) / len(v) if v else math.nan


def _f(v: float, nd: int = 1) -> str:
    return '-' if v is None or (isinstance(v, float) and not math.isfinite(v)) else f'{v:.{nd}f}'


def summary_tables(cards: Sequence[Dict[str, Any]], runs: Sequence[Dict[str, Any]],
                   methods: Sequence[str], margin_m: float) -> str:
    """
    Return the markdown tables: per encounter type and method, then per method.

    "COLREGs kept" is the strict verdict (``gave_way`` or ``stood_on``); "kept or excused"
    adds the stand-on encounters whose alteration was made for another ship
    (:func:`usv_sim.lab.encounters.colregs.excuse_multi_vessel`, Rule 2(b)).
    """
    lines = ['| encounter type | method | targets | hulls < %g m | min CPA [m] | mean CPA [m] '
             '| COLREGs kept | kept or excused (2(b)) | readable | early | starboard | astern '
             '| back on route | mean onset before CPA [s] |'
             % margin_m, '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for kind in TYPES:
        for m in methods:
            rows = [c for c in cards if c['type'] == kind and c['method'] == m]
            if not rows:
                continue
            verdict = [c['gave_way'] if c['gave_way'] is not None else c['stood_on']
                       for c in rows]
            kept = sum(bool(v) for v in verdict)
            excused = sum(c.get('excused_by') is not None for c in rows)
            starboard = sum(c['onset_s'] is not None and c['alteration_deg'] < 0 for c in rows)
            lines.append(
                f"| {kind} | {m} | {len(rows)} | {sum(not c['clear'] for c in rows)} | "
                f"{_f(min(c['cpa_m'] for c in rows))} | {_f(_mean([c['cpa_m'] for c in rows]))}"
                f' | {kept}/{len(rows)} | {kept + excused}/{len(rows)} | '
                f"{sum(c['readable'] for c in rows)}/{len(rows)} | "
                f"{sum(c['early'] for c in rows)}/{len(rows)} | {starboard}/{len(rows)} | "
                f"{sum(c['passed_astern'] for c in rows)}/{len(rows)} | "
                f"{sum(c['returned_s'] is not None for c in rows)}/{len(rows)} | "
                f"{_f(_mean([c['onset_before_cpa_s'] for c in rows]))} |")
    lines += ['', '| method | situations | any hull < %g m | at goal | mean time lost [s] | '
              'mean distance lost [m] | mean max XTE [m] | mean effort [rad] | '
              'swing > 90 deg |' % margin_m,
              '|---|---|---|---|---|---|---|---|---|']
    for m in methods:
        rows = [r for r in runs if r['method'] == m]
        lines.append(
            f"| {m} | {len(rows)} | {sum(bool(r['collided']) for r in rows)} | "
            f"{sum(bool(r['reached_goal']) for r in rows)} | "
            f"{_f(_mean([r['time_lost_s'] for r in rows]))} | "
            f"{_f(_mean([r['distance_lost_m'] for r in rows]))} | "
            f"{_f(_mean([r['max_cross_track_m'] for r in rows]))} | "
            f"{_f(_mean([r['max_heading_change_rad'] for r in rows]), 2)} | "
            f"{sum(r['max_heading_change_rad'] > math.pi / 2 for r in rows)}/{len(rows)} |")
    return '\n'.join(lines) + '\n'


def situation_figure(path: str, title: str, runs: Dict[str, Dict[str, Any]],
                     cards: Dict[str, List[Dict[str, Any]]], usv_hulls: Sequence[float],
                     target_hulls: Sequence[float], names: Sequence[str]) -> str:
    """
    Write one situation's figure and return its path.

    A panel per method with the team's tracks (the leader thick), the target ships' tracks
    (dashed), both hulls at each target's closest approach (circles) and the CPA points (x)
    labelled with the hull distance.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    methods = list(runs)
    fig, axes = plt.subplots(1, len(methods), figsize=(5.2 * len(methods), 5.4), squeeze=False)
    colors = ['tab:red', 'tab:purple', 'tab:brown']
    for ax, m in zip(axes[0], methods):
        a = runs[m]
        pos, obs, t = a['positions'], a['obstacles'], a['times_s']
        for i in range(pos.shape[1]):
            ax.plot(pos[:, i, 0], pos[:, i, 1], color='tab:blue', lw=2.0 if i == 0 else 0.8)
        ax.plot(a['path'][:, 0], a['path'][:, 1], color='0.6', lw=0.8, ls=':')
        for k in range(obs.shape[1]):
            c = colors[k % len(colors)]
            ax.plot(obs[:, k, 0], obs[:, k, 1], ls='--', color=c, lw=1.0)
            card = cards[m][k]
            j = int(np.argmin(np.abs(t - t[0] - card['tcpa_s'])))
            ax.add_patch(Circle(obs[j, k], target_hulls[k], fill=False, color=c, lw=1.2))
            d = np.hypot(*(pos[j] - obs[j, k]).T) - np.asarray(usv_hulls)
            i = int(np.argmin(d))
            ax.add_patch(Circle(pos[j, i], usv_hulls[i] + 1.0, color='tab:blue'))
            ax.plot(*pos[j, i], 'kx', ms=7)
            ax.annotate(f"{k + 1} {names[k]}: CPA {card['cpa_m']:.0f} m", pos[j, i],
                        textcoords='offset points', xytext=(6, 6), fontsize=7, color=c)
        # A square about the encounters: the team from a minute before the first closest
        # approach to a minute after the last.
        tc = [c['tcpa_s'] for c in cards[m]]
        rel = t - t[0]
        near = (rel >= min(tc) - 60.0) & (rel <= max(tc) + 60.0)
        span = pos[near].reshape(-1, 2)
        mid = 0.5 * (span.min(axis=0) + span.max(axis=0))
        half = max(300.0, 0.5 * float((span.max(axis=0) - span.min(axis=0)).max()) + 100.0)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_aspect('equal')
        ax.set_title(m)
        ax.set_xlabel('east [m]')
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel('north [m]')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
