"""usv-encounters: the importer against trafficgen's values, the scale rule, the scorecard."""

import glob
import json
import math
import os

import numpy as np
import pytest

pytest.importorskip('trafficgen')
pytest.importorskip('pyproj')

from usv_guidance.params import GuidanceParams  # noqa: E402
from usv_sim.lab.encounters import colregs  # noqa: E402
from usv_sim.lab.encounters.build import scenario_doc, TeamOptions, write_scenario  # noqa: E402
from usv_sim.lab.encounters.cli import main  # noqa: E402
from usv_sim.lab.encounters.importer import (EncounterError, load_situation,  # noqa: E402
                                             projector)
from usv_sim.lab.encounters.scaling import encounter_guidance  # noqa: E402
from usv_sim.sim.runner import check_scenario  # noqa: E402
from usv_sim.sim.scenario import load_scenario  # noqa: E402

# The repository root: USV_ROOT (scripts/env.sh sets it; benchmarks/mutation.sh, whose work
# folder holds copies of the tests elsewhere, too), else four folders up from this file.
ROOT = os.environ.get('USV_ROOT') or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))))
SET = os.path.join(ROOT, 'data', 'encounters', 'dnv_baseline', 'situations')
FILES = sorted(glob.glob(os.path.join(SET, '*.json')))


def test_the_committed_set_is_the_55_baseline_situations():
    assert len(FILES) == 55
    types = [t for f in FILES for t in load_situation(f).encounter_types]
    assert len(types) == 140 and 'no-risk-collision' not in types


@pytest.mark.parametrize('name', ['traffic_situation_01.json', 'traffic_situation_12.json',
                                  'traffic_situation_44.json'])
def test_positions_and_courses_round_trip_against_trafficgens_values(name):
    from pyproj import Geod

    path = os.path.join(SET, name)
    s = load_situation(path)
    doc = json.load(open(path))
    _, inv = projector(*s.origin)
    geod = Geod(ellps='WGS84')
    for raw, ship in zip([doc['ownShip']] + doc['targetShips'], [s.own] + list(s.targets)):
        for wp, (x, y) in zip(raw['waypoints'], ship.track):
            lon, lat = inv.transform(x, y)
            _, _, d = geod.inv(wp['position']['lon'], wp['position']['lat'], lon, lat)
            assert d < 1.0
            # and the distance from the origin is the geodesic one (an equidistant frame)
            _, _, r = geod.inv(s.origin[1], s.origin[0], wp['position']['lon'],
                               wp['position']['lat'])
            assert abs(math.hypot(x, y) - r) < 1.0
        heading = raw['initial']['heading']
        assert abs((ship.course_deg - heading + 180.0) % 360.0 - 180.0) < 0.1
        assert math.isclose(ship.speed_mps, raw['waypoints'][0]['leg']['sog'] * 1852 / 3600)


def test_hulls_and_the_hand_checked_clearance(tmp_path):
    s = load_situation(os.path.join(SET, 'traffic_situation_21.json'))  # HO, HO, HO
    sizes = {(t.length_m, t.width_m) for t in s.targets}
    assert sizes <= {(50.0, 10.0), (122.0, 20.0), (178.0, 30.0)}
    big = [t for t in s.targets if t.length_m == 178.0]
    if big:
        assert math.isclose(big[0].hull_radius_m, 0.5 * math.hypot(178.0, 30.0))  # 90.26 m
    sc = load_scenario(write_scenario(s, str(tmp_path), TeamOptions()))
    check_scenario(sc)
    r_usv = 0.5 * math.hypot(5.0, 2.0)
    assert sc.usvs[0].hull_radius_m == pytest.approx(r_usv, abs=1e-3)
    assert sc.clearance(1) == {k + 1: pytest.approx(r_usv + t.hull_radius_m, abs=2e-3)
                               for k, t in enumerate(s.targets)}
    assert sc.map_yaml is None and sc.path_file.endswith('.path.json')


def test_the_scale_rule_gives_the_harbor_values_at_harbor_speeds():
    base = GuidanceParams()
    harbor = encounter_guidance(base, 7.0, 8.0, 0.0)
    assert harbor == {'fov_radius_m': 150.0, 'delta_s_m': 98.74}
    sea = encounter_guidance(base, 6.43, 9.8, 93.0)
    assert sea['fov_radius_m'] == pytest.approx(10.0 * (6.43 + 9.8) + 93.0)
    assert sea['delta_s_m'] == pytest.approx(98.74 / 8.0 * 9.8, abs=1e-3)


def test_the_window_starts_before_the_first_planned_cpa():
    s = load_situation(os.path.join(SET, 'traffic_situation_07.json'))
    doc, path = scenario_doc(s, 'x', TeamOptions(lead_s=120.0, tail_s=60.0))
    t0, t1 = doc['encounter']['window_s']
    assert min(doc['encounter']['planned_tcpa_s']) == pytest.approx(120.0, abs=1e-3)
    assert max(doc['encounter']['planned_tcpa_s']) <= t1 - t0
    # the team's route is the own ship's track between the two times
    (x0, y0), (x1, y1) = path['waypoints'][0], path['waypoints'][-1]
    assert math.hypot(x1 - x0, y1 - y0) == pytest.approx(s.own.speed_mps * (t1 - t0), abs=0.01)


def _arrays(turn_deg, turn_at_s, target_from='starboard'):
    """
    Return the arrays of a constructed encounter.

    A leader sailing north at 5 m/s turns by ``turn_deg`` at ``turn_at_s``; a target crosses
    from the starboard (east) or port side, the two meeting at about 60 s if nothing turns.
    """
    t = np.arange(0.0, 90.0, 0.5)
    yaw = np.where(t >= turn_at_s, math.pi / 2 + math.radians(turn_deg), math.pi / 2)
    x = np.cumsum(5.0 * np.cos(yaw)) * 0.5
    y = np.cumsum(5.0 * np.sin(yaw)) * 0.5
    side = 1.0 if target_from == 'starboard' else -1.0
    ox = side * (300.0 - 5.0 * t)  # crosses the route ahead at about 60 s
    oy = np.full_like(t, 300.0)
    return {'times_s': t, 'positions': np.stack([x, y], axis=1)[:, None, :],
            'yaws': yaw[:, None], 'speeds': np.full((len(t), 1), 5.0),
            'obstacles': np.stack([ox, oy], axis=1)[:, None, :]}


ROUTE = np.array([[0.0, 0.0], [0.0, 2000.0]])


def _card(arrays, kind, fov_m=500.0):
    return colregs.scorecard(arrays, [2.7], [25.0], [kind], 0, ROUTE, fov_m, 6.0, 5.0)[0]


def test_a_constructed_starboard_give_way_passes_and_a_port_one_fails():
    # Detected at once (500 m sensing range), turns at 15 s, 45 s before the crossing.
    good = _card(_arrays(-40.0, 15.0), 'crossing-give-way')
    assert good['alteration_deg'] == pytest.approx(-40.0) and good['readable']
    assert good['early'] and good['clear'] and good['gave_way'] is True
    port = _card(_arrays(40.0, 15.0), 'crossing-give-way')
    assert port['alteration_deg'] == pytest.approx(40.0) and port['gave_way'] is False
    late = _card(_arrays(-40.0, 200.0), 'crossing-give-way')
    assert late['onset_s'] is None and late['gave_way'] is False
    # Overtaking give-way may pass on either side (Rule 13).
    assert _card(_arrays(40.0, 15.0), 'overtaking-give-way')['gave_way'] is True


def test_a_constructed_stand_on_keeps_course_and_does_not_turn_to_port_for_a_port_vessel():
    # Acting 45 s before the crossing (the TCPA on the route then under STAND_ON_TR t_r =
    # 60 s): kept.
    kept = _card(_arrays(-40.0, 15.0, 'port'), 'crossing-stand-on')
    assert kept['onset_tcpa_s'] == pytest.approx(45.0, abs=0.5)
    assert kept['relative_bearing_deg'] > 0 and kept['stood_on'] is True
    # The same turn by a vessel of t_r = 3 s (STAND_ON_TR t_r = 30 s): too soon, the
    # give-way vessel was not yet plainly failing to act.
    soon = colregs.scorecard(_arrays(-40.0, 15.0, 'port'), [2.7], [25.0],
                             ['crossing-stand-on'], 0, ROUTE, 500.0, 3.0, 5.0)[0]
    assert soon['onset_tcpa_s'] > colregs.STAND_ON_TR * 3.0 and soon['stood_on'] is False
    assert kept['stand_on_faults'] == '' and soon['stand_on_faults'] == 'too soon'
    to_port = _card(_arrays(40.0, 35.0, 'port'), 'crossing-stand-on')
    assert to_port['stood_on'] is False
    assert to_port['stand_on_faults'] == 'to port for a vessel on the port side'
    # With a 250 m range the target is seen at about 25 s: a turn at 2 s is no stand-on.
    early = _card(_arrays(-40.0, 2.0, 'port'), 'crossing-stand-on', fov_m=250.0)
    assert early['detected_s'] > 2.0 and early['stood_on'] is False
    assert early['stand_on_faults'].startswith('altered before detection')
    # Straight on into the crossing vessel: not clear, and nothing else.
    rammed = colregs.scorecard(_arrays(0.0, 1e9, 'port'), [2.7], [25.0],
                               ['crossing-stand-on'], 0, ROUTE, 500.0, 6.0, 5.0)[0]
    assert rammed['stand_on_faults'] == 'not clear'


def _two_targets(turn_at_s):
    """Target 1 crossing from starboard (as in _arrays); target 2 far off, crossing from port."""
    a = _arrays(-40.0, turn_at_s)
    t = a['times_s']
    far = np.stack([-(800.0 - 5.0 * t), np.full_like(t, 800.0)], axis=1)
    a['obstacles'] = np.concatenate([a['obstacles'], far[:, None, :]], axis=1)
    return a


def test_a_stand_on_turn_made_for_another_ship_is_excused_not_kept():
    # The leader turns 40 degrees to starboard at 15 s: a kept give-way for target 1, and
    # for target 2 (crossing from port, the TCPA on the route then about 150 s) too soon.
    give, stand = colregs.scorecard(_two_targets(15.0), [2.7], [25.0, 25.0],
                                    ['crossing-give-way', 'crossing-stand-on'], 0, ROUTE,
                                    2000.0, 6.0, 5.0)
    assert give['gave_way'] is True and give['excused_by'] is None
    assert give['stand_on_faults'] is None
    assert stand['onset_s'] == give['onset_s'] == 15.0
    assert stand['onset_tcpa_s'] > colregs.STAND_ON_TR * 6.0
    assert stand['stood_on'] is False and stand['stand_on_faults'] == 'too soon'
    assert stand['excused_by'] == 1
    # The same turn at 50 s is late for target 1 (10 s before its CPA): no kept give-way,
    # so nothing excuses the stand-on vessel's turn (still too soon for target 2).
    give, stand = colregs.scorecard(_two_targets(50.0), [2.7], [25.0, 25.0],
                                    ['crossing-give-way', 'crossing-stand-on'], 0, ROUTE,
                                    2000.0, 6.0, 5.0)
    assert give['gave_way'] is False
    assert stand['stand_on_faults'] == 'too soon' and stand['excused_by'] is None
    # Alone, target 2's row is the strict one.
    a = _two_targets(15.0)
    a['obstacles'] = a['obstacles'][:, 1:]
    alone = colregs.scorecard(a, [2.7], [25.0], ['crossing-stand-on'], 0, ROUTE, 2000.0,
                              6.0, 5.0)[0]
    assert alone['stand_on_faults'] == 'too soon' and alone['excused_by'] is None


def test_only_a_too_soon_alteration_shared_with_a_kept_manoeuvre_is_excused():
    def row(target, onset, **kw):
        base = {'target': target, 'onset_s': onset, 'gave_way': None, 'stood_on': None}
        return base | kw

    def excused(rows):
        return [r['excused_by'] for r in colregs.excuse_multi_vessel(rows)]

    soon = {'stood_on': False, 'stand_on_faults': 'too soon'}
    assert excused([row(1, 10.0, gave_way=True), row(2, 10.0, **soon)]) == [None, 1]
    # A permitted stand-on action for another ship excuses too; the first such target counts.
    assert excused([row(1, 10.0, stood_on=True, stand_on_faults=''), row(2, 10.0, **soon),
                    row(3, 10.0, gave_way=True)]) == [None, 1, None]
    assert excused([row(1, 10.0, gave_way=False), row(2, 10.0, **soon)]) == [None, None]
    assert excused([row(1, 10.5, gave_way=True), row(2, 10.0, **soon)]) == [None, None]
    # Every other target is looked at, not only the first.
    assert excused([row(1, 99.0, gave_way=True), row(2, 10.0, **soon),
                    row(3, 10.0, gave_way=True)]) == [None, 3, None]
    assert excused([row(1, None, gave_way=True), row(2, None, **soon)]) == [None, None]
    for faults in ('too soon, not clear', 'altered before detection, too soon',
                   'to port for a vessel on the port side', ''):
        rows = [row(1, 10.0, gave_way=True), row(2, 10.0, stood_on=not faults,
                                                 stand_on_faults=faults)]
        assert excused(rows) == [None, None], faults
    # Two stand-on rows that are both too soon do not excuse each other.
    assert excused([row(1, 10.0, **soon), row(2, 10.0, **soon)]) == [None, None]


def _bad(tmp_path, name, doc):
    f = tmp_path / name
    f.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return f


def test_bad_situations_are_one_line_naming_file_and_field(tmp_path, capsys):
    good = json.load(open(os.path.join(SET, 'traffic_situation_01.json')))
    no_targets = dict(good, targetShips=[])
    no_wps = json.loads(json.dumps(good))
    no_wps['ownShip']['waypoints'] = no_wps['ownShip']['waypoints'][:1]
    cases = [('scenario.json', '{"name": "s1_n3", "map": "x"}', "'ownShip'"),
             ('text.json', 'not json at all', 'not a readable JSON file'),
             ('no_targets.json', no_targets, "'targetShips'"),
             ('one_wp.json', no_wps, "'ownShip.waypoints'")]
    for name, doc, field in cases:
        f = _bad(tmp_path, name, doc)
        with pytest.raises(EncounterError) as exc:
            load_situation(str(f))
        assert str(f) in str(exc.value) and field in str(exc.value)
        out = tmp_path / f'out_{name}'
        assert main(['import', str(f), '--out', str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count('\n') == 1 and field in err and not out.exists()


def test_a_target_without_dimensions_gets_the_default_and_a_warning(tmp_path):
    doc = json.load(open(os.path.join(SET, 'traffic_situation_01.json')))
    del doc['targetShips'][0]['static']['dimensions']
    f = _bad(tmp_path, 'nodims.json', doc)
    warnings = []
    s = load_situation(str(f), warn=warnings.append)
    assert (s.targets[0].length_m, s.targets[0].width_m) == (50.0, 10.0)
    assert len(warnings) == 1 and 'targetShips[0].static.dimensions' in warnings[0]


def test_erratic_targets_reuse_the_obstacle_family_triggered_at_the_field_of_view():
    s = load_situation(os.path.join(SET, 'traffic_situation_01.json'))
    doc, _ = scenario_doc(s, 'x', TeamOptions(behavior='zigzag'))
    o = doc['obstacles'][0]
    assert o['behavior'] == 'zigzag' and o['trigger_range_m'] == doc['guidance']['fov_radius_m']
    assert o['max_turn_rate_radps'] == 0.1
    straight, _ = scenario_doc(s, 'x', TeamOptions())
    assert straight['obstacles'][0]['behavior'] == 'straight'
    assert 'trigger_range_m' not in straight['obstacles'][0]


def test_run_takes_a_folder_of_imported_scenarios(tmp_path):
    scen = tmp_path / 'scenarios'
    assert main(['import', os.path.join(SET, 'traffic_situation_03.json'), '--out',
                 str(scen)]) == 0
    assert sorted(os.listdir(scen)) == ['traffic_situation_03.path.json',
                                        'traffic_situation_03.yaml']
    out = tmp_path / 'out'
    assert main(['run', str(scen), '--methods', 'aw', '--jobs', '1', '--no-figures',
                 '--traces', '--out', str(out)]) == 0
    cards = json.load(open(out / 'scorecard.json'))
    assert [c['type'] for c in cards] == ['crossing-stand-on']
    # --traces: the trajectories in the local frame, with the frame's origin and the types.
    assert sorted(os.listdir(out / 'traces')) == ['traffic_situation_03-aw.csv',
                                                  'traffic_situation_03-aw.json']
    doc = json.load(open(out / 'traces' / 'traffic_situation_03-aw.json'))
    situation = load_situation(os.path.join(SET, 'traffic_situation_03.json'))
    assert doc['origin'] == {'lat': situation.origin[0], 'lon': situation.origin[1]}
    assert [t['encounter_type'] for t in doc['targets']] == ['crossing-stand-on']
    assert doc['trial'] is None and doc['method'] == 'aw'


def _still_leader(t, ox, oy, speed=5.0, n=1, leader=0):
    """Return a team of ``n`` at rest facing north (speed as given), a target at (ox, oy)(t)."""
    pos = np.zeros((len(t), n, 2))
    pos[:, :, 0] = 1000.0 * np.arange(n)[None, :]  # others far away, east
    pos[:, leader, 0] = 0.0
    speeds = np.full((len(t), n), 5.0)
    speeds[:, leader] = speed
    return {'times_s': t + 100.0, 'positions': pos, 'yaws': np.full((len(t), n), math.pi / 2),
            'speeds': speeds, 'obstacles': np.stack([ox, oy], axis=1)[:, None, :]}


def test_cpa_tcpa_detection_and_bearing_by_hand():
    t = np.arange(0.0, 11.0)
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0))
    for kind in ('head-on', 'crossing-stand-on', 'none'):
        card = colregs.scorecard(arrays, [2.0], [3.0], [kind], 0, ROUTE, 60.0, 6.0, 5.0)[0]
        # Closest at t = 10 s (50 m between centres, 45 m between hulls); within 60 m from
        # t = 6.7 s, so first seen at the sample t = 7 s, at (30, 50): 31 deg to starboard.
        assert (card['target'], card['type']) == (1, kind)
        assert card['cpa_m'] == pytest.approx(45.0) and card['tcpa_s'] == 10.0
        assert card['detected_s'] == 7.0
        assert card['relative_bearing_deg'] == pytest.approx(math.degrees(math.atan2(50, 30))
                                                             - 90.0)
        assert card['onset_s'] is None and card['onset_before_cpa_s'] is None
        assert card['alteration_deg'] == 0.0 and card['min_speed_ratio'] == 1.0
        assert not card['readable'] and not card['early'] and card['clear']
    head_on, stand_on, other = (colregs.scorecard(arrays, [2.0], [3.0], [k], 0, ROUTE, 60.0,
                                                  6.0, 5.0)[0] for k in
                                ('head-on', 'crossing-stand-on', 'none'))
    assert head_on['gave_way'] is False and head_on['stood_on'] is None
    assert stand_on['stood_on'] is True and stand_on['gave_way'] is None
    assert other['gave_way'] is None and other['stood_on'] is None
    # Never within range: the window is the closest approach alone.
    far = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 40.0, 6.0, 5.0)[0]
    assert far['detected_s'] is None and far['cpa_m'] == pytest.approx(45.0)


def test_the_safety_margin_and_the_readable_turn_are_inclusive():
    t = np.arange(0.0, 11.0)
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0))
    on = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0,
                           safety_margin_m=45.0)[0]
    off = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0,
                            safety_margin_m=45.001)[0]
    assert on['clear'] and not off['clear']
    # Rule 8(b): 30 deg; the former 15 deg is reported as readable_15.
    for turn, readable, readable_15 in ((-30.001, True, True), (-29.99, False, True),
                                        (-15.001, False, True), (-14.99, False, False)):
        card = _card(_arrays(turn, 15.0), 'crossing-give-way')
        assert card['alteration_deg'] == pytest.approx(turn)
        assert (card['readable'], card['readable_15']) == (readable, readable_15), turn
        assert card['gave_way'] is readable


def test_a_slower_leader_is_a_readable_speed_change_and_no_stand_on():
    t = np.arange(0.0, 11.0)
    speed = np.where(t >= 8.0, 2.5, 5.0)  # half the cruise speed from t = 8 s
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0))
    arrays['speeds'] = speed[:, None]
    card = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0)[0]
    assert card['min_speed_ratio'] == 0.5 and card['readable']
    arrays['speeds'] = np.where(t >= 8.0, 3.5, 5.0)[:, None]  # 0.7: readable_15 only
    card = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0)[0]
    assert card['min_speed_ratio'] == 0.7 and card['readable_15'] and not card['readable']
    arrays['speeds'] = np.where(t >= 8.0, 2.6, 5.0)[:, None]  # 0.52: not yet half
    card = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0)[0]
    assert not card['readable']
    arrays['speeds'] = np.where(t >= 3.0, 4.4, 5.0)[:, None]  # slowed before it saw the target
    card = colregs.scorecard(arrays, [2.0], [3.0], ['crossing-stand-on'], 0, ROUTE, 60.0, 6.0,
                             5.0)[0]
    assert card['stood_on'] is False
    arrays['speeds'] = np.where(t >= 3.0, 4.6, 5.0)[:, None]  # 0.92 of cruise: kept
    card = colregs.scorecard(arrays, [2.0], [3.0], ['crossing-stand-on'], 0, ROUTE, 60.0, 6.0,
                             5.0)[0]
    assert card['stood_on'] is True


def test_each_target_and_the_leader_by_index():
    t = np.arange(0.0, 11.0)
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0), n=2, leader=1)
    arrays['positions'][:, 1, 0] = 0.0  # the leader (index 1) at the origin
    arrays['positions'][:, 0, :] = [[3000.0, 0.0]]
    second = np.stack([np.full_like(t, 0.0), 80.0 - 2.0 * t], axis=1)
    arrays['obstacles'] = np.stack([arrays['obstacles'][:, 0], second], axis=1)
    cards = colregs.scorecard(arrays, [2.0, 1.0], [3.0, 4.0], ['head-on', 'crossing-stand-on'],
                              1, ROUTE, 60.0, 6.0, 5.0)
    assert [c['target'] for c in cards] == [1, 2]
    assert cards[0]['cpa_m'] == pytest.approx(50.0 - 1.0 - 3.0)  # the leader's hull is 1 m
    assert cards[1]['cpa_m'] == pytest.approx(60.0 - 1.0 - 4.0) and cards[1]['tcpa_s'] == 10.0
    # Dead ahead (north), within 60 m from t = 10 s.
    assert cards[1]['detected_s'] == 10.0 and cards[1]['relative_bearing_deg'] == 0.0


def test_route_costs_against_the_straight_run():
    p = np.stack([np.zeros(11), np.linspace(0.0, 100.0, 11)], axis=1)[:, None, :]
    route = np.array([[0.0, 0.0], [0.0, 60.0], [0.0, 100.0]])
    costs = colregs.route_costs({'positions': p}, 0, route, 5.0, 25.0)
    assert costs == {'time_lost_s': pytest.approx(5.0), 'distance_lost_m': pytest.approx(0.0)}
    costs = colregs.route_costs({'positions': p}, 0, route, 5.0, 25.0, acceptance_m=10.0)
    assert costs == {'time_lost_s': pytest.approx(7.0), 'distance_lost_m': pytest.approx(10.0)}


def test_the_route_course_and_the_bearing_hold_away_from_the_origin():
    # The constructed give-way moved 1 km east and 2 km north, its route too: every figure
    # is the same (the course is route[1] - route[0], the bearing from the leader's place).
    base = _arrays(-40.0, 15.0)
    moved = {k: v.copy() for k, v in base.items()}
    moved['positions'] = base['positions'] + np.array([1000.0, 2000.0])
    moved['obstacles'] = base['obstacles'] + np.array([1000.0, 2000.0])
    route = ROUTE + np.array([1000.0, 2000.0])
    a = colregs.scorecard(base, [2.7], [25.0], ['crossing-give-way'], 0, ROUTE, 500.0, 6.0,
                          5.0)[0]
    b = colregs.scorecard(moved, [2.7], [25.0], ['crossing-give-way'], 0, route, 500.0, 6.0,
                          5.0)[0]
    for key in ('cpa_m', 'tcpa_s', 'detected_s', 'onset_s', 'alteration_deg',
                'relative_bearing_deg', 'onset_range_m', 'onset_tcpa_s', 'returned_s',
                'max_swing_deg'):
        assert b[key] == pytest.approx(a[key], abs=1e-6), key
    assert a['onset_s'] == 15.0 and a['onset_before_cpa_s'] == a['tcpa_s'] - 15.0
    assert a['relative_bearing_deg'] < 0  # the target came from starboard
    assert a['passed_astern'] is b['passed_astern'] is True


def test_the_leader_must_first_reach_cruise_speed_before_its_course_is_judged():
    # From rest: below 90 % of cruise until t = 3 s, heading off course meanwhile (swinging
    # onto the route); it counts only from the moment it is up to speed.
    t = np.arange(0.0, 11.0)
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0))
    arrays['speeds'] = np.where(t < 3.0, 1.0, 5.0)[:, None]
    arrays['yaws'] = np.where(t < 3.0, math.pi / 2 + 0.5, math.pi / 2)[:, None]
    card = colregs.scorecard(arrays, [2.0], [3.0], ['crossing-stand-on'], 0, ROUTE, 60.0, 6.0,
                             5.0)[0]
    assert card['stood_on'] is True
    arrays['yaws'] = np.where(t < 4.0, math.pi / 2 + 0.5, math.pi / 2)[:, None]  # still off
    card = colregs.scorecard(arrays, [2.0], [3.0], ['crossing-stand-on'], 0, ROUTE, 60.0, 6.0,
                             5.0)[0]
    assert card['stood_on'] is False


def _crossing(t_end=11.0, fov_m=60.0, kind='crossing-stand-on', yaws=None, speeds=None,
              ox=None, oy=None, hulls=(2.0, 3.0)):
    """
    Return the scorecard of a still leader facing north.

    By default a target from starboard at 50 m, CPA at 10 s, seen within 60 m from 7 s.
    ``yaws``/``speeds``: {t: value} set on the leader.
    """
    t = np.arange(0.0, t_end)
    arrays = _still_leader(t, 100.0 - 10.0 * t if ox is None else ox(t),
                           np.full_like(t, 50.0) if oy is None else oy(t))
    for k, v in (yaws or {}).items():
        arrays['yaws'][int(k), 0] = v
    for k, v in (speeds or {}).items():
        arrays['speeds'][int(k), 0] = v
    return colregs.scorecard(arrays, [hulls[0]], [hulls[1]], [kind], 0, ROUTE, fov_m, 6.0,
                             5.0)[0]


def test_the_default_safety_margin_is_10_m_inclusive():
    assert _crossing(hulls=(2.0, 38.0))['clear'] is True  # 50 - 40 = 10 m between hulls
    assert _crossing(hulls=(2.0, 38.01))['clear'] is False


def test_up_to_speed_and_kept_speed_are_judged_at_exactly_90_percent():
    off = math.pi / 2 + 0.5
    # Up to speed at exactly 0.9 of cruise (t = 3 s), off course there: not stood on.
    card = _crossing(speeds={0: 1.0, 1: 1.0, 2: 1.0, 3: 4.5}, yaws=dict.fromkeys(range(4), off))
    assert card['stood_on'] is False
    # Exactly 0.9 of cruise later on is speed kept.
    assert _crossing(speeds={5: 4.5})['stood_on'] is True
    # Never up to speed: judged from the start, and slower throughout.
    assert _crossing(speeds=dict.fromkeys(range(11), 1.0))['stood_on'] is False
    # ... also when it saw the target at its second sample (105 m range: from t = 1 s).
    card = _crossing(fov_m=105.0, speeds=dict.fromkeys(range(11), 1.0))
    assert card['detected_s'] == 1.0 and card['stood_on'] is False


def test_the_windows_before_and_after_detection_and_at_the_cpa():
    off = math.pi / 2 - 0.5  # 28.6 deg to starboard
    # Never seen (40 m range): course kept up to the CPA at 10 s counts, what follows not.
    assert _crossing(t_end=15.0, fov_m=40.0, yaws={12: off})['stood_on'] is True
    # Never seen: the judged window is the CPA alone.
    card = _crossing(fov_m=40.0, kind='head-on', yaws={3: off})
    assert card['detected_s'] is None and card['onset_s'] is None
    # Seen at 7 s: a swing at 2 s is before the window, one at 11 s after the CPA.
    assert _crossing(kind='head-on', yaws={2: off})['onset_s'] is None
    assert _crossing(t_end=15.0, kind='head-on', yaws={11: off})['onset_s'] is None
    # At the CPA sample itself: inside.
    assert _crossing(kind='head-on', yaws={10: off})['onset_s'] == 10.0


def test_the_alteration_is_zero_without_onset_and_signed_by_the_first_side():
    small = _crossing(kind='head-on', yaws={8: math.pi / 2 + math.radians(3.0)})
    assert small['onset_s'] is None and small['alteration_deg'] == 0.0
    both = _crossing(kind='head-on', yaws={8: math.pi / 2 - math.radians(10.0),
                                           9: math.pi / 2 + math.radians(30.0)})
    assert both['alteration_deg'] == pytest.approx(-30.0)  # starboard first, 30 the largest


def test_a_speed_change_with_a_port_turn_under_and_over_readable():
    # 10 deg to port with speed at exactly half of cruise: a readable speed change.
    card = _crossing(t_end=41.0, kind='head-on', fov_m=500.0,
                     ox=lambda t: 400.0 - 10.0 * t,
                     speeds=dict.fromkeys(range(2, 41), 2.5),
                     yaws=dict.fromkeys(range(2, 41), math.pi / 2 + math.radians(10.0)))
    assert card['min_speed_ratio'] == 0.5 and card['early'] and card['gave_way'] is True
    # 40 deg to port while slowing to half: still to port.
    card = _crossing(t_end=41.0, kind='head-on', fov_m=500.0,
                     ox=lambda t: 400.0 - 10.0 * t,
                     speeds=dict.fromkeys(range(2, 41), 2.5),
                     yaws=dict.fromkeys(range(2, 41), math.pi / 2 + math.radians(40.0)))
    assert card['readable'] and card['early'] and card['gave_way'] is False


def test_early_is_five_t_r_before_the_cpa_inclusive():
    # CPA at 40 s, seen from the start: an onset at 10 s is exactly 30 s (5 t_r) before it.
    def card(onset):
        return _crossing(t_end=41.0, kind='crossing-give-way', fov_m=500.0,
                         ox=lambda t: 400.0 - 10.0 * t,
                         yaws=dict.fromkeys(range(onset, 41), math.pi / 2 - 0.5))
    assert card(10)['early'] is True and card(10)['onset_before_cpa_s'] == 30.0
    assert card(11)['early'] is False
    assert card(35)['early'] is False  # 5 s before: late


def test_stand_on_turning_to_port_is_judged_by_the_side_of_the_target():
    # Seen at 8 s (60 m): the side is taken there, the turn to port follows.
    port_turn = dict.fromkeys(range(9, 11), math.pi / 2 + math.radians(30.0))
    ahead = _crossing(ox=lambda t: np.zeros_like(t), oy=lambda t: 100.0 - 5.0 * t,
                      yaws=port_turn)
    assert ahead['relative_bearing_deg'] == 0.0 and ahead['stood_on'] is True
    half = _crossing(ox=lambda t: np.full_like(t, -0.5), oy=lambda t: 100.0 - 5.0 * t,
                     yaws=port_turn, fov_m=61.0)
    assert 0.0 < half['relative_bearing_deg'] < 1.0 and half['stood_on'] is False


def test_astern_of_a_crossing_target_and_the_onset_range_and_tcpa():
    # The constructed crossing from starboard: 40 deg to starboard at 15 s passes astern
    # (east of the westbound target when closest); holding on crosses ahead.
    good = _card(_arrays(-40.0, 15.0), 'crossing-give-way')
    assert good['passed_astern'] is True and good['gave_way'] is True
    # At the onset (15 s, sample 30): hull distance, and the TCPA of the velocity the leader
    # was acting on (the route's course, north, at its cruise speed of 5 m/s) against the
    # target's then (west at 5 m/s).
    a = _arrays(-40.0, 15.0)
    lead, target = a['positions'][30, 0], a['obstacles'][30, 0]
    assert good['onset_s'] == 15.0
    assert good['onset_range_m'] == pytest.approx(math.hypot(*(target - lead)) - 2.7 - 25.0)
    r = target - lead
    v = np.array([-5.0, 0.0]) - np.array([0.0, 5.0])
    assert good['onset_tcpa_s'] == pytest.approx(-(r @ v) / (v @ v))
    # A starboard turn of 40 deg for a target from port, which then passes astern of the
    # team: the leader crosses ahead of it, so no give-way credit.
    ahead = _card(_arrays(-40.0, 15.0, target_from='port'), 'crossing-give-way')
    assert ahead['passed_astern'] is False and ahead['gave_way'] is False
    # Overtaking and head-on do not ask for it.
    assert _card(_arrays(-40.0, 15.0, target_from='port'), 'head-on')['gave_way'] is True
    none = _card(_arrays(-40.0, 200.0), 'crossing-give-way')
    assert none['onset_range_m'] is None and none['onset_tcpa_s'] is None


def test_the_return_to_the_route_and_the_largest_swing():
    t = np.arange(0.0, 61.0)
    arrays = _still_leader(t, 200.0 - 10.0 * t, np.full_like(t, 50.0))  # CPA at 20 s
    yaw = np.full_like(t, math.pi / 2)
    yaw[10:30] = math.pi / 2 - math.radians(60.0)  # 60 deg to starboard, on course from 30 s
    arrays['yaws'] = yaw[:, None]
    arrays['positions'][22:36, 0, 0] = 30.0  # 30 m off the route from 22 to 35 s

    def card():
        return colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 500.0, 6.0,
                                 5.0)[0]
    assert card()['tcpa_s'] == 20.0 and card()['max_swing_deg'] == pytest.approx(60.0)
    assert card()['returned_s'] == 36.0  # on course and within 25 m of the route
    arrays['positions'][36:, 0, 0] = 25.0  # exactly 25 m counts as back
    assert card()['returned_s'] == 36.0
    arrays['positions'][36:, 0, 0] = 25.5
    assert card()['returned_s'] is None
    # The swing counts only from when the leader is up to speed.
    arrays['speeds'] = np.where(t < 12.0, 1.0, 5.0)[:, None]
    assert card()['max_swing_deg'] == pytest.approx(60.0)
    arrays['speeds'] = np.where(t < 31.0, 1.0, 5.0)[:, None]
    assert card()['max_swing_deg'] == 0.0


def test_abeam_at_the_cpa_is_not_astern_and_the_onset_tcpa_at_its_limits():
    # A still leader: the westbound target is closest exactly abeam, neither ahead nor astern.
    card = _crossing(kind='crossing-give-way', yaws={9: math.pi / 2 - 0.6})
    assert card['passed_astern'] is False
    # The target moving as the leader was to sail (north at the cruise 5 m/s) from the
    # onset on: no relative motion on the route, TCPA 0, whatever the leader's own heading.
    h = math.pi / 2 - 0.6
    still = _crossing(t_end=41.0, kind='head-on', fov_m=500.0,
                      ox=lambda t: np.full_like(t, 30.0), oy=lambda t: 5.0 * (t - 20.0),
                      yaws=dict.fromkeys(range(5, 41), h))
    assert still['onset_s'] == 5.0 and still['onset_tcpa_s'] == 0.0
    # 40 m ahead on the route, closing at 0.5 + 5 m/s (the leader stopped when it turned:
    # its own turn does not move the CPA it was acting on).
    slow = _crossing(t_end=200.0, kind='head-on', fov_m=500.0,
                     ox=lambda t: np.zeros_like(t), oy=lambda t: 100.0 - 0.5 * t,
                     yaws={120: math.pi / 2 - 0.6}, speeds={120: 0.0})
    assert slow['onset_s'] == 120.0 and slow['onset_tcpa_s'] == pytest.approx(40.0 / 5.5)


def test_velocities_of_short_tracks_and_the_swing_from_the_first_sample_up_to_speed():
    v = colregs._velocities(np.array([0.0, 2.0]), np.array([[0.0, 0.0], [2.0, 4.0]]))
    assert np.array_equal(v, [[1.0, 2.0], [1.0, 2.0]])
    assert np.array_equal(colregs._velocities(np.array([0.0]), np.array([[3.0, 4.0]])),
                          np.zeros((1, 2)))
    t = np.arange(0.0, 21.0)
    arrays = _still_leader(t, 100.0 - 10.0 * t, np.full_like(t, 50.0))
    arrays['speeds'] = np.where(t < 12.0, 1.0, 5.0)[:, None]
    arrays['yaws'][12, 0] = math.pi / 2 - math.radians(50.0)  # off at the first sample up
    card = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0)[0]
    assert card['max_swing_deg'] == pytest.approx(50.0)
    arrays['speeds'][:] = 1.0  # never up to speed: no swing judged
    card = colregs.scorecard(arrays, [2.0], [3.0], ['head-on'], 0, ROUTE, 60.0, 6.0, 5.0)[0]
    assert card['max_swing_deg'] == 0.0
