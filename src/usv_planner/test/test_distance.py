"""The cached distance transforms equal SciPy's to the bit, hit or miss, and fail safe."""

import os
import subprocess
import sys

import numpy as np
import pytest
from scipy import ndimage
from usv_planner import distance


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """Give the test a cache folder of its own, used for masks of any size."""
    monkeypatch.setenv(distance.CACHE_ENV, str(tmp_path / 'cache'))
    monkeypatch.setattr(distance, 'CACHE_MIN_CELLS', 0)
    return tmp_path / 'cache'


def _mask(seed: int, shape=(40, 30)) -> np.ndarray:
    water = np.random.default_rng(seed).random(shape) > 0.1
    water[0, 0] = False
    return water


def test_miss_then_hit_give_scipys_arrays_and_one_file_each(cache):
    water = _mask(1)
    edt, (rows, cols) = ndimage.distance_transform_edt(water, return_indices=True)
    for _ in range(2):  # the first computes and writes, the second reads
        d = distance.distances(water)
        r, c = distance.nearest_indices(water)
        assert d.dtype == np.float64 and np.array_equal(d, edt)
        assert r.dtype == np.int32 and np.array_equal(r, rows) and np.array_equal(c, cols)
    assert sorted(p.name.split('-')[0] for p in cache.iterdir()) == ['edt', 'nearest']


def test_the_key_is_the_content(cache):
    a, b = _mask(1), _mask(2)
    assert not np.array_equal(distance.distances(a), distance.distances(b))
    assert np.array_equal(distance.distances(b), ndimage.distance_transform_edt(b))
    assert np.array_equal(distance.distances(a.T), ndimage.distance_transform_edt(a.T))
    assert len(list(cache.iterdir())) == 3


def test_a_hit_does_not_compute(cache, monkeypatch):
    water = _mask(3)
    first = distance.distances(water)

    def boom(*_a, **_k):
        raise AssertionError('computed on a hit')

    rows, cols = distance.nearest_indices(water)
    monkeypatch.setattr(ndimage, 'distance_transform_edt', boom)
    assert np.array_equal(distance.distances(water), first)
    r, c = distance.nearest_indices(water)  # its (2, H, W) int32 file is a hit too
    assert np.array_equal(r, rows) and np.array_equal(c, cols)


def test_a_cache_folder_is_made_with_its_parents_and_a_mask_at_the_size_limit_cached(
        tmp_path, monkeypatch):
    folder = tmp_path / 'a' / 'b' / 'cache'
    monkeypatch.setenv(distance.CACHE_ENV, str(folder))
    water = _mask(6, (4, 5))
    monkeypatch.setattr(distance, 'CACHE_MIN_CELLS', water.size)  # at the limit: cached
    distance.distances(water)
    assert [p.name.split('-')[0] for p in folder.iterdir()] == ['edt']
    monkeypatch.setattr(distance, 'CACHE_MIN_CELLS', water.size + 1)  # below it: not
    distance.distances(_mask(7, (4, 5)))
    assert len(list(folder.iterdir())) == 1


@pytest.mark.parametrize('damage', ['truncated', 'garbage', 'wrong shape', 'wrong dtype'])
def test_a_damaged_file_is_computed_again(cache, damage):
    water = _mask(4)
    distance.distances(water)
    (path,) = cache.iterdir()
    if damage == 'truncated':
        path.write_bytes(path.read_bytes()[:100])
    elif damage == 'garbage':
        path.write_bytes(b'not an array')
    elif damage == 'wrong shape':
        np.save(path, np.zeros((3, 3)))
    else:
        np.save(path, np.zeros(water.shape, np.float32))
    assert np.array_equal(distance.distances(water), ndimage.distance_transform_edt(water))
    assert np.array_equal(distance.distances(water), ndimage.distance_transform_edt(water))


@pytest.mark.parametrize('value', ['off', '', 'OFF', '0', 'none', 'None'])
def test_off_computes_and_writes_nothing(tmp_path, monkeypatch, value):
    monkeypatch.setenv(distance.CACHE_ENV, value)
    monkeypatch.setattr(distance, 'CACHE_MIN_CELLS', 0)
    monkeypatch.chdir(tmp_path)
    water = _mask(5)
    assert distance.cache_dir() is None
    assert np.array_equal(distance.distances(water), ndimage.distance_transform_edt(water))
    assert list(tmp_path.iterdir()) == []


def test_small_masks_are_not_cached(tmp_path, monkeypatch):
    monkeypatch.setenv(distance.CACHE_ENV, str(tmp_path))
    water = _mask(6)
    assert water.size < distance.CACHE_MIN_CELLS
    assert np.array_equal(distance.distances(water), ndimage.distance_transform_edt(water))
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_folder_costs_time_not_a_result(tmp_path, monkeypatch):
    blocker = tmp_path / 'a_file'
    blocker.write_text('x')
    monkeypatch.setenv(distance.CACHE_ENV, str(blocker / 'cache'))  # under a file: no mkdir
    monkeypatch.setattr(distance, 'CACHE_MIN_CELLS', 0)
    water = _mask(7)
    assert np.array_equal(distance.distances(water), ndimage.distance_transform_edt(water))


def test_the_default_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv(distance.CACHE_ENV, raising=False)
    monkeypatch.setenv('XDG_CACHE_HOME', str(tmp_path))
    assert distance.cache_dir() == tmp_path / 'usv_ngc'
    monkeypatch.delenv('XDG_CACHE_HOME')
    monkeypatch.setenv('HOME', str(tmp_path))
    assert distance.cache_dir() == tmp_path / '.cache' / 'usv_ngc'


def test_processes_starting_together_all_read_whole_arrays(cache):
    # Four processes miss at once and write the same file: each must get the whole array
    # (the rename is atomic), and no temporary file is left behind.
    water = _mask(8, (400, 300))
    np.save(cache.parent / 'water.npy', water)
    code = ('import sys, numpy as np; from usv_planner import distance; '
            'distance.CACHE_MIN_CELLS = 0; w = np.load(sys.argv[1]); '
            'r, c = distance.nearest_indices(w); np.save(sys.argv[2], np.stack([r, c]))')
    env = dict(os.environ)
    procs = [subprocess.Popen([sys.executable, '-c', code, str(cache.parent / 'water.npy'),
                               str(cache.parent / f'out{k}.npy')], env=env) for k in range(4)]
    assert [p.wait(timeout=120) for p in procs] == [0] * 4
    _, idx = ndimage.distance_transform_edt(water, return_indices=True)
    for k in range(4):
        assert np.array_equal(np.load(cache.parent / f'out{k}.npy'), idx)
    assert [p.name for p in cache.iterdir() if p.name.startswith('.tmp-')] == []
    assert np.array_equal(np.stack(distance.nearest_indices(water)), idx)
