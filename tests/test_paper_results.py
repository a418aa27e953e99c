"""
The paper's nominal orderings that our implementation reproduces.

docs/RESULTS.md lists the ones it does not, and why. A change that breaks one of these fails
CI.
"""

import pytest
from usv_sim.batch import run_batch
from usv_sim.scenario import resolve_scenario

SCENARIOS = ('s1_n3', 's2_n3', 's1_n6', 's2_n6')


@pytest.fixture(scope='module')
def nominal():
    rows, _ = run_batch([resolve_scenario(s) for s in SCENARIOS], ['unweighted', 'aw', 'eaw'],
                        1, None, 2, False)
    return {(r['scenario'], r['method']): r for r in rows}


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_eaw_needs_the_least_maneuvering_effort(nominal, scenario):
    e = {m: nominal[(scenario, m)]['max_heading_change_rad'] for m in ('unweighted', 'aw',
                                                                       'eaw')}
    assert e['eaw'] < min(e['aw'], e['unweighted'])


@pytest.mark.parametrize('scenario', ('s1_n3', 's2_n3'))
def test_cross_track_error_eaw_below_aw_below_unweighted(nominal, scenario):
    x = {m: nominal[(scenario, m)]['max_cross_track_m'] for m in ('unweighted', 'aw', 'eaw')}
    assert x['eaw'] < x['aw'] < x['unweighted']


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_weighting_cuts_the_cross_track_error(nominal, scenario):
    x = {m: nominal[(scenario, m)]['max_cross_track_m'] for m in ('unweighted', 'aw', 'eaw')}
    assert max(x['aw'], x['eaw']) < 0.8 * x['unweighted']


@pytest.mark.parametrize('scenario', ('s2_n3', 's2_n6'))
def test_slow_teams_with_aw_and_eaw_do_not_collide(nominal, scenario):
    assert not nominal[(scenario, 'aw')]['collided']
    assert not nominal[(scenario, 'eaw')]['collided']


def test_every_nominal_run_reaches_the_goal(nominal):
    assert all(r['reached_goal'] for r in nominal.values())
