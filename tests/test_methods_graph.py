"""The standard methods, and EAW's rule-aware mode, on the ROS graph: the batch run exactly."""

import pytest

from conftest import assert_bit_identical, encounter_scenario, run_demo


METHODS_TUNED = {'sbmpc_params': {'period_s': 3.0, 'speed_factors': [0.5, 1.0]},
                 'vo_params': {'margin_m': 30.0, 'heading_step_deg': 15.0}}
CASES = {
    # method: (its keys off their defaults, the keys of the run they must differ from)
    'sbmpc': (METHODS_TUNED, {}),
    'vo': (METHODS_TUNED, {}),
    # EAW with the rule-aware mode, its tunables off their defaults (colregs.<field>).
    'eaw': ({'guidance': {'colregs': True},
             'colregs_params': {'domain_m': 80.0, 'offsets_deg': [40.0, 60.0, 90.0],
                                'close_quarters_m': 20.0}},
            {'guidance': {'colregs': True}}),
}


@pytest.mark.parametrize('method', sorted(CASES))
def test_the_method_on_the_graph_is_its_batch_run(ros_env, tmp_path, method):
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    # The erratic vessel starts 70 % down its lane: the methods act within the 40 s. The
    # tunables off their defaults, from the scenario's keys: the nodes must read them
    # (usv-params writes them as sbmpc.<field>, vo.<field> and colregs.<field>).
    tuned, base = CASES[method]
    scenario = encounter_scenario(tmp_path, 40.0, share=0.7, **tuned)
    (tmp_path / 'default').mkdir()
    default = encounter_scenario(tmp_path / 'default', 40.0, share=0.7, **base)
    assert run(load_scenario(scenario), method).trace.positions != \
        run(load_scenario(default), method).trace.positions, 'the tunables changed nothing'
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, method, tag=method,
                            extra_env={'USV_FIGURES': '0'})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert_bit_identical(bag, scenario, [1, 2, 3], method)
    # The obstacle came within d (150 m): the method had a target to act on.
    result = run(load_scenario(scenario), method)
    assert result.metrics['min_obstacle_distance_m'] < 150.0
