"""
The team across hosts: the simulator and every guidance node in a network namespace of its
own (veth pairs to a bridge, addresses of the test's own), DDS discovery over that network
(not localhost-only, not shared memory), s1_n3 EAW in lockstep: the same metrics as a
single-host run. Skipped, saying why, where network namespaces cannot be made.
"""

import pytest

from conftest import analyze_json, batch_row, short_scenario
from hosts import Hosts, netns_available, network_env, run_team, sh


def test_s1_n3_eaw_across_network_namespaces(tmp_path, ros_env):
    why = netns_available()
    if why:
        pytest.skip(f'network namespaces cannot be made here: {why}')
    scenario = short_scenario(tmp_path, duration_s=80.0)
    params = tmp_path / 'params'
    ids = sh('usv-params', scenario, '--out', str(params), '--method', 'eaw').stdout.split()
    with Hosts(['base'] + [f'usv{i}' for i in ids],
               f'10.211.{int(ros_env["ROS_DOMAIN_ID"])}') as hosts:
        run = run_team(hosts, network_env(ros_env), tmp_path, params, ids)
    assert "failsafe ticks: {1: 0, 2: 0, 3: 0}" in run.sim_log
    row = analyze_json(run.bag, ros_env)
    expected = batch_row(scenario, 'eaw')
    assert row == {k: (None if isinstance(v, float) and v != v else v)
                   for k, v in expected.items()}
