"""
The paper's nominal orderings, as our implementation meets them (or, marked, does not).

docs/RESULTS.md gives every figure and the reasons for the misses. A change that breaks an
ordering that holds fails CI; one that makes a known miss hold shows up as an XPASS failure
(strict), so the docs and this file are updated together.
"""

import pytest
from usv_sim.lab.batch import run_batch
from usv_sim.sim.scenario import resolve_scenario

# pytest-xdist: this module runs on one worker (tests/conftest.py ONE_WORKER), and its fixtures
# are of session scope: made once for the module's tests.

SCENARIOS = ('s1_n3', 's2_n3', 's1_n6', 's2_n6')
METHODS = ('unweighted', 'aw', 'eaw')


@pytest.fixture(scope='session')
def nominal():
    rows, _ = run_batch([resolve_scenario(s) for s in SCENARIOS], list(METHODS), 1, None, 2,
                        False)
    return {(r['scenario'], r['method']): r for r in rows}


def _get(nominal, scenario, key):
    return {m: nominal[(scenario, m)][key] for m in METHODS}


MISS_EFFORT = pytest.mark.xfail(strict=True, reason=(
    'the whole s2_n6 team turns right round in front of the obstacle with every method: the '
    'effort saturates at pi (docs/RESULTS.md)'))
MISS_XTE = pytest.mark.xfail(strict=True, reason=(
    's1_n3: EAW 1.3 m above AW, its predicted points push the leader wider in the nominal '
    'encounter (docs/RESULTS.md)'))


@pytest.mark.parametrize('scenario', ['s1_n3', 's2_n3', 's1_n6',
                                      pytest.param('s2_n6', marks=MISS_EFFORT)])
def test_eaw_needs_the_least_maneuvering_effort(nominal, scenario):
    e = _get(nominal, scenario, 'max_heading_change_rad')
    assert e['eaw'] < 0.99 * min(e['aw'], e['unweighted'])


@pytest.mark.parametrize('scenario', [pytest.param('s1_n3', marks=MISS_XTE), 's2_n3', 's1_n6',
                                      's2_n6'])
def test_cross_track_error_eaw_below_aw_below_unweighted(nominal, scenario):
    x = _get(nominal, scenario, 'max_cross_track_m')
    assert x['eaw'] < x['aw'] < x['unweighted']


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_weighting_cuts_the_cross_track_error(nominal, scenario):
    x = _get(nominal, scenario, 'max_cross_track_m')
    assert max(x['aw'], x['eaw']) < x['unweighted']
    # The centroid, in which the formation's offsets cancel, shows it more clearly.
    c = _get(nominal, scenario, 'max_centroid_cross_track_m')
    assert max(c['aw'], c['eaw']) < c['unweighted']


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_aw_and_eaw_keep_clear_of_the_nominal_obstacle(nominal, scenario):
    for m in ('aw', 'eaw'):
        assert nominal[(scenario, m)]['min_obstacle_distance_m'] >= 20.0


def test_every_nominal_run_reaches_the_goal(nominal):
    assert all(r['reached_goal'] for r in nominal.values())
