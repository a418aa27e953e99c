"""
Exact Euclidean distance transforms of a water mask, cached on disk by the mask's content.

Every process of a run needs the same two transforms of the same map: the planner and the
simulator the clearance of each cell (:func:`usv_planner.planner.clearance_m`), the simulator
and every guidance node the nearest land cell of each cell (:class:`usv_guidance.land.
LandField`). On the 1915 x 1207 harbor map they cost 0.2 and 0.16 s, and importing
``scipy.ndimage`` another 0.23 s, in each process, 3-8 processes a run. So the result is kept
in a cache folder under a key made of the mask's bytes and shape, the kind of transform and
SciPy's version: a hit is a file read (2 ms) and SciPy is not imported at all; a miss computes
with ``scipy.ndimage.distance_transform_edt``, exactly as without the cache, and writes the
file atomically (a temporary file, then a rename), so processes that start together never
read a partial file. A file that does not load, or loads with the wrong shape or type, is
computed again. The arrays are the same to the bit either way.

The folder: ``USV_CACHE_DIR``, else ``$XDG_CACHE_HOME/usv_ngc``, else ``~/.cache/usv_ngc``;
``USV_CACHE_DIR=off`` (or a folder that cannot be written) computes every time. Masks of
fewer than :data:`CACHE_MIN_CELLS` cells are always computed (a millisecond; the unit tests'
many small maps would otherwise fill the folder). The harbor map takes 18 MB (the distances)
and 18 MB (the indices); delete the folder to reclaim it.
"""

import hashlib
import os
from pathlib import Path
import tempfile
from typing import Optional, Tuple

import numpy as np

CACHE_ENV = 'USV_CACHE_DIR'
"""Environment variable naming the cache folder (``off``: no cache)."""
CACHE_MIN_CELLS = 250_000
"""Masks with fewer cells are computed every time, not cached."""


def cache_dir() -> Optional[Path]:
    """Return the cache folder the environment names, or None when caching is off."""
    named = os.environ.get(CACHE_ENV)
    if named is not None:
        return None if named.strip().lower() in ('', 'off', '0', 'none') else Path(named)
    base = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return Path(base) / 'usv_ngc'


def _scipy_version() -> str:
    # scipy.__init__ alone is cheap (15 ms); ndimage is what costs.
    import scipy
    return scipy.__version__


def _key(water: np.ndarray, kind: str) -> str:
    h = hashlib.sha256()
    h.update(f'{kind}|{water.shape}|{water.dtype.str}|{_scipy_version()}|'.encode())
    h.update(np.ascontiguousarray(water).tobytes())
    return h.hexdigest()[:32]


def _load(path: Path, shape: Tuple[int, ...], dtype: np.dtype) -> Optional[np.ndarray]:
    try:
        a = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError):
        return None
    if a.shape != shape or a.dtype != dtype:
        return None
    return a


def _store(folder: Path, path: Path, a: np.ndarray) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix='.tmp-', suffix='.npy')
        try:
            with os.fdopen(fd, 'wb') as f:
                np.save(f, a, allow_pickle=False)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass  # a read-only or full cache folder costs time, not a result


def _cached(water: np.ndarray, kind: str, shape: Tuple[int, ...], dtype: np.dtype,
            compute) -> np.ndarray:
    folder = cache_dir() if water.size >= CACHE_MIN_CELLS else None
    if folder is None:
        return compute()
    path = folder / f'{kind}-{_key(water, kind)}.npy'
    a = _load(path, shape, dtype)
    if a is None:
        a = compute()
        _store(folder, path, a)
    return a


def distances(water: np.ndarray) -> np.ndarray:
    """
    Return the distance [cells] from each cell centre to the nearest non-water cell centre.

    ``scipy.ndimage.distance_transform_edt(water)`` (float64, 0 on land), cached.

    :param water: a 2-D boolean mask, True for water; it must hold a non-water cell.
    """
    def compute() -> np.ndarray:
        from scipy import ndimage
        return ndimage.distance_transform_edt(water)

    return _cached(water, 'edt', water.shape, np.dtype(np.float64), compute)


def nearest_indices(water: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (rows, cols), int32: the nearest non-water cell of each cell (itself on land).

    The indices of ``scipy.ndimage.distance_transform_edt(water, return_indices=True)``
    (SciPy's choice among equally near cells), cached.

    :param water: a 2-D boolean mask, True for water; it must hold a non-water cell.
    """
    def compute() -> np.ndarray:
        from scipy import ndimage
        _, idx = ndimage.distance_transform_edt(water, return_indices=True)
        return idx.astype(np.int32)

    idx = _cached(water, 'nearest', (2,) + water.shape, np.dtype(np.int32), compute)
    return idx[0], idx[1]
