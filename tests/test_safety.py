"""
Collision-freedom on trials nobody tuned on (issue 11), as a system test.

The default parameters were calibrated on training trials (usv-calibrate: lambda trials from
default_rng(1001 ..), family trials from default_rng(2001 ..)); docs/RESULTS.md reports the
evaluation sets (seeds 9001 and 7001: 200 lambda and 100 family trials per scenario and
method). The trials here come from yet other seeds, so a change that only suits the reported
trials still fails. They are a tripwire, not the evaluation: 4 trials per scenario and method
(8 until the suite had to fit in 12 minutes; the 160 runs were 4 of its CPU minutes).
"""

import pytest
from usv_sim.lab.batch import run_batch
from usv_sim.sim.scenario import resolve_scenario

# pytest-xdist: this module runs on one worker (tests/conftest.py ONE_WORKER), and its fixtures
# are of session scope: made once for the module's tests.

SCENARIOS = ('s1_n3', 's2_n3', 's1_n6', 's2_n6')
HELD_OUT_SEED = 424_242
FAMILY_SEED = 515_151
TRIALS = 4


def _rows(methods, seed, family, guard, first_trial=1, trials=TRIALS):
    rows, _ = run_batch([resolve_scenario(s) for s in SCENARIOS], methods, trials, seed, 2,
                        False, family, guard, first_trial)
    return rows


@pytest.fixture(scope='session')
def held_out():
    return _rows(['aw', 'eaw'], HELD_OUT_SEED, False, None)


@pytest.fixture(scope='session')
def family_guarded():
    return _rows(['unweighted', 'aw', 'eaw'], FAMILY_SEED, True, True)


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_aw_and_eaw_never_come_within_10_m_on_held_out_trials(held_out, scenario):
    rows = [r for r in held_out if r['scenario'] == scenario]
    assert len(rows) == 2 * TRIALS and {r['trial'] for r in rows} == set(range(1, TRIALS + 1))
    worst = min(rows, key=lambda r: r['min_obstacle_distance_m'])
    assert not any(r['collided'] for r in rows), worst
    assert all(r['reached_goal'] for r in rows)


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_with_the_guard_no_method_collides_over_the_erratic_family(family_guarded, scenario):
    rows = [r for r in family_guarded if r['scenario'] == scenario]
    assert len(rows) == 3 * TRIALS and all(r['guard'] and r['family'] for r in rows)
    worst = min(rows, key=lambda r: r['min_obstacle_distance_m'])
    assert not any(r['collided'] for r in rows), worst


def test_the_guard_changes_nothing_when_no_obstacle_is_near(tmp_path):
    from conftest import short_scenario
    from usv_guidance.metrics import ROW_FIELDS
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    # The S1 obstacle starts 1.4 km ahead and runs away from the team, faster than it: it is
    # tracked by nobody, ever (the FOV is 150 m).
    sc = load_scenario(short_scenario(tmp_path, obstacles=[{
        'id': 1, 'start': [1620.0, 3840.0], 'goal': [1500.0, 4600.0], 'behavior': 'straight'}]))
    off = run(sc, 'eaw', guard=False)
    on = run(sc, 'eaw', guard=True)
    assert on.metrics['guard_acted_ticks'] == 0
    for k in ROW_FIELDS:
        assert on.metrics[k] == off.metrics[k], k
    assert on.trace.positions == off.trace.positions  # tick by tick, to the bit


def test_the_guard_acted_in_the_family_where_the_field_alone_came_close(family_guarded):
    # Not idle: somewhere in the family it had to replace commands.
    assert sum(r['guard_acted_ticks'] for r in family_guarded) > 0


BEYOND = ('s1_n3_two_obstacles', 'hetero_n4')


@pytest.mark.parametrize('scenario', BEYOND)
def test_the_beyond_paper_scenarios_run_collision_free_to_the_goal(scenario):
    """Two obstacles, and a team of mixed t_r: AW and EAW, nominal and held-out trials."""
    rows, _ = run_batch([resolve_scenario(scenario)], ['aw', 'eaw'], 4, HELD_OUT_SEED, 2,
                        False, False, None, 0)
    assert len(rows) == 8
    worst = min(rows, key=lambda r: r['min_obstacle_distance_m'])
    assert not any(r['collided'] for r in rows), worst
    assert all(r['reached_goal'] for r in rows)


def test_each_vessel_of_a_mixed_team_keeps_its_own_limits():
    """hetero_n4: every command and every state respect that USV's own t_r and v_max."""
    import numpy as np
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    sc = load_scenario('hetero_n4')
    a = run(sc, 'eaw').trace.arrays()
    rates = {u.limits.t_r_s for u in sc.usvs}
    assert len(rates) > 1  # really mixed
    for k, u in enumerate(sc.usvs):
        lim = u.limits
        assert np.nanmax(a['speeds'][:, k]) <= lim.v_max_mps + 1e-12
        assert np.nanmax(np.abs(a['cmd_yaw_rate'][:, k])) <= lim.w_max + 1e-12
        dv = np.diff(a['speeds'][:, k]) / sc.dt_s
        assert np.max(np.abs(dv)) <= lim.a_max + 1e-9
