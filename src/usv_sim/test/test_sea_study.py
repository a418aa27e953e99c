"""usv-sea: how a paper scenario becomes a vessel's, the summary, and bad input."""

from dataclasses import replace
import math

import pytest
from usv_guidance.guard import SafetyGuard
from usv_msgs_py.domain import UsvLimits
from usv_sim.lab.experiments import sea, sea_conditions as conditions, sea_guard
from usv_sim.sim.scenario import load_scenario
from usv_sim.sim.vessels.catalog import spec_of
from usv_sim.sim.vessels.maneuvers import measured_t_r


def test_a_paper_scenario_sailed_by_a_hull_in_a_cross_current_with_noise():
    base = load_scenario('s1_n3')
    sc = conditions.sea_scenario(base, 'otter', 0.5, 'cross', True)
    v_max = conditions.CRUISE_SHARE * spec_of('otter').v_max_mps
    assert {u.vessel for u in sc.usvs} == {'otter'}
    limits = type(base.usvs[0].limits)(measured_t_r('otter'), v_max)
    assert {u.limits for u in sc.usvs} == {limits}
    assert sc.duration_s > base.duration_s  # the slower hull is given longer
    assert {u.hull_radius_m for u in sc.usvs} == {0.5 * spec_of('otter').length_m}
    # The current flows at 0.5 m/s toward the route's starboard side (bearing + 90 deg).
    bearing = math.radians(conditions.route_bearing_deg(base))
    starboard = (math.sin(bearing + math.pi / 2), math.cos(bearing + math.pi / 2))
    assert math.hypot(*sc.current_mps) == pytest.approx(0.5)
    assert sc.current_mps[0] * starboard[0] + sc.current_mps[1] * starboard[1] == \
        pytest.approx(0.5)
    assert sc.navigation == conditions.NOISE['navigation'] and sc.sensing.latency_s == 0.3
    assert sc.sensing.noise_std_m == 2.0 and sc.sensing.drop_probability == 0.05
    # The unicycle keeps the paper's limits and duration; no current, no noise: the paper's.
    ref = conditions.sea_scenario(base, 'unicycle', 0.0, 'cross', False)
    assert ref.usvs == base.usvs and ref.duration_s == base.duration_s
    assert ref.current_mps == (0.0, 0.0) and ref.navigation == base.navigation
    head = conditions.sea_scenario(base, 'unicycle', 1.0, 'head', False)
    assert head.current_mps[0] * math.sin(bearing) + head.current_mps[1] * math.cos(bearing) \
        == pytest.approx(-1.0)


def test_the_summary_of_a_condition():
    row = {'base': 's1_n3', 'vessel': 'otter', 'current_mps': 0.5, 'side': 'cross',
           'noise': True, 'method': 'eaw', 'guard': True, 'collided': False,
           'min_obstacle_distance_m': 30.0, 'min_inter_usv_distance_m': 40.0,
           'mean_cross_track_m': 10.0, 'max_heading_change_rad': 1.0,
           'total_heading_change_rad': 20.0, 'time_to_goal_s': 600.0, 'reached_goal': True}
    rows = [row, dict(row, collided=True, min_obstacle_distance_m=5.0, reached_goal=False,
                      time_to_goal_s=math.inf, max_heading_change_rad=2.0)]
    rows.append(dict(row, min_inter_usv_distance_m=1.5))  # the Otters' circles overlap
    (s,) = sea.summarize(rows)
    assert (s['runs'], s['collisions'], s['closest_m'], s['reached']) == (3, 1, 5.0, 2)
    assert s['team_gap_m'] == pytest.approx(-0.5) and s['team_contacts'] == 1
    assert s['effort_rad'] == pytest.approx(4.0 / 3.0) and s['time_to_goal_s'] == 600.0
    assert '1 collisions' in sea.line_of(s) and '| 2/3 (nan) |' in sea.markdown([s])
    assert 'hulls touching in 1' in sea.line_of(s)
    # The farthest any USV of any run ended from the goal (a follower lost behind land).
    rows = [dict(r, max_goal_distance_m=d) for r, d in zip(rows, (35.0, 812.0, 60.0))]
    (s,) = sea.summarize(rows)
    assert s['farthest_m'] == 812.0 and '| 2/3 (812) |' in sea.markdown([s])
    assert sea.line_of(s).endswith('goal 2/3 (farthest USV from it at the end 812 m)')
    # A row without it (an older rows.jsonl) does not count, first or last.
    older = {k: v for k, v in rows[0].items() if k != 'max_goal_distance_m'}
    for mixed in ([older, rows[1]], [rows[1], older]):
        assert sea.summarize(mixed)[0]['farthest_m'] == 812.0
    assert math.isnan(sea.summarize([older])[0]['farthest_m'])
    # Runs aground (a USV's centre over land) and the closest any hull came to land.
    rows = [dict(r, aground_s=a, min_land_clearance_m=c)
            for r, a, c in zip(rows, (0.0, 36.5, 0.0), (41.0, -10.6, 7.25))]
    (s,) = sea.summarize(rows)
    assert s['aground'] == 1 and s['land_m'] == -10.6
    assert 'touching in 1), aground in 1 (closest to land -10.6 m), XTE' in sea.line_of(s)
    assert '| -0.5, 1 | 1 (-10.6) |' in sea.markdown([s])
    # A grazing hull (clearance < 0, centre in water) is not aground; older rows lack both.
    (s,) = sea.summarize([dict(rows[2], min_land_clearance_m=-0.4), older])
    assert s['aground'] == 0 and s['land_m'] == -0.4
    (s,) = sea.summarize([older])
    assert s['aground'] == 0 and math.isnan(s['land_m'])
    assert all(len(line.split('|')) == 17 for line in sea.markdown([s]).splitlines())


@pytest.mark.parametrize('argv, what', [
    (['--vessels', 'titanic'], 'unknown vessel titanic'),
    (['--methods', 'mpc'], 'unknown method mpc'),
    (['--sides', 'port'], 'unknown side port'),
    (['--noise', 'maybe'], 'unknown --noise maybe'),
    (['--currents', '9'], '--currents'),
    (['--trials', '0'], '--trials'),
    (['--land-check', 'maybe'], 'unknown --land-check maybe'),
    (['--land-check', 'off,on'], '--land-check: off or on'),
    (['--scenarios', 'nowhere'], 'nowhere'),
    (['--team-radius', '-1'], '--team-radius'),
    (['--team-radius', 'nan'], '--team-radius'),
    (['--lookahead', '-0.1'], '--lookahead'),
    (['--lookahead', 'inf'], '--lookahead'),
    (['--drift-window', '-1'], '--drift-window'),
    (['--drift-window', 'nan'], '--drift-window'),
    (['--radar-range', '-5'], '--radar-range'),
    (['--radar-range', 'inf'], '--radar-range'),
    (['--tracker', 'ukf'], 'unknown tracker ukf'),
])
def test_bad_input_is_one_line_and_exit_2(argv, what, capsys, tmp_path):
    assert sea.main(argv + ['--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err
    assert what in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / 'out').exists()


def test_the_claims_per_vessel_from_the_nominal_and_held_out_runs():
    def row(method, trial, xte, swing, closest, **kw):
        return dict({'base': 's1_n3', 'vessel': 'otter', 'current_mps': 0.0, 'side': '',
                     'noise': False, 'guard': False, 'method': method, 'trial': trial,
                     'max_cross_track_m': xte, 'max_heading_change_rad': swing,
                     'min_obstacle_distance_m': closest, 'collided': closest < 10.0,
                     'reached_goal': True}, **kw)
    rows = [row('unweighted', 0, 80.0, 3.1, 40.0), row('aw', 0, 50.0, 3.0, 25.0),
            row('eaw', 0, 45.0, 2.0, 9.0), row('eaw', 1, 45.0, 2.0, 30.0),
            row('eaw', 2, 45.0, 2.0, 31.0, reached_goal=False),
            row('eaw', 1, 1.0, 0.1, 1.0, guard=True)]  # not the paper's setting: ignored
    got = {c['claim']: c for c in sea.claims(rows)}
    assert got['nominal: XTE EAW < AW < unweighted']['holds']
    assert got['nominal: EAW needs the least effort']['holds']
    assert not got['nominal: AW and EAW keep 10 m']['holds']  # EAW came to 9 m
    held = got['held-out trials: EAW never within 10 m, at the goal']
    assert not held['holds'] and held['measured'].startswith('0 of 2 within 10 m')
    assert '1 of 2 at the goal' in held['measured']
    assert 'held-out trials: AW never within 10 m, at the goal' not in got  # no AW trials
    assert '| **no** |' in sea.claims_markdown(sea.claims(rows))


def test_s1_and_s2_on_a_hull_are_one_scenario_run_once(capsys, tmp_path, monkeypatch):
    runs = []

    class Recording:
        def __init__(self, jobs, scheduler):
            pass

        def describe(self):
            return 'a recording executor'

        def run(self, payloads, specs):
            for i, spec in enumerate(specs):
                runs.append((payloads[spec.scenario].scenario.name, spec.trial))
                row = {'scenario': payloads[spec.scenario].scenario.name, 'trial': spec.trial,
                       'collided': False, 'min_obstacle_distance_m': 30.0,
                       'min_inter_usv_distance_m': 40.0, 'mean_cross_track_m': 10.0,
                       'max_heading_change_rad': 1.0, 'total_heading_change_rad': 5.0,
                       'time_to_goal_s': 600.0, 'reached_goal': True}
                yield i, row, None

        def close(self):
            pass
    monkeypatch.setattr(sea, 'make_executor', Recording)
    assert sea.main(['--vessels', 'otter,unicycle', '--scenarios', 's1_n3,s2_n3',
                     '--trials', '2', '--out', str(tmp_path)]) == 0
    # The Otter's S2 is its S1 (t_r and v_max are the hull's): run once, reported under both;
    # the unicycle's S1 and S2 differ (t_r 6 and 10 s).
    assert sorted(runs) == sorted([('s1_n3-otter-0.5cross-noise', 1),
                                   ('s1_n3-otter-0.5cross-noise', 2),
                                   ('s1_n3-unicycle-0.5cross-noise', 1),
                                   ('s1_n3-unicycle-0.5cross-noise', 2),
                                   ('s2_n3-unicycle-0.5cross-noise', 1),
                                   ('s2_n3-unicycle-0.5cross-noise', 2)])
    out, err = capsys.readouterr()
    assert 's2_n3-otter-0.5cross-noise is s1_n3-otter-0.5cross-noise' in err
    assert len(out.strip().splitlines()) == 4  # every condition has its line


def fits(base, sc, f):
    """Return True if ``sc``'s team starts on water with ``base``'s offsets scaled by f."""
    from dataclasses import replace
    from usv_sim.sim.runner import check_scenario
    from usv_sim.sim.scenario import ScenarioError
    usvs = tuple(replace(u, offset_m=(f * u.offset_m[0], f * u.offset_m[1])) for u in base.usvs)
    try:
        check_scenario(replace(sc, usvs=usvs))
    except ScenarioError:
        return False
    return True


def test_the_team_spacing_on_a_hull_is_at_least_its_turning_circle_plus_its_length():
    from usv_sim.sim.runner import check_scenario
    from usv_sim.sim.vessels.maneuvers import turning_circle
    ship, otter = 'cybership2_25m', 'otter'
    td = turning_circle(ship)['tactical_diameter_m']
    assert conditions.tactical_diameter_m(ship) == td and 60.0 < td < 80.0
    wide = td + spec_of(ship).length_m
    for name, d_ij in (('s1_n3', 50.0), ('s1_n6', 35.0)):
        base = load_scenario(name)
        assert base.guidance.d_ij_m == d_ij
        sc = conditions.sea_scenario(base, ship, 0.5, 'cross', True, 'turning')
        assert sc.guidance.d_ij_m == pytest.approx(wide)
        # The start's offsets scaled with it, as far as the water there allows (S1 with six
        # ships: usv_4 would start on land at the full width).
        k = (wide / d_ij) if name == 's1_n3' else 1.0 + (wide / d_ij - 1.0) * 0.1 * max(
            j for j in range(11) if fits(base, sc, 1.0 + (wide / d_ij - 1.0) * 0.1 * j))
        assert (k == wide / d_ij) == (name == 's1_n3') and k > 1.0
        for u, b in zip(sc.usvs, base.usvs):
            assert u.offset_m == pytest.approx((k * b.offset_m[0], k * b.offset_m[1]))
        check_scenario(sc)
        assert sc.name.endswith(f'-dij{wide:.0f}')
        # --spacing paper (the default): the scenario's; the Otter and the unicycle keep it
        # under turning too.
        paper = conditions.sea_scenario(base, ship, 0.5, 'cross', True)
        assert paper.guidance.d_ij_m == base.guidance.d_ij_m and paper.usvs[1].offset_m == \
            base.usvs[1].offset_m
        for vessel in (otter, 'unicycle'):
            same = conditions.sea_scenario(base, vessel, 0.5, 'cross', True, 'turning')
            assert same.guidance.d_ij_m == d_ij
            assert [u.offset_m for u in same.usvs] == [u.offset_m for u in base.usvs]
    assert conditions.team_spacing_m(50.0, otter, 'turning') == 50.0
    assert conditions.team_spacing_m(10.0, otter) == 10.0
    assert conditions.team_spacing_m(10.0, otter, 'turning') == pytest.approx(
        conditions.tactical_diameter_m(otter) + spec_of(otter).length_m)
    with pytest.raises(ValueError, match='unknown spacing wide'):
        conditions.team_spacing_m(50.0, ship, 'wide')


def test_hulls_spacing_keeps_d_ij_between_the_hull_circles_and_the_guard_counts_mates():
    ship = 'cybership2_25m'
    length = spec_of(ship).length_m
    for name, d_ij in (('s1_n3', 50.0), ('s1_n6', 35.0)):
        base = load_scenario(name)
        sc = conditions.sea_scenario(base, ship, 0.5, 'cross', True, 'hulls')
        assert sc.guidance.d_ij_m == pytest.approx(d_ij + length)
        assert conditions.team_spacing_m(d_ij, 'otter', 'hulls') == pytest.approx(
            d_ij + spec_of('otter').length_m)
        assert conditions.team_spacing_m(d_ij, 'unicycle', 'hulls') == d_ij
        # On a hull the guard keeps its half length (12.5 m) between the mates' hull
        # circles, which each guidance gets as its team clearance; the unicycle keeps the
        # paper's guard.
        assert sc.guard_params.team_radius_m == 0.5 * length > sea_guard.TEAM_RADIUS_M
        assert sc.team_clearance(1) == {u.usv_id: length for u in sc.usvs if u.usv_id != 1}
        ref = conditions.sea_scenario(base, 'unicycle', 0.5, 'cross', True)
        assert ref.guard_params == base.guard_params and ref.guard_params.team_radius_m == 0
        off = conditions.sea_scenario(base, ship, 0.5, 'cross', True, team_radius_m=0.0,
                                      radar_m=0.0)
        assert off.guard_params == replace(
            base.guard_params, hold_s=sea_guard.HOLD_TR * measured_t_r(ship),
            radius_m=sea_guard.guard_radius_m(ship, base.guard_params.radius_m),
            horizon_tr=150.0 / measured_t_r(ship),
            cpa_extension_tr=150.0 / (2.0 * measured_t_r(ship)))
        landed = conditions.sea_scenario(base, ship, 0.5, 'cross', True, team_radius_m=0.0,
                                         radar_m=0.0, land_check=True)
        assert landed.guard_params == replace(
            off.guard_params, land_horizon_s=sea_guard.LAND_HORIZON_TR * measured_t_r(ship),
            land_drift_window_s=sea_guard.LAND_DRIFT_WINDOW_S,
            land_margin_m=sea_guard.guard_land_margin_m(ship, base.guard_params.land_margin_m))
        assert sea_guard.guard_land_margin_m(ship, 10.0) == 10.0 + 0.5 * length
        assert sea_guard.guard_land_margin_m('otter', 10.0) == 11.0
        assert sea_guard.guard_land_margin_m('unicycle', 10.0) == 10.0
        assert sea_guard.LAND_DRIFT_WINDOW_S == 10.0
        on = conditions.sea_scenario(base, 'unicycle', 0.5, 'cross', True, team_radius_m=2.5)
        assert on.guard_params.team_radius_m == 2.5


def test_on_a_hull_the_followers_spacing_looks_ahead():
    base = load_scenario('s1_n3')
    assert base.guidance.spacing_lookahead_tr == 0.0  # the paper's Eq. (5)
    # The Otter's 2 t_r (115 s) is within GUARD_HORIZON_S; the ship's is cut to 150 s.
    t_r = measured_t_r('cybership2_25m')
    horizons = {'otter': {}, 'cybership2_25m': {'horizon_tr': 150.0 / t_r,
                                                'cpa_extension_tr': 75.0 / t_r}}
    for ship in ('otter', 'cybership2_25m'):
        sc = conditions.sea_scenario(base, ship, 0.5, 'cross', False)
        assert sc.guidance.spacing_lookahead_tr == conditions.SPACING_LOOKAHEAD_TR > 0.0
        assert sc.guidance == replace(base.guidance, spacing_lookahead_tr=0.1,
                                      drift_window_s=conditions.DRIFT_WINDOW_S)
        # The guard's team forecast over the same t_r / 10 (a hull's; off: the paper's guard).
        assert sc.guard_params == replace(base.guard_params,
                                          team_radius_m=max(5.0, 0.5 * spec_of(ship).length_m),
                                          team_horizon_tr=sea_guard.TEAM_HORIZON_TR,
                                          lookout_m=conditions.radar_range_m(ship),
                                          hold_s=0.1 * measured_t_r(ship),
                                          radius_m=sea_guard.guard_radius_m(ship, 30.0),
                                          **horizons[ship])
        # The land check over a quarter turn, asked for (--land-check on).
        land = conditions.sea_scenario(base, ship, 0.5, 'cross', False, land_check=True)
        assert land.guard_params == replace(
            sc.guard_params, land_horizon_s=math.pi / 20.0 * measured_t_r(ship),
            land_drift_window_s=10.0, land_margin_m=10.0 + 0.5 * spec_of(ship).length_m)
        assert land.name == sc.name + '-land' and land.guidance == sc.guidance
        assert sea_guard.HOLD_TR == 0.1
        assert sea_guard.TEAM_HORIZON_TR == 0.1
        off = conditions.sea_scenario(base, ship, 0.5, 'cross', False, spacing_lookahead_tr=0,
                                      drift_window_s=0)
        assert off.guidance == base.guidance
    assert conditions.sea_scenario(base, 'unicycle', 0.0, 'cross', False).guidance == \
        base.guidance
    # The unicycle's guard keeps the land check it had (land over the whole horizon, for the
    # replacing maneuvers only), in a current too.
    for c in (0.0, 0.5):
        uni = conditions.sea_scenario(base, 'unicycle', c, 'cross', True,
                                      land_check=True).guard_params
        assert (uni.land_horizon_s, uni.land_drift_window_s, uni.land_margin_m) == \
            (0.0, 0.0, base.guard_params.land_margin_m)
    on = conditions.sea_scenario(base, 'unicycle', 0.5, 'cross', False,
                                 spacing_lookahead_tr=0.3)
    assert on.guidance.spacing_lookahead_tr == 0.3


def test_on_a_hull_or_in_a_current_the_guidance_estimates_its_drift():
    base = load_scenario('s1_n3')
    assert base.guidance.drift_window_s == 0.0  # the paper's still water
    assert conditions.DRIFT_WINDOW_S == 60.0
    for vessel, current, window in (('unicycle', 0.0, 0.0), ('unicycle', 0.5, 60.0),
                                    ('unicycle', 1.0, 60.0), ('otter', 0.0, 60.0),
                                    ('cybership2_25m', 0.5, 60.0)):
        sc = conditions.sea_scenario(base, vessel, current, 'head', False)
        assert sc.guidance.drift_window_s == window, (vessel, current)
    # The unicycle in still water keeps the scenario's guidance to the bit (RESULTS.md's).
    assert conditions.sea_scenario(base, 'unicycle', 0.0, 'cross', False).guidance == \
        base.guidance
    # The unicycle's guard keeps the land check it had (land over the whole horizon, for the
    # replacing maneuvers only), in a current too.
    for c in (0.0, 0.5):
        uni = conditions.sea_scenario(base, 'unicycle', c, 'cross', True,
                                      land_check=True).guard_params
        assert (uni.land_horizon_s, uni.land_drift_window_s, uni.land_margin_m) == \
            (0.0, 0.0, base.guard_params.land_margin_m)
    for vessel in ('unicycle', 'otter'):
        sc = conditions.sea_scenario(base, vessel, 0.5, 'cross', True, drift_window_s=20.0)
        assert sc.guidance.drift_window_s == 20.0
        off = conditions.sea_scenario(base, vessel, 0.5, 'cross', True, drift_window_s=0.0)
        assert off.guidance.drift_window_s == 0.0


def test_a_ship_sized_hull_detects_with_a_ship_s_radar_and_its_guard_looks_out_as_far():
    base = load_scenario('s1_n3')
    assert conditions.RADAR_RANGE_M == 1852.0 and conditions.SHIP_LENGTH_M == 20.0
    assert spec_of('cybership2_25m').length_m >= 20.0 > spec_of('otter').length_m
    ship = conditions.sea_scenario(base, 'cybership2_25m', 0.5, 'cross', True)
    assert ship.sensing.radar_range_m == ship.guard_params.lookout_m == 1852.0
    assert ship.guidance.fov_radius_m == base.guidance.fov_radius_m  # the field keeps d
    assert ship.sensing == replace(conditions.sea_scenario(base, 'cybership2_25m', 0.5,
                                                           'cross', True, radar_m=0).sensing,
                                   radar_range_m=1852.0)
    for vessel in ('otter', 'unicycle'):
        sc = conditions.sea_scenario(base, vessel, 0.5, 'cross', True)
        assert sc.sensing.radar_range_m == 0.0 and sc.guard_params.lookout_m == 0.0
    wide = conditions.sea_scenario(base, 'otter', 0.0, 'cross', False, radar_m=500.0)
    assert wide.sensing.radar_range_m == wide.guard_params.lookout_m == 500.0
    off = conditions.sea_scenario(base, 'cybership2_25m', 0.0, 'cross', False, radar_m=0.0)
    assert off.sensing == base.sensing and off.guard_params.lookout_m == 0.0


def test_noisy_detections_are_tracked_by_the_imm_and_exact_ones_by_the_paper_s_cubic():
    base = load_scenario('s1_n3')
    assert base.guidance.prediction_model == 'cubic' and conditions.NOISY_TRACKER == 'imm'
    for vessel in ('unicycle', 'otter', 'cybership2_25m'):
        noisy = conditions.sea_scenario(base, vessel, 0.5, 'cross', True)
        assert noisy.guidance.prediction_model == 'imm'
        assert noisy.guidance.track_meas_std_m == conditions.NOISE['noise_std_m'] == 2.0
        exact = conditions.sea_scenario(base, vessel, 0.5, 'cross', False)
        assert exact.guidance.prediction_model == 'cubic'
        assert exact.guidance.track_meas_std_m == base.guidance.track_meas_std_m
    kf = conditions.sea_scenario(base, 'otter', 0.0, 'cross', True, tracker='kf')
    assert kf.guidance.prediction_model == 'kf' and kf.guidance.track_meas_std_m == 2.0
    cubic = conditions.sea_scenario(base, 'otter', 0.0, 'cross', True, tracker='cubic')
    assert cubic.guidance.prediction_model == 'cubic'
    assert cubic.guidance.track_meas_std_m == base.guidance.track_meas_std_m
    # Exact detections and a tracker asked for: the scenario's detection noise stays.
    asked = conditions.sea_scenario(base, 'otter', 0.0, 'cross', False, tracker='imm')
    assert asked.guidance.prediction_model == 'imm'
    assert asked.guidance.track_meas_std_m == base.guidance.track_meas_std_m


def test_equilibrium_spacing_keeps_one_hull_length_between_the_nearest_at_rest():
    import numpy as np
    from usv_guidance.metrics import nearest_distances
    from usv_guidance.potentials import team_equilibrium

    def nearest_pair_m(p):
        return float(nearest_distances(p, np.empty((0, 2)))[1].min())
    ship = 'cybership2_25m'
    length = spec_of(ship).length_m
    # Three vessels settle at d_ij: the paper's 50 m already leaves 25 m of water.
    for vessel in (ship, 'otter', 'unicycle'):
        assert conditions.team_spacing_m(50.0, vessel, 'equilibrium', 3) == 50.0
    assert conditions.team_spacing_m(35.0, 'otter', 'equilibrium', 6) == 35.0
    # Six 25 m ships at 35 m would touch at rest; the rule widens d_ij just enough.
    d = conditions.team_spacing_m(35.0, ship, 'equilibrium', 6)
    assert 75.0 < d < 85.0
    assert nearest_pair_m(team_equilibrium(6, d, 2.0, 0.002)) >= 2.0 * length
    assert nearest_pair_m(team_equilibrium(6, d - 0.02, 2.0, 0.002)) < 2.0 * length
    sc = conditions.sea_scenario(load_scenario('s1_n6'), ship, 0.5, 'cross', True,
                                 'equilibrium')
    assert sc.guidance.d_ij_m == d and sc.name.endswith(f'-dij{d:.0f}')
    three = conditions.sea_scenario(load_scenario('s1_n3'), ship, 0.5, 'cross', True,
                                    'equilibrium')
    assert three == conditions.sea_scenario(load_scenario('s1_n3'), ship, 0.5, 'cross', True)


def test_a_hull_s_run_lasts_for_its_path_over_ground_in_the_current():
    square = [(0.0, 0.0), (300.0, 0.0), (300.0, 400.0)]  # 300 m east, then 400 m north
    assert conditions.sail_time_s(square, 2.0, (0.0, 0.0)) == pytest.approx(350.0)
    # 0.5 m/s toward the east: with it along the first leg, across the second (crabbing at
    # sqrt(v^2 - c^2)): 120 + 207 s over ground, and never less than in still water.
    crab = 400.0 / math.sqrt(2.0 ** 2 - 0.5 ** 2)
    assert 300.0 / 2.5 + crab < 350.0
    assert conditions.sail_time_s(square, 2.0, (0.5, 0.0)) == pytest.approx(350.0)
    # Toward the west: against the first leg (v - c), across the second.
    west = conditions.sail_time_s(square, 2.0, (-0.5, 0.0))
    assert west == pytest.approx(300.0 / 1.5 + crab)
    # At an angle, the speed along the line is what a crabbing vessel makes over ground.
    c = (0.3, -0.4)
    u = conditions.over_ground_speed_mps(1.0, c, (0.0, 1.0))
    assert math.hypot(0.0 - c[0], u - c[1]) == pytest.approx(1.0)  # through the water: v
    assert conditions.over_ground_speed_mps(1.0, (0.0, -1.0), (0.0, 1.0)) == 0.0
    assert conditions.over_ground_speed_mps(1.0, (1.5, 0.0), (0.0, 1.0)) == 0.0
    # Across exactly v: heading straight into it, the vessel makes the current's share along.
    assert conditions.over_ground_speed_mps(1.0, (1.0, 0.5), (0.0, 1.0)) == pytest.approx(0.5)
    # A repeated point adds nothing and does not end the path; a 1 m leg counts.
    assert conditions.sail_time_s([(0.0, 0.0), (0.0, 0.0)] + square[1:], 2.0, (0.0, 0.0)) == \
        pytest.approx(350.0)
    assert conditions.sail_time_s([(0.0, 0.0), (1.0, 0.0)], 2.0, (0.0, 0.0)) == 0.5
    # Under 1 m/s over ground is still a speed (0.6 m/s: 5/3 of the still-water time).
    assert conditions.sail_time_s(square, 1.0, (-0.4, 0.0)) == pytest.approx(
        300.0 / 0.6 + 400.0 / math.sqrt(1.0 - 0.16))
    # A current that leaves the vessel no way, or little, stretches the run at most twofold.
    assert conditions.sail_time_s(square, 0.4, (-0.5, 0.0)) == pytest.approx(
        conditions.MAX_STRETCH * 700.0 / 0.4)
    assert conditions.sail_time_s(square, 2.0, (-1.5, 0.0)) == pytest.approx(
        conditions.MAX_STRETCH * 350.0)
    # usv-sea: the 25 m ship stemming 1 m/s from ahead gets the time it needs over ground.
    base = load_scenario('s1_n3')
    still = conditions.sea_scenario(base, 'cybership2_25m', 0.0, 'head', False)
    head = conditions.sea_scenario(base, 'cybership2_25m', 1.0, 'head', False)
    v = head.usvs[0].limits.v_max_mps
    assert head.duration_s / still.duration_s == pytest.approx(v / (v - 1.0), rel=0.02)
    follow = conditions.sea_scenario(base, 'cybership2_25m', 1.0, 'follow', False)
    assert follow.duration_s == pytest.approx(still.duration_s)


def test_a_ship_s_guard_keeps_the_open_water_ship_domain_abeam():
    base = load_scenario('s1_n3')
    assert base.guard_params.radius_m == 30.0
    # 3.2 ship lengths from the centre (Fujii and Tanaka's domain abeam), as a gap between
    # hull circles: 3.2 x 25 - 12.5 = 67.5 m on the 25 m ship.
    ship = conditions.sea_scenario(base, 'cybership2_25m', 0.5, 'cross', True)
    assert sea_guard.DOMAIN_ABEAM_L == 3.2
    assert ship.guard_params.radius_m == pytest.approx(3.2 * 25.0 - 12.5)
    # The Otter's domain (5.4 m) is under the paper's 30 m: its guard is the paper's; so is
    # the unicycle's.
    for small in ('otter', 'unicycle'):
        sc = conditions.sea_scenario(base, small, 0.5, 'cross', True)
        assert sc.guard_params.radius_m == 30.0
    assert sea_guard.guard_radius_m('cybership2_25m', 100.0) == 100.0  # never smaller


def test_a_hull_s_guard_looks_ahead_at_most_guard_horizon_s():
    assert sea_guard.GUARD_HORIZON_S == 150.0
    # Within the cap: the paper's 2 t_r and 1 t_r, exactly (the unicycle's 6 s, the Otter's).
    for t_r in (6.0, 57.3, 75.0):
        assert sea_guard.guard_horizon_tr(t_r, 2.0, 1.0) == (2.0, 1.0)
    # Past it: the horizon is 150 s and the extension keeps its share (half of it here).
    h, ext = sea_guard.guard_horizon_tr(274.0, 2.0, 1.0)
    assert h * 274.0 == pytest.approx(150.0) and ext * 274.0 == pytest.approx(75.0)
    h, ext = sea_guard.guard_horizon_tr(100.0, 3.0, 0.5)
    assert h * 100.0 == pytest.approx(150.0) and ext * 100.0 == pytest.approx(25.0)
    h, ext = sea_guard.guard_horizon_tr(300.0, 2.0, 0.0)
    assert h * 300.0 == pytest.approx(150.0) and ext == 0.0
    # At the boundary (exactly 150 s): unchanged (rescaled by 1 it would be the same).
    assert sea_guard.guard_horizon_tr(75.0, 2.0, 1.0) == (2.0, 1.0)
    assert sea_guard.guard_horizon_tr(75.0 + 1e-9, 2.0, 1.0)[0] < 2.0
    base = load_scenario('s1_n3')
    ship = conditions.sea_scenario(base, 'cybership2_25m', 0.5, 'cross', True).guard_params
    t_r = measured_t_r('cybership2_25m')
    assert ship.horizon_tr * t_r == pytest.approx(150.0)
    assert ship.cpa_extension_tr * t_r == pytest.approx(75.0)
    # The guard's own rollout then spans 150 s in steps of step_s.
    guard = SafetyGuard(ship, UsvLimits(t_r, 2.3), 1.0)
    assert guard.times[-1] == pytest.approx(150.0)
    for small in ('otter', 'unicycle'):
        sc = conditions.sea_scenario(base, small, 0.5, 'cross', True).guard_params
        assert (sc.horizon_tr, sc.cpa_extension_tr) == (base.guard_params.horizon_tr,
                                                        base.guard_params.cpa_extension_tr)


def test_a_hull_s_guard_keeps_at_least_its_own_half_length_from_team_mates():
    assert sea_guard.TEAM_RADIUS_M == 5.0
    assert sea_guard.team_radius_on_m('unicycle') == 0.0
    assert sea_guard.hull_radius_m('unicycle') == 0.0  # a point
    assert sea_guard.hull_radius_m('cybership2_25m') == 12.5
    assert sea_guard.team_radius_on_m('otter') == 5.0  # its 1 m half length is less
    assert sea_guard.team_radius_on_m('cybership2_25m') == 12.5
    assert sea_guard.team_radius_on_m('cybership2') == 5.0  # the 1.255 m model
    base = load_scenario('s1_n3')
    for vessel, radius in (('otter', 5.0), ('cybership2_25m', 12.5), ('unicycle', 0.0)):
        sc = conditions.sea_scenario(base, vessel, 0.5, 'cross', True)
        assert sc.guard_params.team_radius_m == radius
    # An explicit radius wins on a hull (--team-radius).
    sc = conditions.sea_scenario(base, 'cybership2_25m', 0.5, 'cross', True,
                                 team_radius_m=5.0)
    assert sc.guard_params.team_radius_m == 5.0
