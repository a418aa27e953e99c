"""COLREGs encounter classification: trafficgen's sectors, each boundary, hysteresis."""

import math

import numpy as np
import pytest
from usv_guidance.rules.encounter import classify, EncounterTracker, relative_bearings


@pytest.mark.parametrize('beta, alpha, kind', [
    (0.0, 0.0, 'head-on'), (4.9, -4.9, 'head-on'), (5.1, 0.0, 'crossing-give-way'),
    (-5.1, 0.0, 'none'), (-5.1, 0.1, 'crossing-stand-on'),
    (45.0, -30.0, 'crossing-give-way'), (112.4, -112.0, 'crossing-give-way'),
    (112.6, -112.0, 'none'), (45.0, -112.6, 'overtaking-give-way'),
    (80.0, -112.6, 'none'), (45.0, 5.0, 'crossing-give-way'),
    (45.0, 5.2, 'none'),
    (-45.0, 30.0, 'crossing-stand-on'), (-112.4, 112.0, 'crossing-stand-on'),
    (180.0, 0.0, 'overtaking-stand-on'), (112.6, 67.5, 'overtaking-stand-on'),
    (247.4, -67.5, 'overtaking-stand-on'), (180.0, 67.6, 'none'),
    (0.0, 180.0, 'overtaking-give-way'), (67.5, 112.6, 'overtaking-give-way'),
    (-67.5, -112.6, 'overtaking-give-way'), (67.6, 180.0, 'none'),
    (90.0, 90.0, 'none'), (0.0, -30.0, 'none'), (0.0, 30.0, 'crossing-stand-on'),
])
def test_each_sector_on_both_sides_of_its_boundaries(beta, alpha, kind):
    assert classify(beta, alpha) == kind


def test_the_same_answers_as_trafficgens_own_classification():
    pytest.importorskip('trafficgen')
    from trafficgen.encounter import determine_colreg
    rng = np.random.default_rng(11)
    crit = (math.radians(67.5), math.radians(5.0), math.radians(5.0),
            [math.radians(112.5), math.radians(247.5)])
    kinds = set()
    for _ in range(4000):
        beta, alpha = rng.uniform(0.0, 360.0), rng.uniform(-180.0, 180.0)
        want = determine_colreg(math.radians(alpha), math.radians(beta), *crit).value
        want = 'none' if want == 'noRiskCollision' else want
        got = classify(beta, alpha)
        assert got == want, (beta, alpha)
        kinds.add(got)
    assert kinds == {'head-on', 'crossing-give-way', 'crossing-stand-on',
                     'overtaking-give-way', 'overtaking-stand-on', 'none'}


def test_relative_bearings_from_positions_and_rep_103_courses():
    north, south, west = math.pi / 2, -math.pi / 2, math.pi
    # A ship dead ahead coming the other way: head-on, both bearings 0.
    assert relative_bearings(0, 0, north, 0, 500, south) == pytest.approx((0.0, 0.0))
    # One on our starboard bow (north-east) heading west, crossing ahead: give way.
    beta, alpha = relative_bearings(0, 0, north, 300, 300, west)
    assert beta == pytest.approx(45.0) and alpha == pytest.approx(-45.0)
    assert classify(beta, alpha) == 'crossing-give-way'
    # The same seen from the other ship: stand on.
    beta, alpha = relative_bearings(300, 300, west, 0, 0, north)
    assert classify(beta, alpha) == 'crossing-stand-on'
    # A slower ship ahead on the same course: we overtake it, it is overtaken.
    assert classify(*relative_bearings(0, 0, north, 10, 400, north)) == 'overtaking-give-way'
    assert classify(*relative_bearings(10, 400, north, 0, 0, north)) == 'overtaking-stand-on'


def test_a_target_on_a_boundary_does_not_flip_and_a_judged_situation_keeps_its_type():
    tracker = EncounterTracker(margin_deg=5.0)
    assert tracker.update(1, 3.0, 0.0, False) == 'head-on'
    # Just over the head-on boundary: still head-on (not 5 deg inside the crossing sector).
    assert tracker.update(1, 6.0, -1.0, False) == 'head-on'
    assert tracker.update(1, 9.9, -1.0, False) == 'head-on'
    # Well inside: it changes.
    assert tracker.update(1, 10.5, -6.0, False) == 'crossing-give-way'
    # Risk of collision: judged now, kept whatever the bearings do after.
    assert tracker.update(1, 30.0, -20.0, True) == 'crossing-give-way'
    assert tracker.update(1, -40.0, 30.0, False) == 'crossing-give-way'
    assert tracker.held(1) == 'crossing-give-way'
    tracker.release(1)
    assert tracker.held(1) is None
    assert tracker.update(1, -40.0, 30.0, False) == 'crossing-stand-on'
    # Targets are kept apart.
    assert tracker.update(2, 180.0, 0.0, False) == 'overtaking-stand-on'
    assert tracker.held(1) == 'crossing-stand-on'


def test_angles_outside_the_principal_range_are_the_same_angles():
    assert classify(365.0, -360.0) == classify(5.0, 0.0) == 'head-on'
    assert classify(-180.0, 0.0) == classify(180.0, 0.0) == 'overtaking-stand-on'
    assert classify(400.0, -340.0) == classify(40.0, 20.0)


def test_exact_boundaries_strict_sectors_and_tolerances_of_0_001_rad():
    from usv_guidance.rules.encounter import LIMIT_DEG
    # More than 22.5 deg abaft the beam: 112.5 and 247.5 themselves are not.
    assert classify(112.5, 0.0) == 'none' and classify(247.5, 0.0) == 'none'
    assert classify(112.5 + 1e-9, 0.0) == 'overtaking-stand-on'
    assert classify(0.0, 112.5) == 'none' and classify(0.0, 247.5) == 'none'
    assert classify(0.0, 112.5 + 1e-9) == 'overtaking-give-way'
    # Tolerances include their end plus 0.001 rad.
    edge = 67.5 + LIMIT_DEG
    assert classify(180.0, edge) == 'overtaking-stand-on'
    assert classify(180.0, edge + 1e-9) == 'none'
    assert classify(edge, 180.0) == 'overtaking-give-way'
    assert classify(edge + 1e-9, 180.0) == 'none'
    five = 5.0 + LIMIT_DEG
    assert classify(five, -five) == 'head-on' and classify(-five, five) == 'head-on'
    assert classify(five + 1e-9, 0.0) == 'crossing-give-way'
    assert classify(0.0, five + 1e-9) == 'crossing-stand-on'
    # Crossing sectors: beta (alpha) strictly over 0 and under 112.5, the other bearing
    # strictly over -112.5 and at most 5 deg + 0.001 rad.
    assert classify(112.5, -30.0) == 'none' and classify(30.0, -112.5) == 'none'
    assert classify(30.0, -112.5 - 1e-9) == 'overtaking-give-way'
    assert classify(30.0, -112.5 + 1e-9) == 'crossing-give-way'
    assert classify(30.0, five) == 'crossing-give-way'
    assert classify(30.0, five + 1e-9) == 'none'
    assert classify(-30.0, 112.5) == 'none' and classify(-112.5, 30.0) == 'none'
    assert classify(-112.5 - 1e-9, 30.0) == 'overtaking-stand-on'
    assert classify(-112.5 + 1e-9, 30.0) == 'crossing-stand-on'
    assert classify(five, 30.0) == 'crossing-stand-on'
    assert classify(five + 1e-9, 30.0) == 'none'


def test_signed_angles_and_the_robust_classification_neighbourhood():
    from usv_guidance.rules.encounter import _signed, classify_robust
    assert [_signed(d) for d in (180.0, -180.0, 540.0, 181.0, -181.0, 360.5, -179.5)] == \
        [180.0, 180.0, 180.0, -179.0, 179.0, 0.5, -179.5]
    assert classify_robust(30.0, -30.0, 0.0) == 'crossing-give-way'
    assert classify_robust(4.3, 0.0, 0.5) == 'head-on'  # 5.3 would not be
    assert classify_robust(0.0, 4.3, 0.5) == 'head-on'
    assert classify_robust(0.0, -4.8, 0.5) is None  # -5.3 is not head-on
    assert classify_robust(-4.8, 0.0, 0.5) is None
    assert classify_robust(45.0, -108.0, 5.0) is None
    tracker = EncounterTracker()
    tracker.release(7)  # not tracked: nothing to end
    assert tracker.held(7) is None
