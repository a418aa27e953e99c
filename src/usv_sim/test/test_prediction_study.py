"""EAW's prediction against the true path of an erratic obstacle, before, during and after."""

import numpy as np
from usv_sim.lab.experiments.prediction_study import summarize, turn_study


def test_both_models_are_exact_on_the_straight_legs_and_ctr_swings_less_in_a_swerve():
    cubic = summarize(turn_study('cubic', behavior='swerve'), 2.0)
    ctr = summarize(turn_study('ctr', behavior='swerve'), 2.0)
    for s in (cubic, ctr):
        assert s['after_max_m'] < 1e-6  # back on a straight course: exact again
        assert s['during_max_m'] > 20.0  # a swerve cannot be foreseen by either
    assert ctr['during_heading_max_rad'] < cubic['during_heading_max_rad']
    assert ctr['during_max_m'] < cubic['during_max_m']


def test_study_compares_each_point_with_the_truth_arc_length_ahead():
    study = turn_study('cubic', delta_s_m=40.0, z_points=4, behavior='erratic')
    assert study['errors_m'].shape[1] == 4
    # The nearer points are never worse on average than the farthest.
    mean = study['errors_m'].mean(axis=0)
    assert np.all(np.diff(mean) >= -1e-9)
