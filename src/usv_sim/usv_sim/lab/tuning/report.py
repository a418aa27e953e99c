"""The tuning's figure (the front and the search history) and its one-screen text summary."""

import math
from typing import Any, Dict, Optional, Sequence

from usv_sim.lab.tuning.spec import TuneSpec

Candidate = Dict[str, Any]
"""number, params, values (or None), constraints (or None), feasible, baseline, error."""


def write_figure(path: str, spec: TuneSpec, cands: Sequence[Candidate], front: Sequence[int],
                 chosen: Optional[int]) -> str:
    """
    Write the PNG of the search and return its path.

    Left, the first two objectives of every candidate (feasible blue,
    infeasible grey, the feasible front joined in red, the chosen one a star, the baseline a
    square); right, the first objective by candidate, with the best feasible so far.

    With one objective the left panel shows it against the candidate number as well.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    done = [c for c in cands if c['values'] is not None]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    names = list(spec.objectives)
    two = len(names) >= 2

    def xy(c: Candidate):
        return (c['values'][0], c['values'][1]) if two else (c['number'], c['values'][0])

    for c in done:
        x, y = xy(c)
        ax1.plot(x, y, 'o' if c['feasible'] else 'x', color='tab:blue' if c['feasible']
                 else '0.6', ms=6)
    if two and front:
        pts = sorted(xy(cands[i]) for i in front)
        ax1.plot([p[0] for p in pts], [p[1] for p in pts], '-', color='tab:red', lw=1.2,
                 label='feasible front')
    for c in done:
        if c['baseline']:
            x, y = xy(c)
            ax1.plot(x, y, 's', mfc='none', mec='k', ms=11, label='defaults')
    if chosen is not None:
        x, y = xy(cands[chosen])
        ax1.plot(x, y, '*', color='tab:orange', ms=16, mec='k', label='chosen')
    ax1.set_xlabel(names[0] if two else 'candidate')
    ax1.set_ylabel(names[1] if two else names[0])
    ax1.set_title('Candidates on the training trials (x: infeasible)')
    ax1.grid(alpha=0.3)
    if ax1.get_legend_handles_labels()[0]:
        ax1.legend(loc='best', fontsize=8)
    best, run = math.inf, []
    for c in done:
        ax2.plot(c['number'], c['values'][0], 'o' if c['feasible'] else 'x',
                 color='tab:blue' if c['feasible'] else '0.6', ms=5)
        if c['feasible']:
            best = min(best, c['values'][0])
        run.append((c['number'], best))
    finite = [(n, b) for n, b in run if math.isfinite(b)]
    if finite:
        ax2.step([n for n, _ in finite], [b for _, b in finite], where='post',
                 color='tab:red', label='best feasible so far')
        ax2.legend(loc='best', fontsize=8)
    ax2.set_xlabel('candidate (trial number)')
    ax2.set_ylabel(names[0])
    ax2.set_title('Search history')
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f'{v:.4g}'
    return str(v)


def summary_text(spec: TuneSpec, study_name: str, storage: str, cands: Sequence[Candidate],
                 chosen: Optional[int], evaluation: Optional[Dict[str, Dict[str, float]]],
                 params_path: Optional[str], figure: str) -> str:
    """Return the one-screen summary: the search, the chosen candidate, its evaluation."""
    done = [c for c in cands if c['values'] is not None]
    n_feas = sum(c['feasible'] for c in done)
    lines = [f"usv-tune: study '{study_name}' ({storage})",
             f'  {len(cands)} candidates ({len(done)} run, {n_feas} feasible); objectives '
             f'{", ".join(spec.objectives)} (minimized) on {len(spec.train.runs())} training '
             'runs each']
    if chosen is None:
        lines.append('  no candidate met the constraints: nothing chosen, no parameter file')
    else:
        c = cands[chosen]
        vals = ', '.join(f'{n} {v:.4g}' for n, v in zip(spec.objectives, c['values']))
        tag = ' (the defaults)' if c['baseline'] else ''
        lines.append(f"  chosen: candidate {c['number']}{tag}: {vals}")
        for k, v in c['params'].items():
            lines.append(f'    {k} = {_fmt(v)}')
    if evaluation:
        cols = list(next(iter(evaluation.values())))
        lines.append(f'  evaluation ({len(spec.evaluate.runs())} runs per parameter set, trials '
                     'never used in training):')
        w = [max(8, len(c)) + 2 for c in cols]
        lines.append('    ' + f'{"":10s}' + ''.join(f'{c:>{n}s}' for c, n in zip(cols, w)))
        for name, row in evaluation.items():
            cells = ''.join(f'{_fmt(row[c]):>{n}s}' for c, n in zip(cols, w))
            lines.append(f'    {name:10s}{cells}')
    if params_path:
        lines.append(f'  parameter file: {params_path}')
    lines.append(f'  figure: {figure}')
    return '\n'.join(lines)
