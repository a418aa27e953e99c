"""The field's standard methods on the ROS graph: the bag is the batch run, bit for bit."""

import pytest

from conftest import assert_bit_identical, encounter_scenario, run_demo


@pytest.mark.parametrize('method', ['sbmpc', 'vo'])
def test_the_method_on_the_graph_is_its_batch_run(ros_env, tmp_path, method):
    from usv_sim.sim.runner import run
    from usv_sim.sim.scenario import load_scenario

    # The erratic vessel starts 70 % down its lane: the methods act within the 40 s. The
    # methods' tunables off their defaults, from the scenario's keys: the nodes must read
    # them (usv-params writes them as sbmpc.<field> and vo.<field>).
    tunables = {'sbmpc_params': {'period_s': 3.0, 'speed_factors': [0.5, 1.0]},
                'vo_params': {'margin_m': 30.0, 'heading_step_deg': 15.0}}
    scenario = encounter_scenario(tmp_path, 40.0, share=0.7, **tunables)
    (tmp_path / 'default').mkdir()
    default = encounter_scenario(tmp_path / 'default', 40.0, share=0.7)
    assert run(load_scenario(scenario), method).trace.positions != \
        run(load_scenario(default), method).trace.positions, 'the tunables changed nothing'
    proc, bag, _ = run_demo(ros_env, tmp_path, scenario, method, tag=method,
                            extra_env={'USV_FIGURES': '0'})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert_bit_identical(bag, scenario, [1, 2, 3], method)
    # The obstacle came within d (150 m): the method had a target to act on.
    result = run(load_scenario(scenario), method)
    assert result.metrics['min_obstacle_distance_m'] < 150.0
