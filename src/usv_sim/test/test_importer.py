"""The trafficgen importer's fields one by one: speeds, hulls, names, the course, the CPA."""

import copy
import json
import math
import os
from types import SimpleNamespace

import pytest

pytest.importorskip('trafficgen')
pytest.importorskip('pyproj')

from usv_sim.lab.encounters import importer  # noqa: E402
from usv_sim.lab.encounters.importer import cpa, EncounterError, load_situation  # noqa: E402

ROOT = os.environ.get('USV_ROOT') or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))))
ONE = os.path.join(ROOT, 'data', 'encounters', 'dnv_baseline', 'situations',
                   'traffic_situation_01.json')


@pytest.fixture
def doc():
    with open(ONE, encoding='utf-8') as f:
        return json.load(f)


def load(tmp_path, doc, name='s.json', warn=None):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return str(path), load_situation(str(path), warn=warn or (lambda m: None))


def refused(tmp_path, doc, field, what):
    path = tmp_path / 'bad.json'
    path.write_text(json.dumps(doc))
    with pytest.raises(EncounterError) as exc:
        load_situation(str(path))
    assert str(exc.value) == f"{path}: field '{field}': {what}"


def test_a_target_needs_two_waypoints(tmp_path, doc):
    doc['targetShips'][0]['waypoints'] = doc['targetShips'][0]['waypoints'][:1]
    refused(tmp_path, doc, 'targetShips[0].waypoints', 'needs at least two waypoints')


def test_the_speed_is_the_first_legs_else_the_initial_one_and_must_be_positive(tmp_path, doc):
    t = doc['targetShips'][0]
    t['waypoints'][1]['leg']['sog'] = 3.0  # the second leg's speed is not the first's
    _, s = load(tmp_path, doc)
    assert s.targets[0].speed_mps == pytest.approx(12.1 * 1852.0 / 3600.0)
    del t['waypoints'][0]['leg']
    t['initial']['sog'] = 7.0
    _, s = load(tmp_path, doc)
    assert s.targets[0].speed_mps == pytest.approx(7.0 * 1852.0 / 3600.0)
    t['waypoints'][0]['leg'] = {}  # a leg without a speed: the initial one too
    _, s = load(tmp_path, doc)
    assert s.targets[0].speed_mps == pytest.approx(7.0 * 1852.0 / 3600.0)
    t['initial']['sog'] = 0.5  # slow, but positive
    _, s = load(tmp_path, doc)
    assert s.targets[0].speed_mps == pytest.approx(0.5 * 1852.0 / 3600.0)
    t['initial']['sog'] = 0.0  # (a negative one the schema refuses)
    refused(tmp_path, doc, 'targetShips[0].waypoints[0].leg.sog', 'no positive speed (0.0)')
    del t['initial']['sog']
    refused(tmp_path, doc, 'targetShips[0].waypoints[0].leg.sog', 'no positive speed (None)')
    del t['initial']
    refused(tmp_path, doc, 'targetShips[0].waypoints[0].leg.sog', 'no positive speed (None)')


def test_hull_dimensions_from_length_and_width_else_from_a_b_c_d(tmp_path, doc):
    dims = doc['targetShips'][0]['static']['dimensions']
    dims.update(a=20.0, b=40.0, c=3.0, d=9.0)
    del dims['length'], dims['width']
    _, s = load(tmp_path, doc)
    assert (s.targets[0].length_m, s.targets[0].width_m) == (60.0, 12.0)  # a + b, c + d
    dims.update(length=70.0, width=14.0, a=None, b=None, c=None, d=None)
    _, s = load(tmp_path, doc)
    assert (s.targets[0].length_m, s.targets[0].width_m) == (70.0, 14.0)
    del dims['a'], dims['b'], dims['c'], dims['d'], dims['length'], dims['width']
    warnings = []
    dims.update(width=12.0)  # no length at all
    _, s = load(tmp_path, doc, warn=warnings.append)
    assert (s.targets[0].length_m, s.targets[0].width_m) == importer.DEFAULT_HULL_M
    assert len(warnings) == 1
    dims.update(length=80.0)  # a length, but no width: the default both
    del dims['width']
    warnings.clear()
    _, s = load(tmp_path, doc, warn=warnings.append)
    assert (s.targets[0].length_m, s.targets[0].width_m) == importer.DEFAULT_HULL_M
    assert len(warnings) == 1


def test_names_ids_title_and_start_time(tmp_path, doc):
    _, s = load(tmp_path, doc)
    assert (s.own.ship_id, s.own.name) == (1, 'BASTO VI')
    assert (s.targets[0].ship_id, s.targets[0].name) == (2, 'target_ship_1')
    assert s.title == 'HO' and s.start_time is None
    two = copy.deepcopy(doc)
    two['targetShips'].append(copy.deepcopy(doc['targetShips'][0]))
    two['targetShips'][0]['static']['name'] = ''  # (left out, the schema names it itself)
    two['targetShips'][1]['static'].update(name='', id=7)
    del two['targetShips'][1]['static']['dimensions']
    del two['title']
    two['startTime'] = '2025-01-01T12:00:00Z'
    _, s = load(tmp_path, two, warn=lambda m: None)
    assert s.targets[0].ship_id == 2 and s.targets[0].name  # the schema's own name
    assert s.targets[1].ship_id == 7
    assert s.title == ''
    assert s.start_time == '2025-01-01T12:00:00+00:00'
    assert s.targets[1].length_m == importer.DEFAULT_HULL_M[0]


def test_the_heading_is_trafficgens_else_the_first_legs_geodesic_azimuth():
    def pos(lat, lon):
        return SimpleNamespace(position=SimpleNamespace(lat=lat, lon=lon))

    north = [pos(58.0, 10.0), pos(58.01, 10.0)]
    south_west = [pos(58.0, 10.0), pos(57.99, 9.98), pos(50.0, 50.0)]
    assert importer._course(SimpleNamespace(waypoints=north)) == pytest.approx(0.0, abs=1e-9)
    sw = importer._course(SimpleNamespace(waypoints=south_west))
    from pyproj import Geod
    az = Geod(ellps='WGS84').inv(10.0, 58.0, 9.98, 57.99)[0]
    assert az < 0.0 and sw == pytest.approx(az + 360.0)  # 180-270 deg, as a compass reads
    assert 180.0 < sw < 270.0
    east = importer._course(SimpleNamespace(waypoints=[pos(0.0, 10.0), pos(0.0, 10.01)]))
    assert east == pytest.approx(90.0)
    given = SimpleNamespace(initial=SimpleNamespace(heading=123.5), waypoints=north)
    assert importer._heading(given) == 123.5
    for initial in (None, SimpleNamespace(heading=None)):
        ship = SimpleNamespace(initial=initial, waypoints=south_west)
        assert importer._heading(ship) == sw


def test_a_situation_without_headings_classifies_from_the_legs(tmp_path, doc):
    del doc['ownShip']['initial']
    del doc['targetShips'][0]['initial']['heading']
    _, s = load(tmp_path, doc)
    assert s.encounter_types == ('head-on',)


def test_cpa_by_hand():
    # Relative position (100, 30) m, relative velocity (-5, 0) m/s: abeam after 20 s, 30 m.
    d, t = cpa((3.0, 7.0), (0.5, -1.0), (103.0, 37.0), (-4.5, -1.0))
    assert (d, t) == (pytest.approx(30.0), pytest.approx(20.0))
    # Relative velocity (-5, 2): t = 440 / 29 s.
    d, t = cpa((3.0, 7.0), (0.5, -1.0), (103.0, 37.0), (-4.5, 1.0))
    assert t == pytest.approx(440.0 / 29.0)
    assert d == pytest.approx(math.hypot(100.0 - 5.0 * t, 30.0 + 2.0 * t))
    # Opening: now is the closest. Same velocity: now too.
    assert cpa((0.0, 0.0), (0.0, 0.0), (10.0, 0.0), (1.0, 0.0)) == (10.0, 0.0)
    assert cpa((0.0, 0.0), (2.0, 3.0), (6.0, 8.0), (2.0, 3.0)) == (10.0, 0.0)
    # Very slow closing (2e-6 m/s, v.v = 4e-12 over the 1e-12 floor): still computed.
    d, t = cpa((0.0, 0.0), (0.0, 0.0), (1.0, 0.5), (-2e-6, 0.0))
    assert t == pytest.approx(5e5) and d == pytest.approx(0.5)


def test_a_ship_sails_its_track_at_its_speed_and_on_along_the_last_leg():
    from usv_sim.lab.encounters.importer import Ship
    ship = Ship(3, 'a', ((0.0, 0.0), (30.0, 40.0), (30.0, 100.0)), 5.0, 36.87, 10.0, 2.0)
    assert ship.position_at(-3.0) == (0.0, 0.0) and ship.position_at(0.0) == (0.0, 0.0)
    assert ship.position_at(4.0) == pytest.approx((12.0, 16.0))
    assert ship.position_at(10.0) == pytest.approx((30.0, 40.0))  # the turn, exactly
    assert ship.position_at(16.0) == pytest.approx((30.0, 70.0))
    assert ship.position_at(100.0) == pytest.approx((30.0, 490.0))  # on past the last point
    assert ship.route_time_s() == pytest.approx(22.0)
    assert ship.hull_radius_m == pytest.approx(0.5 * math.hypot(10.0, 2.0))
    assert Ship(3, 'a', ship.track, 0.0, 0.0, 1.0, 1.0).route_time_s() == math.inf
    # A leg of no length is passed over; a track of one point holds the ship there.
    assert Ship(1, 'b', ((0.0, 0.0), (0.0, 0.0), (10.0, 0.0)), 5.0, 90.0, 1.0, 1.0) \
        .position_at(1.0) == pytest.approx((5.0, 0.0))
    assert Ship(1, 'b', ((5.0, 1.0), (5.0, 1.0)), 5.0, 90.0, 1.0, 1.0).position_at(2.0) \
        == (5.0, 1.0)
    # Away from the origin and the axes.
    far = Ship(1, 'c', ((100.0, 200.0), (130.0, 240.0)), 5.0, 36.87, 1.0, 1.0)
    assert far.position_at(4.0) == pytest.approx((112.0, 216.0))
    east = Ship(1, 'd', far.track, 4.0, 90.0, 1.0, 1.0).velocity()
    assert east == pytest.approx((4.0, 0.0))
    assert Ship(1, 'd', far.track, 4.0, 210.0, 1.0, 1.0).velocity() == pytest.approx(
        (-2.0, -4.0 * math.cos(math.radians(30.0))))


def test_situation_files_of_a_folder_leave_routes_and_other_files_out(tmp_path):
    for name in ('b.json', 'a.json', 'a.path.json', 'notes.txt'):
        (tmp_path / name).write_text('{}')
    assert importer.situation_files(str(tmp_path)) == [str(tmp_path / 'a.json'),
                                                       str(tmp_path / 'b.json')]
    assert importer.situation_files(str(tmp_path / 'a.path.json')) == [
        str(tmp_path / 'a.path.json')]


def test_the_local_frame_is_azimuthal_equidistant_in_metres():
    from pyproj import Geod
    fwd, inv = importer.projector(58.76, 10.49)
    assert fwd.transform(10.49, 58.76) == pytest.approx((0.0, 0.0), abs=1e-6)
    lon, lat, _ = Geod(ellps='WGS84').fwd(10.49, 58.76, 30.0, 5000.0)
    x, y = fwd.transform(lon, lat)
    assert math.hypot(x, y) == pytest.approx(5000.0, abs=1e-3)  # distances from the origin
    assert math.degrees(math.atan2(x, y)) == pytest.approx(30.0, abs=1e-6)  # and azimuths
    assert inv.transform(x, y) == pytest.approx((lon, lat), abs=1e-9)


def test_bad_files_name_the_file_the_field_and_what_is_wrong(tmp_path, doc):
    refused(tmp_path, {'name': 's1_n3'}, 'ownShip', 'missing: not a trafficgen situation file')
    bad = copy.deepcopy(doc)
    bad['ownShip']['waypoints'] = bad['ownShip']['waypoints'][:1]
    refused(tmp_path, bad, 'ownShip.waypoints', 'the own ship needs at least two waypoints '
            "(its route is the team's path)")
    refused(tmp_path, dict(doc, targetShips=[]), 'targetShips',
            'no target ships: nothing to encounter')
    # The schema's first error, its location joined by dots.
    bad = copy.deepcopy(doc)
    bad['targetShips'][0]['initial']['sog'] = -1.0
    bad['targetShips'][0]['waypoints'][1]['position']['lat'] = 'north'
    path = tmp_path / 'schema.json'
    path.write_text(json.dumps(bad))
    with pytest.raises(EncounterError) as exc:
        load_situation(str(path))
    assert str(exc.value).startswith(f"{path}: field 'targetShips.0.initial.sog': Input should "
                                     'be greater than or equal to 0 (not a trafficgen '
                                     'maritime-schema ')
    assert str(exc.value).endswith(' situation)')
    # The own ship's own fields are named as such.
    bad = copy.deepcopy(doc)
    bad['ownShip']['waypoints'][0]['leg'] = {}
    del bad['ownShip']['initial']
    refused(tmp_path, bad, 'ownShip.waypoints[0].leg.sog', 'no positive speed (None)')


def test_warnings_go_to_stderr_by_default(tmp_path, doc, capsys):
    del doc['targetShips'][0]['static']['dimensions']
    path = tmp_path / 'nodims.json'
    path.write_text(json.dumps(doc))
    load_situation(str(path))
    err = capsys.readouterr().err
    assert err == (f"usv-encounters: warning: {path}: field 'targetShips[0].static.dimensions': "
                   'none given; using 50 m x 10 m\n')


def test_the_origin_is_the_own_ships_first_waypoint(tmp_path, doc):
    doc['ownShip']['waypoints'][1]['position'].update(lat=58.9, lon=10.6)
    _, s = load(tmp_path, doc)
    assert s.origin == (58.763449, 10.490654)
    assert s.own.track[0] == pytest.approx((0.0, 0.0), abs=1e-6)


def test_a_track_of_one_point_and_a_slow_ship():
    from usv_sim.lab.encounters.importer import Ship
    assert Ship(1, 'a', ((4.0, 2.0),), 5.0, 0.0, 1.0, 1.0).position_at(3.0) == (4.0, 2.0)
    slow = Ship(1, 'a', ((0.0, 0.0), (0.0, 10.0)), 0.5, 0.0, 1.0, 1.0)
    assert slow.route_time_s() == pytest.approx(20.0)
