"""Scenario files are validated on load: each kind of bad file is refused by key."""

import pytest
from usv_sim.scenario import load_scenario, resolve_scenario, ScenarioError, shipped_scenarios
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
