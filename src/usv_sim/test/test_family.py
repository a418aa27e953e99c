"""The erratic family: swerve-and-return and zig-zag kinematics, draws within the ranges."""

import math

import numpy as np
import pytest
from usv_msgs_py.domain import UsvState
from usv_sim.sim.obstacle import MovingObstacle, ObstacleConfig
from usv_sim.sim.scenario import Family, load_scenario, resolve_scenario, ScenarioError
from usv_sim.sim.world import family_config, obstacle_configs
import yaml

NEAR = [UsvState(0.0, 0.0, 0.0)]


def run(config, seconds):
    ob = MovingObstacle(config)
    states = []
    for _ in range(int(round(seconds / 0.1))):
        ob.step(NEAR, 0.1, 100_000_000)
        states.append(ob.state)
    return ob, states


def lateral(config, state):
    """Signed offset [m] of a state to port of the nominal lane (start -> goal)."""
    (x0, y0), (x1, y1) = config.start, config.goal
    course = math.atan2(y1 - y0, x1 - x0)
    return -math.sin(course) * (state.x - x0) + math.cos(course) * (state.y - y0)


def test_swerve_goes_out_and_comes_back_to_its_lane():
    c = ObstacleConfig(1, (0.0, 100.0), (0.0, 5000.0), 8.0, 1.4, 'swerve', 0.6, 6.0, 1e9)
    ob, states = run(c, 60.0)
    offsets = [lateral(c, s) for s in states]
    # Out to port by about v hold sin(turn) (the turns take 0.43 s each at 1.4 rad/s) ...
    assert max(offsets) == pytest.approx(8.0 * 6.0 * math.sin(0.6), rel=0.1)
    # ... and back into its lane (within a tenth of the excursion: the turn back across takes
    # twice as long as the turn out), on its nominal heading.
    assert abs(offsets[-1]) < 0.1 * max(offsets)
    assert states[-1].yaw == pytest.approx(ob.base_heading, abs=1e-9)
    assert ob.phase == 'done'
    assert all(abs(b.yaw - a.yaw) <= 1.4 * 0.1 + 1e-12 for a, b in zip(states, states[1:]))


def test_zigzag_alternates_about_its_lane_until_the_end():
    c = ObstacleConfig(1, (0.0, 100.0), (0.0, 5000.0), 8.0, 1.4, 'zigzag', -0.5, 5.0, 1e9)
    ob, states = run(c, 60.0)
    turned = [s.yaw - ob.base_heading for s in states]
    assert min(turned) == pytest.approx(-0.5, abs=1e-9)
    assert max(turned) == pytest.approx(0.5, abs=1e-9)
    offsets = np.array([lateral(c, s) for s in states])
    # Centred on the lane: the first leg is half as long as the others.
    assert abs(offsets.mean()) < 3.0 and offsets.max() > 5.0 and offsets.min() < -5.0
    sign_changes = np.count_nonzero(np.diff(np.sign(turned)) != 0)
    assert sign_changes >= 10 and ob.phase in ('zig', 'zag')


FAMILY = Family(('erratic', 'swerve', 'zigzag'), (110.0, 170.0), (0.5, 1.2), 'either',
                (4.0, 16.0), (-25.0, 25.0))


def test_family_draws_stay_in_their_ranges_and_shift_the_lane():
    base = ObstacleConfig(1, (0.0, 0.0), (0.0, 1000.0))
    rng = np.random.default_rng(3)
    seen, sides = set(), set()
    for _ in range(300):
        c = family_config(base, FAMILY, rng)
        seen.add(c.behavior)
        sides.add(math.copysign(1.0, c.turn_rad))
        assert 110.0 <= c.trigger_range_m <= 170.0 and 0.5 <= abs(c.turn_rad) <= 1.2
        assert 4.0 <= c.hold_s <= 16.0
        # Heading north, port is west: a positive offset moves the lane to negative x.
        offset = -c.start[0]
        assert -25.0 <= offset <= 25.0 and c.goal[0] == pytest.approx(c.start[0])
        assert (c.speed_mps, c.max_turn_rate_radps) == (base.speed_mps,
                                                        base.max_turn_rate_radps)
    assert seen == {'erratic', 'swerve', 'zigzag'} and sides == {-1.0, 1.0}
    port = Family(('swerve',), (100.0, 100.0), (0.7, 0.7), 'port', (5.0, 5.0))
    assert family_config(base, port, rng).turn_rad == 0.7


def test_family_trials_are_seeded_and_the_nominal_trial_keeps_the_scalar_keys():
    sc = load_scenario('s1_n3')
    assert sc.obstacles[0].family is not None
    nominal = obstacle_configs(sc, 0, 5, family=True)[0]
    assert nominal == sc.obstacles[0].config  # turn_rad, hold_s, trigger_range_m as written
    a, b = obstacle_configs(sc, 4, 5, family=True), obstacle_configs(sc, 4, 5, family=True)
    assert a == b and a != obstacle_configs(sc, 5, 5, family=True)
    # Family and lambda trials of one seed differ: the family is a separate set of trials.
    assert a[0] != obstacle_configs(sc, 4, 5)[0]


def write(tmp_path, change):
    with open(resolve_scenario('s1_n3'), encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    doc['map'] = load_scenario('s1_n3').map_yaml
    change(doc)
    path = tmp_path / 'sc.yaml'
    path.write_text(yaml.safe_dump(doc), encoding='utf-8')
    return str(path)


@pytest.mark.parametrize('change, key', [
    (lambda d: d['obstacles'][0]['family'].update(behaviors=['loop']), 'family.behaviors'),
    (lambda d: d['obstacles'][0]['family'].update(hold_s=[5.0, 1.0]), 'family.hold_s'),
    (lambda d: d['obstacles'][0]['family'].update(turn_direction='up'),
     'family.turn_direction'),
    (lambda d: d['obstacles'][0]['family'].pop('turn_rad'), 'family.turn_rad'),
    (lambda d: d.update(guard='yes'), 'guard'),
    (lambda d: d.update(guard_params={'radius_m': -1.0}), 'guard_params.radius_m'),
    (lambda d: d.update(guidance={'command_law': 'magic'}), 'guidance.command_law'),
])
def test_bad_family_and_guard_keys_are_refused_by_name(tmp_path, change, key):
    with pytest.raises(ScenarioError, match=key.replace('.', r'\.')):
        load_scenario(write(tmp_path, change))


def test_guard_keys_are_read(tmp_path):
    sc = load_scenario(write(tmp_path, lambda d: d.update(
        guard=True, guard_params={'radius_m': 40.0, 'speed_levels': 3},
        guidance={'command_law': 'velocity', 'prediction_model': 'ctr'})))
    assert sc.guard and sc.guard_params.radius_m == 40.0 and sc.guard_params.speed_levels == 3
    assert sc.guidance.command_law == 'velocity' and sc.guidance.prediction_model == 'ctr'
    assert not load_scenario('s1_n3').guard
