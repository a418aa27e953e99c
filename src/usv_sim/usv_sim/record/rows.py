"""Run rows as files: the key fields, JSON values, runs.csv and runs.json, summary.md."""

import csv
import json
import math
import os
from typing import Dict, List

from usv_guidance.metrics import effort_reduction_percent, ROW_FIELDS, summarize

KEY_FIELDS = ('scenario', 'method', 'trial', 'seed', 'family', 'guard')
"""The fields that name a run (before every metric of ROW_FIELDS in a row)."""


def json_value(v: object) -> object:
    """Return ``v`` for JSON: a non-finite float becomes null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _fields_of(row: Dict[str, object]) -> Dict[str, object]:
    """Return a row's key fields and metrics; a metric it lacks (an older journal's) is NaN."""
    out = {k: row[k] for k in KEY_FIELDS}
    out.update({k: row.get(k, math.nan) for k in ROW_FIELDS})
    return out


def write_rows(out_dir: str, rows: List[Dict[str, object]]) -> None:
    """Write runs.csv and runs.json (a metric a row lacks: nan in the CSV, null in JSON)."""
    fields = list(KEY_FIELDS) + list(ROW_FIELDS)
    with open(os.path.join(out_dir, 'runs.csv'), 'w', newline='', encoding='utf-8') as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow(_fields_of(r))
    with open(os.path.join(out_dir, 'runs.json'), 'w', encoding='utf-8') as f:
        json.dump([{k: json_value(v) for k, v in _fields_of(r).items()} for r in rows], f,
                  indent=1)


def summary_markdown(rows: List[Dict[str, object]]) -> str:
    """Return summary.md: per scenario x method statistics and the effort reduction."""
    lines = ['# usv-batch summary', '',
             'Mean [min, max] over the trials of each scenario and method. Effort is the',
             'largest heading swing away from the path (`max_heading_change_rad`); its',
             'reduction against the unweighted field is per trial, paired by trial index.', '']
    scenarios = list(dict.fromkeys(r['scenario'] for r in rows))
    metric_cols = [f for f in ROW_FIELDS if f not in ('collided', 'reached_goal')]
    for sc in scenarios:
        lines += [f'## {sc}', '',
                  '| method | trials | collisions | at goal | '
                  + ' | '.join(metric_cols) + ' | effort reduction vs unweighted [%] |',
                  '|---' * (len(metric_cols) + 5) + '|']
        sc_rows = [r for r in rows if r['scenario'] == sc]
        base = {r['trial']: r['max_heading_change_rad'] for r in sc_rows
                if r['method'] == 'unweighted'}
        for method in dict.fromkeys(r['method'] for r in sc_rows):
            mr = [r for r in sc_rows if r['method'] == method]
            cells = []
            for f in metric_cols:
                # (A row of a journal written before a field existed lacks it.)
                s = summarize([float(r.get(f, math.nan)) for r in mr])
                cells.append(f'{s["mean"]:.2f} [{s["min"]:.2f}, {s["max"]:.2f}]')
            if method != 'unweighted' and base:
                red = summarize([effort_reduction_percent(float(r['max_heading_change_rad']),
                                                          base[r['trial']])
                                 for r in mr if r['trial'] in base])
                reduction = f'{red["mean"]:.1f} [{red["min"]:.1f}, {red["max"]:.1f}]'
            else:
                reduction = '-'
            lines.append(f'| {method} | {len(mr)} | {sum(bool(r["collided"]) for r in mr)} | '
                         f'{sum(bool(r["reached_goal"]) for r in mr)} | ' + ' | '.join(cells)
                         + f' | {reduction} |')
        lines.append('')
    return '\n'.join(lines)
