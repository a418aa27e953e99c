"""Interval statistics of trial sets: binomial upper bounds, means with intervals, percentiles."""

import math
from typing import Dict, Sequence

import numpy as np
from scipy import stats


def collision_upper_bound(collisions: int, trials: int, confidence: float = 0.95) -> float:
    """
    Return the one-sided Clopper-Pearson upper bound of a collision rate.

    With 0 collisions in n trials this is 1 - (1 - confidence)^(1/n) (about 3 / n, the "rule
    of three", at 95 %).

    :raises ValueError: trials < 1 or collisions outside [0, trials].
    """
    if trials < 1 or not 0 <= collisions <= trials:
        raise ValueError(f'need 0 <= collisions <= trials, trials >= 1; got {collisions}, '
                         f'{trials}')
    if collisions == trials:
        return 1.0
    return float(stats.beta.ppf(confidence, collisions + 1, trials - collisions))


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> Dict[str, float]:
    """Return the mean and its Student-t interval of the finite values (NaN when < 2)."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return {'mean': math.nan, 'lo': math.nan, 'hi': math.nan, 'n': 0}
    mean = float(arr.mean())
    if arr.size < 2:
        return {'mean': mean, 'lo': math.nan, 'hi': math.nan, 'n': int(arr.size)}
    half = float(stats.t.ppf(0.5 + confidence / 2.0, arr.size - 1) * arr.std(ddof=1)
                 / math.sqrt(arr.size))
    return {'mean': mean, 'lo': mean - half, 'hi': mean + half, 'n': int(arr.size)}


def percentiles(values: Sequence[float], qs: Sequence[float] = (1, 10, 50)) -> Dict[str, float]:
    """Return the percentiles ``p<q>`` (linear interpolation) of the finite values."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return {f'p{q:g}': math.nan for q in qs}
    return {f'p{q:g}': float(np.percentile(arr, q)) for q in qs}
