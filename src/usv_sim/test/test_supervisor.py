"""The simulator node's decisions without ROS: start, resend, failsafe, pause, progress, status."""

from dataclasses import replace

import pytest
from usv_msgs_py import names
from usv_msgs_py.domain import Command, WaypointPath
from usv_sim.sim.lockstep import Lockstep
from usv_sim.sim.scenario import load_scenario
from usv_sim.sim.supervisor import (graph_ready, GUIDANCE_NODE, LINGER_S, may_leave,
                                    PAUSE_WARN_EVERY_S, PROGRESS_EVERY_TICKS, RECORDED_PER_USV,
                                    RECORDER_NODE, RECORDER_WAIT_S, Supervisor)
from usv_sim.sim.world import World

PATH = WaypointPath.from_points([(1961.0, 2490.0), (1664.0, 3859.0)])


def supervisor(lockstep=True, on_missing='failsafe', duration_s=600.0, startup_s=10.0,
               resend_s=0.5):
    sc = replace(load_scenario('s1_n3'), duration_s=duration_s)
    steps = Lockstep(sc.usv_ids, 1.0, startup_s, on_missing)
    return sc, Supervisor(World(sc, PATH), steps, lockstep, startup_s, resend_s, now=0.0)


def answer_all(sup, sc, now):
    """Every USV answers the current tick; return what the last offer gave."""
    out = None
    for i in sc.usv_ids:
        out = sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), now)
    return out


def tick(sup, now):
    obs = sup.world.observe()
    sup.published(obs, now)
    return obs


def at_tick_1(on_missing='failsafe'):
    """Return a running supervisor at tick 1 (out at 0.2 s); every USV answered tick 0."""
    sc, sup = supervisor(on_missing=on_missing)
    sup.start(0.0, lambda: True)
    tick(sup, now=0.0)
    sup.step(answer_all(sup, sc, 0.1))
    tick(sup, now=0.2)
    return sc, sup


class Graph:
    """A graph of named nodes' publishers and subscriptions, counted as sim_node counts."""

    def __init__(self):
        self.pubs, self.subs = {}, {}

    def publish(self, topic):
        self.pubs[topic] = self.pubs.get(topic, 0) + 1

    def subscribe(self, topic, node):
        self.subs[(topic, node)] = self.subs.get((topic, node), 0) + 1

    def ready(self, ids, recorder=False):
        return graph_ready(ids, lambda t: self.pubs.get(t, 0),
                           lambda t, n: self.subs.get((t, n), 0), recorder)


def test_the_graph_is_ready_only_with_every_guidance_node_and_the_asked_recorder():
    ids = [1, 2, 3]
    g = Graph()
    topic = lambda i, t: '/' + names.usv_topic(i, t)  # noqa: E731
    for i in ids:
        g.publish(topic(i, names.TOPIC_CMD_VEL))
        g.subscribe(topic(i, names.TOPIC_DETECTIONS), GUIDANCE_NODE)
        for j in ids[:-1]:
            g.subscribe(topic(i, names.TOPIC_ODOM), GUIDANCE_NODE)
    assert not g.ready(ids)  # each odometry is read by two guidance nodes of three
    # A live bridge reading every odometry does not stand in for the third guidance node.
    for i in ids:
        g.subscribe(topic(i, names.TOPIC_ODOM), 'bridge_node')
    assert not g.ready(ids)
    for i in ids:
        g.subscribe(topic(i, names.TOPIC_ODOM), GUIDANCE_NODE)
    assert g.ready(ids) and not g.ready(ids, recorder=True)
    for i in ids:
        for t in RECORDED_PER_USV:
            g.subscribe(topic(i, t), RECORDER_NODE)
    assert not g.ready(ids, recorder=True)  # nor /clock yet
    g.subscribe(names.TOPIC_CLOCK, RECORDER_NODE)
    assert g.ready(ids, recorder=True)
    g.pubs[topic(2, names.TOPIC_CMD_VEL)] = 0
    assert not g.ready(ids, recorder=True)


def test_the_run_starts_when_ready_or_after_the_startup_timeout_with_a_warning():
    _, sup = supervisor(startup_s=10.0)
    assert not sup.start(5.0, lambda: False) and sup.state == 'startup' and not sup.logs
    assert sup.start(10.5, lambda: False) and sup.state == 'running'
    assert [lvl for lvl, _ in sup.logs] == ['warning', 'info']
    assert 'graph incomplete' in sup.logs[0][1] and '3 USVs, lockstep True' in sup.logs[1][1]
    assert not sup.start(11.0, lambda: True)  # once only
    _, sup = supervisor()
    assert sup.start(0.1, lambda: True) and [lvl for lvl, _ in sup.logs] == ['info']


def test_lockstep_advances_once_every_usv_answered_and_resends_while_it_waits():
    sc, sup = supervisor(resend_s=0.5)
    assert sup.offer(1, Command(1.0, 0.0, 0), 0.0) is None  # not running yet
    sup.start(0.0, lambda: True)
    tick(sup, now=1.0)
    assert sup.watchdog(1.4) == (False, None)
    assert sup.watchdog(1.5) == (True, None) and sup.resends == 1
    assert sup.watchdog(1.9) == (False, None)  # the next one is due 1 s after the tick
    assert sup.watchdog(2.0)[0] and sup.resends == 2
    applied = answer_all(sup, sc, 2.1)
    assert applied is not None and set(applied) == set(sc.usv_ids)
    assert all(c.speed == 1.0 for c in applied.values())
    sup.step(applied)
    tick(sup, now=2.2)
    assert sup.world.tick == 1
    # The resend count of the new tick starts again from its own publication.
    assert sup.watchdog(2.6) == (False, None) and sup.watchdog(2.7)[0] and sup.resends == 3


def test_a_silent_usv_is_warned_about_once_and_failsafed():
    sc, sup = at_tick_1()
    sup.logs.clear()
    sup.offer(1, Command(1.0, 0.0, sup.steps.stamp_ns), 0.3)
    sup.offer(2, Command(1.0, 0.0, sup.steps.stamp_ns), 0.3)
    resend, applied = sup.watchdog(1.3)
    assert applied is not None and applied[3] != applied[1]  # usv_3: the failsafe
    assert [t for lvl, t in sup.logs if lvl == 'warning'] == [
        'usv_3 silent for 1.00 s at tick 1: failsafe command (stop, hold course) until it '
        'answers']
    sup.step(applied)
    tick(sup, now=1.4)
    sup.logs.clear()
    assert sup.offer(1, Command(1.0, 0.0, sup.steps.stamp_ns), 1.5) is None
    # usv_3 is not waited for any more: the live two advance the tick, and no new warning.
    assert sup.offer(2, Command(1.0, 0.0, sup.steps.stamp_ns), 1.5) is not None
    assert sup.watchdog(1.6) == (False, None) and not sup.logs
    assert sup.steps.failsafe_ticks[3] == 2


def test_pause_warns_every_five_seconds_then_says_how_long_it_paused():
    sc, sup = at_tick_1(on_missing='pause')
    sup.logs.clear()
    for i in (1, 2):
        sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 0.3)
    warnings = []
    for k in range(1, 130):
        now = 0.2 + 0.1 * k
        assert sup.watchdog(now)[1] is None  # never failsafed: it waits
        warnings += [(round(now, 1), t) for lvl, t in sup.logs if lvl == 'warning']
        sup.logs.clear()
    # The first once usv_3 is overdue (1 s after the tick), then every PAUSE_WARN_EVERY_S.
    first = warnings[0][0]
    assert 1.2 <= first <= 1.3
    assert [w for w, _ in warnings] == pytest.approx([first + k * PAUSE_WARN_EVERY_S
                                                      for k in range(3)])
    assert f'paused at tick 1 (t = 0.1 s): waiting {first - 0.2:.1f} s for usv_3' in \
        warnings[0][1]
    applied = sup.offer(3, Command(1.0, 0.0, sup.steps.stamp_ns), 13.5)
    assert applied is not None and applied[3].speed == 1.0
    sup.step(applied)
    tick(sup, now=13.5)
    sup.watchdog(13.52)
    assert sup.logs[-1] == ('info', 'every node answered: run resumed after 13.3 s of pause')


def test_progress_lines_the_run_over_line_and_the_status():
    sc, sup = supervisor(duration_s=PROGRESS_EVERY_TICKS * 0.1 + 0.05)
    sup.start(0.0, lambda: True)
    tick(sup, now=0.0)
    now = 0.0
    while sup.state == 'running':
        now += 0.01
        sup.step(answer_all(sup, sc, now))
        tick(sup, now)
    infos = [t for lvl, t in sup.logs if lvl == 'info']
    assert f'tick {PROGRESS_EVERY_TICKS} (t = 10.0 s) after 1.00 s of wall time' in infos
    assert infos[-1].startswith(f'run over at t = {sup.world.time_s:.1f} s '
                                f'({sup.world.tick + 1} ticks, goal not reached) after')
    assert sup.loop_wall_s == pytest.approx(now)
    st = sup.status(sc, 'eaw', 0, False)
    assert (st['state'], st['ticks'], st['usv_ids'], st['method']) == (
        'done', sup.world.tick + 1, [1, 2, 3], 'eaw')
    assert st['answered_ns'] == {str(i): sup.world.stamp_ns - int(0.1e9) for i in sc.usv_ids}
    assert st['failsafe_ticks'] == {'1': 0, '2': 0, '3': 0} and st['resends'] == 0
    assert st['start_time'] == '2025-01-01T12:00:00Z' and st['lockstep'] is True


def test_the_simulator_leaves_once_its_samples_are_acked_or_no_recorder_waits_for_them():
    from usv_sim.record.recording import DONE_WAIT_S

    # Every reader has every sample: at once, recorder or not.
    assert may_leave(0.0, lambda: True, lambda: True) == (True, None)
    # Samples unacknowledged, no recorder on the graph (a reader that died): after LINGER_S.
    assert may_leave(LINGER_S - 0.01, lambda: False, lambda: False) == (False, None)
    assert may_leave(LINGER_S, lambda: False, lambda: False) == (True, None)
    # A recorder that lacks samples is waited for, up to RECORDER_WAIT_S, then a warning.
    assert may_leave(RECORDER_WAIT_S - 0.01, lambda: False, lambda: True) == (False, None)
    ok, warning = may_leave(RECORDER_WAIT_S, lambda: False, lambda: True)
    assert ok and warning == (f'a reader still lacks samples {RECORDER_WAIT_S:.0f} s after the '
                              'run: leaving (a recorder that fell behind may lack the last '
                              'ticks of the run)')
    # Above the recorder's own wait for the run's last answers, with room to close its bag.
    assert RECORDER_WAIT_S >= DONE_WAIT_S + 10.0


def test_a_capped_lockstep_steps_once_answered_and_due_and_the_run_is_the_same():
    sc = replace(load_scenario('s1_n3'), duration_s=0.35)
    runs = []
    for period in (0.0, 0.5):
        steps = Lockstep(sc.usv_ids, 1.0, 10.0, min_period_s=period)
        sup = Supervisor(World(sc, PATH), steps, True, 10.0, 0.5, now=0.0)
        sup.start(0.0, lambda: True)
        tick(sup, now=0.0)
        now, ticks = 0.0, []
        while sup.state == 'running':
            now += 0.125
            applied = answer_all(sup, sc, now)
            while applied is None:  # held by the cap: the watchdog steps it once due
                now += 0.125
                resend, applied = sup.watchdog(now)
                assert resend is False  # answered: nothing is sent again
            ticks.append(now)
            sup.step(applied)
            tick(sup, now)
        runs.append((ticks, sup.world.observe()))
    (free, end_free), (capped, end_capped) = runs
    assert len(free) == len(capped) >= 3
    assert free == pytest.approx([0.125 * (k + 1) for k in range(len(free))])
    assert capped == pytest.approx([0.5 * (k + 1) for k in range(len(free))])
    assert end_free == end_capped


def test_paced_mode_steps_on_its_timer_only_while_running():
    sc, sup = supervisor(lockstep=False)
    assert sup.paced(0.0) is None
    sup.start(0.0, lambda: True)
    tick(sup, now=0.0)
    assert answer_all(sup, sc, 0.05) is None  # commands never advance a paced run
    assert sup.watchdog(5.0) == (False, None)  # nor does the lockstep watchdog
    applied = sup.paced(0.1)
    assert applied is not None and applied[1].speed == 1.0


def test_the_status_document_holds_every_key_of_the_run():
    sc, sup = supervisor()
    st = sup.status(sc, 'aw', 7, True)
    w = sup.world
    assert st == {
        'state': 'startup', 'scenario': 's1_n3', 'method': 'aw', 'ticks': 1,
        'stamp_ns': w.stamp_ns, 'start_ns': w.start_ns, 'start_time': '2025-01-01T12:00:00Z',
        'dt_s': 0.1, 'goal_reached': False, 'usv_ids': [1, 2, 3],
        'obstacle_ids': [o.obstacle_id for o in w.obstacles], 'trial': 7, 'seed': w.seed,
        'family': True, 'collision_distance_m': sc.guidance.collision_distance_m,
        'clearance_m': None, 'hull_radius_m': [0.0, 0.0, 0.0], 'map_yaml': sc.map_yaml,
        'loop_wall_s': 0.0, 'lockstep': True, 'on_missing_node': 'failsafe',
        'failsafe_ticks': {'1': 0, '2': 0, '3': 0}, 'held_ticks': {'1': 0, '2': 0, '3': 0},
        'answered_ns': {}, 'resends': 0}
    assert w.obstacles and w.seed == sc.seed
    # With hulls, the bag analyzer gets the clearances the batch's metrics count between.
    from dataclasses import replace
    hulls = replace(sc, usvs=tuple(replace(u, hull_radius_m=1.5) for u in sc.usvs))
    assert sup.status(hulls, 'aw', 7, True)['clearance_m'] == [[1.5]] * 3
    # ... and the hull radii and the map its land metrics count with.
    assert sup.status(hulls, 'aw', 7, True)['hull_radius_m'] == [1.5] * 3
    assert sc.map_yaml.endswith('la_harbor.yaml')


def test_times_count_from_the_start_and_from_tick_0_not_from_zero():
    sc, sup = supervisor(duration_s=PROGRESS_EVERY_TICKS * 0.1 + 0.05, startup_s=10.0)
    sup = Supervisor(sup.world, sup.steps, True, 10.0, 0.5, now=100.0)
    assert not sup.start(110.0, lambda: False)  # exactly startup_timeout_s: not yet
    assert sup.start(110.01, lambda: False)
    assert sup.watchdog(50.0) == (False, None)  # running, before tick 0's wait began
    tick(sup, now=200.0)
    now = 200.0
    while sup.state == 'running':
        now += 0.02
        sup.step(answer_all(sup, sc, now))
        tick(sup, now)
    assert sup.loop_wall_s == pytest.approx(now - 200.0)
    infos = [t for lvl, t in sup.logs if lvl == 'info']
    assert f'tick {PROGRESS_EVERY_TICKS} (t = 10.0 s) after 2.00 s of wall time' in infos
    rtf = sup.world.time_s / (now - 200.0)
    assert f'(real-time factor {rtf:.2f})' in infos[-1] and rtf > 1.0


def test_a_second_resend_waits_its_own_period_and_startup_never_steps():
    _, sup = supervisor(resend_s=0.5)
    assert sup.watchdog(5.0) == (False, None) and sup.advance() is None  # still starting
    sup.start(0.0, lambda: True)
    tick(sup, now=0.0)
    assert [sup.watchdog(t)[0] for t in (0.5, 0.6, 0.9, 1.0, 1.1)] == [
        True, False, False, True, False]


def test_a_usv_is_warned_about_once_even_when_it_falls_silent_again():
    sc, sup = at_tick_1()
    for i in (2, 3):
        sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 0.3)
    _, applied = sup.watchdog(1.3)  # usv_1 failsafed, warned
    assert sum(lvl == 'warning' for lvl, _ in sup.logs) == 1
    sup.step(applied)
    tick(sup, now=1.4)
    sup.logs.clear()
    sup.offer(1, Command(1.0, 0.0, sup.steps.stamp_ns), 1.5)
    assert sup.logs == [('info', 'usv_1 answers again: rejoined')]
    for i in (2, 3):
        applied = sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 1.5)
    sup.step(applied)
    tick(sup, now=1.6)
    sup.logs.clear()
    for i in (2, 3):
        sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 1.7)
    _, applied = sup.watchdog(2.7)  # silent again: failsafed, not warned again
    assert applied is not None and not sup.logs
    assert sup.steps.failsafe_ticks[1] == 2


def test_pause_names_every_overdue_usv_and_pauses_again_later():
    sc, sup = at_tick_1(on_missing='pause')
    sup.offer(1, Command(1.0, 0.0, sup.steps.stamp_ns), 0.3)
    sup.watchdog(1.3)
    assert 'waiting 1.1 s for usv_2, usv_3' in sup.logs[-1][1]
    for i in (2, 3):
        applied = sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 2.0)
    sup.step(applied)
    tick(sup, now=2.0)
    sup.watchdog(2.01)
    assert sup.logs[-1] == ('info', 'every node answered: run resumed after 1.8 s of pause')
    sup.logs.clear()
    for i in (1, 2):
        sup.offer(i, Command(1.0, 0.0, sup.steps.stamp_ns), 2.1)
    sup.watchdog(3.1)  # paused again, from this tick's publication
    applied = sup.offer(3, Command(1.0, 0.0, sup.steps.stamp_ns), 3.5)
    sup.step(applied)
    tick(sup, now=3.5)
    sup.watchdog(3.6)
    assert sup.logs[-1] == ('info', 'every node answered: run resumed after 1.6 s of pause')
