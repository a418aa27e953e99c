"""usv-analyze's map for the land metrics, from a bag's status document (``land_of``)."""

import math

import numpy as np
from usv_guidance.metrics import open_water
from usv_sim.record.analyze import land_of
from usv_sim.sim.runner import cached_map
from usv_sim.sim.scenario import load_scenario

HARBOR = load_scenario('s1_n3').map_yaml
WATER, LAND = (1700.0, 3500.0), (2000.0, 3200.0)  # on the path; on the land strip


def test_the_status_names_the_map_or_open_water():
    _, field = cached_map(HARBOR)
    got = land_of({'map_yaml': HARBOR, 'scenario': 'anything'})
    pts = np.array([WATER, LAND])
    assert np.array_equal(got(pts), field.clearance(pts))
    assert got(pts)[0] > 50.0 and got(pts)[1] < 0.0
    assert land_of({'map_yaml': None, 'scenario': 's1_n3'}) is open_water


def test_a_map_not_on_this_machine_or_not_named_falls_back_to_the_scenario():
    pts = np.array([WATER, LAND])
    for status in ({'map_yaml': '/nowhere/harbor.yaml', 'scenario': 's1_n3'},
                   {'scenario': 's1_n3'}):
        got = land_of(status)
        assert got is not None and got(pts)[1] < 0.0 < got(pts)[0]
    # Neither: the land metrics are not measured.
    assert land_of({'map_yaml': '/nowhere/harbor.yaml', 'scenario': 's1_n3-otter-x'}) is None
    assert land_of({}) is None
    assert math.isinf(open_water(pts)[0])
