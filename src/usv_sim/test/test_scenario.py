"""Scenario files are validated on load: each kind of bad file is refused by key."""

import datetime

import pytest
from usv_sim.sim.scenario import (DEFAULT_START_TIME, format_start_time, load_scenario,
                                  parse_start_time, resolve_scenario, ScenarioError,
                                  shipped_scenarios)
import yaml


def test_shipped_scenarios_load():
    names = shipped_scenarios()
    assert {'s1_n3', 's2_n3', 's1_n6', 's2_n6', 'hetero_n4', 's1_n3_two_obstacles'} <= set(
        names)
    for name in names:
        sc = load_scenario(name)
        assert sc.usvs and sc.leader_id in sc.usv_ids
    s1, s2 = load_scenario('s1_n3'), load_scenario('s2_n3')
    assert s1.limits(1).t_r_s == 6.0 and s1.limits(1).v_max_mps == 7.0
    assert s2.limits(1).t_r_s == 10.0 and s2.limits(1).v_max_mps == 5.0
    assert len(load_scenario('s1_n6').usvs) == 6
    hetero = load_scenario('hetero_n4')
    assert len({u.limits.t_r_s for u in hetero.usvs}) > 1
    assert len(load_scenario('s1_n3_two_obstacles').obstacles) == 2


def write(tmp_path, change, keep_map=False):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    if not keep_map:
        doc['map'] = load_scenario('s1_n3').map_yaml
    change(doc)
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize('change, key', [
    (lambda d: d.update(colour='red'), 'colour'),
    (lambda d: d['team'].update(t_r_s=0.0), 'team.t_r_s'),
    (lambda d: d['team'].update(t_r_s='slow'), 'team.t_r_s'),
    (lambda d: d['team'].update(v_max_mps=-1.0), 'team.v_max_mps'),
    (lambda d: d['team'].update(n=0), 'team.n'),
    (lambda d: d['team'].update(leader=9), 'team.leader'),
    (lambda d: d.update(guidance={'repel_ratio': 1.2}), 'guidance.repel_ratio'),
    (lambda d: d.update(guidance={'fov_radius_m': 'far'}), 'guidance.fov_radius_m'),
    (lambda d: d.update(dt_s=0), 'dt_s'),
    (lambda d: d.update(start=[1.0]), 'start'),
    (lambda d: d.update(map='nowhere.yaml'), 'map'),
    (lambda d: d['obstacles'][0].update(behavior='angry'), 'obstacles[0].behavior'),
    (lambda d: d['obstacles'][0].update(speed_mps=0), 'obstacles[0].speed_mps'),
    (lambda d: d['team'].update(usvs=[{'id': 7}]), 'team.usvs[0].id'),
    (lambda d: d.pop('goal'), 'goal'),
    (lambda d: d.update(start_time='noon'), 'start_time'),
    (lambda d: d.update(start_time='1969-07-20T20:17:00Z'), 'start_time'),
    (lambda d: d.update(start_time=12), 'start_time'),
    (lambda d: d.update(sbmpc_params={'horizon_s': 0.0}), 'sbmpc_params.horizon_s'),
    (lambda d: d.update(sbmpc_params={'speed_factors': 1.0}), 'sbmpc_params.speed_factors'),
    (lambda d: d.update(sbmpc_params={'course_offsets_deg': [0, 270]}),
     'sbmpc_params.course_offsets_deg'),
    (lambda d: d.update(vo_params={'margin': 30.0}), 'vo_params.margin'),
    (lambda d: d.update(vo_params={'speed_shares': []}), 'vo_params.speed_shares'),
])
def test_bad_scenarios_are_refused_naming_the_key(tmp_path, change, key):
    path = write(tmp_path, change, keep_map=key == 'map')
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert f"'{key}'" in str(err.value) and path in str(err.value)


def test_unknown_scenario_and_unreadable_file(tmp_path):
    with pytest.raises(ScenarioError, match='no such scenario'):
        load_scenario('s9_n99')
    bad = tmp_path / 'x.yaml'
    bad.write_text('team: [unclosed\n')
    with pytest.raises(ScenarioError, match='not a readable YAML'):
        load_scenario(str(bad))


def test_start_time_is_a_real_date_in_ns_since_the_epoch(tmp_path):
    # 2025-01-01T12:00:00Z = 20089 days + 12 h after the epoch.
    noon = (20089 * 86400 + 12 * 3600) * 1_000_000_000
    assert parse_start_time(DEFAULT_START_TIME) == noon == load_scenario('s1_n3').start_ns
    assert parse_start_time('2025-01-01T13:00:00+01:00') == noon  # offsets honoured
    assert parse_start_time('2025-01-01T12:00:00') == noon  # naive = UTC
    assert parse_start_time(datetime.datetime(2025, 1, 1, 12)) == noon
    assert parse_start_time('2025-01-01T12:00:00.25Z') == noon + 250_000_000
    assert format_start_time(noon) == DEFAULT_START_TIME
    assert format_start_time(noon + 250_000_000) == '2025-01-01T12:00:00.25Z'
    # YAML reads an unquoted date-time as a datetime: accepted as well.
    path = tmp_path / 'dated.yaml'
    text = open(write(tmp_path, lambda d: None), encoding='utf-8').read()
    path.write_text(text + 'start_time: 2030-06-01T08:30:00Z\n')
    assert load_scenario(str(path)).start_ns == parse_start_time('2030-06-01T08:30:00Z')


def test_the_methods_tunables_from_the_scenario_a_params_file_and_to_the_nodes(tmp_path):
    from usv_sim.sim.node_params import node_parameters
    from usv_sim.sim.scenario import apply_params, check_params

    path = write(tmp_path, lambda d: d.update(
        sbmpc_params={'period_s': 3, 'speed_factors': [0.5, 1]},
        vo_params={'margin_m': 30.0}))
    sc = load_scenario(path)
    assert sc.sbmpc_params.period_s == 3.0 and sc.sbmpc_params.speed_factors == (0.5, 1.0)
    assert sc.vo_params.margin_m == 30.0 and sc.vo_params.horizon_s == 60.0
    assert load_scenario('s1_n3').sbmpc_params == sc.sbmpc_params.__class__()
    got = check_params({'sbmpc.k_p': 2, 'vo.speed_shares': [0, 1], 'eta_2': 0.03}, 'f.yaml')
    assert got == {'sbmpc.k_p': 2.0, 'vo.speed_shares': [0.0, 1.0], 'eta_2': 0.03}
    applied = apply_params(sc, got)
    assert applied.sbmpc_params.k_p == 2.0 and applied.sbmpc_params.period_s == 3.0
    assert applied.vo_params.speed_shares == (0.0, 1.0) and applied.guidance.eta_2 == 0.03
    for bad, key in (({'sbmpc.horizon_s': -1.0}, 'sbmpc.horizon_s'),
                     ({'vo.speed_shares': 0.5}, 'vo.speed_shares'),
                     ({'sbmpc.nope': 1.0}, 'sbmpc.nope'), ({'guard.radius_m': 0.0},
                                                           'guard.radius_m')):
        with pytest.raises(ScenarioError, match=f"f.yaml: key '{key}'"):
            check_params(bad, 'f.yaml')
    # usv-params hands every node the tunables and its hull clearances.
    guidance = node_parameters(sc, 'sbmpc', 0, None)['guidance_2']
    ros = guidance['/usv_2/guidance_node']['ros__parameters']
    assert ros['sbmpc.period_s'] == 3.0 and ros['sbmpc.speed_factors'] == [0.5, 1.0]
    assert ros['vo.margin_m'] == 30.0 and ros['guard.radius_m'] == sc.guard_params.radius_m
    assert ros['clearance_m'] == '1:0.0'  # the paper's points: one obstacle, no hulls
    assert ros['team_clearance_m'] == ' '.join(  # and its team mates, points too
        f'{u}:0.0' for u in sc.usv_ids if u != 2)
    assert ros['guard.team_radius_m'] == 0.0  # the guard leaves them to the field


def test_the_rule_aware_mode_s_tunables_from_the_scenario_a_params_file_and_to_the_nodes(
        tmp_path):
    from usv_guidance.rules.mode import ModeParams
    from usv_sim.sim.node_params import node_parameters
    from usv_guidance.waypoints import WaypointPath
    from usv_sim.sim.runner import make_guidance
    from usv_sim.sim.scenario import apply_params, check_params

    path = write(tmp_path, lambda d: d.update(
        guidance={'colregs': True},
        colregs_params={'domain_m': 80, 'offsets_deg': [40, 60, 90], 'close_quarters_m': 20}))
    sc = load_scenario(path)
    assert sc.colregs_params == ModeParams(domain_m=80.0, offsets_deg=(40.0, 60.0, 90.0),
                                           close_quarters_m=20.0)
    assert load_scenario('s1_n3').colregs_params == ModeParams()
    # The batch runner's guidance objects: the leader's rule layer has them.
    path = WaypointPath.from_points([sc.start, sc.goal])
    guidance = make_guidance(sc, 'eaw', path, None)
    leader = guidance[sc.leader_id].rules
    assert leader.params == sc.colregs_params and leader.supervisor.params.domain_m == 80.0
    # A parameter file, and its errors named.
    got = check_params({'colregs.horizon_tr': 25, 'colregs.offsets_deg': [35, 90]}, 'f.yaml')
    assert got == {'colregs.horizon_tr': 25.0, 'colregs.offsets_deg': [35.0, 90.0]}
    applied = apply_params(sc, got)
    assert applied.colregs_params.horizon_tr == 25.0
    assert applied.colregs_params.offsets_deg == (35.0, 90.0)
    assert applied.colregs_params.domain_m == 80.0  # the scenario's, not overridden
    for bad, key in (({'colregs.domain_m': -1.0}, 'colregs.domain_m'),
                     ({'colregs.offsets_deg': [60.0, 30.0]}, 'colregs.offsets_deg'),
                     ({'colregs.nope': 1.0}, 'colregs.nope')):
        with pytest.raises(ScenarioError, match=f"f.yaml: key '{key}'"):
            check_params(bad, 'f.yaml')
    for bad, key in (({'domain_m': 'x'}, 'colregs_params.domain_m'),
                     ({'nope': 1.0}, 'colregs_params')):
        with pytest.raises(ScenarioError, match=key):
            load_scenario(write(tmp_path, lambda d: d.update(colregs_params=bad)))
    # usv-params hands every guidance node the mode's tunables.
    ros = node_parameters(sc, 'eaw', 0, None)['guidance_2']['/usv_2/guidance_node'][
        'ros__parameters']
    assert ros['colregs'] is True and ros['colregs.domain_m'] == 80.0
    assert ros['colregs.offsets_deg'] == [40.0, 60.0, 90.0]
    assert ros['colregs.close_quarters_m'] == 20.0
