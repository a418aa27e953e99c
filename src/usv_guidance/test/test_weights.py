"""Eq. (2) has Figure 3's shape; the series of Eqs. (3), (4), (7) diminishes and sums to w_s."""

import math

import numpy as np
import pytest
from usv_guidance.weights import adaptive_weight, common_ratio, series_weights


def test_adaptive_weight_shape():
    d = np.linspace(0.5, 100.0, 200)
    for t_r in (1.0, 3.0, 6.0, 10.0):
        w = np.array([adaptive_weight(x, t_r, 0.2) for x in d])
        assert ((w > 0) & (w < 1)).all()
        assert (np.diff(w) < 0).all()  # grows as d_m shrinks
    for x in (5.0, 30.0, 100.0):
        assert adaptive_weight(x, 10.0) > adaptive_weight(x, 6.0) > adaptive_weight(x, 2.0)
    assert adaptive_weight(50.0, 6.0, 0.2) == pytest.approx(np.exp(-0.2 * 50.0 / 6.0))


@pytest.mark.parametrize('z', [2, 3, 5, 8, 20])
@pytest.mark.parametrize('w_s', [1e-6, 0.03, 0.5, 0.99])
def test_series_is_strictly_decreasing_and_sums_to_w_s(z, w_s):
    w = series_weights(w_s, z)
    assert len(w) == z + 1  # actual position plus Z predicted points (Eq. (7))
    assert w[0] == pytest.approx(w_s / 2)  # a = w_s / 2
    assert (np.diff(w) < 0).all()
    assert w.sum() == pytest.approx(w_s, rel=1e-12)
    p = common_ratio(z)
    assert 0 < p < 1
    assert np.allclose(w[1:] / w[:-1], p)


@pytest.mark.parametrize('z', [2, 3, 5, 8, 13, 40])
def test_the_ratio_is_the_root_to_the_last_bit(z):
    import math

    def excess(p):
        return sum(p ** k for k in range(1, z + 1)) - 1.0
    p = common_ratio(z)
    assert excess(p) <= 0.0 < excess(math.nextafter(p, 1.0))  # the largest such double


def test_the_default_ratio_is_the_one_every_result_was_made_with():
    # SciPy's brentq gave this double for Z = 5 (docs/RESULTS.md and the calibration used it).
    assert common_ratio(5) == 0.508660391642004
    assert common_ratio(2) == (math.sqrt(5.0) - 1.0) / 2.0  # the golden ratio's inverse


def test_series_needs_two_points():
    with pytest.raises(ValueError):
        common_ratio(1)


def test_the_default_k_w_is_the_papers_0_2():
    import math

    from usv_guidance.weights import adaptive_weight
    assert adaptive_weight(30.0, 6.0) == math.exp(-0.2 * 30.0 / 6.0)
