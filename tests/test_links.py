"""
The team on impaired radio links: each vessel's guidance in a network namespace of its own, the
simulator, planner and recorder on the base station's, joined by the radio-link emulator of
:mod:`linkem` (netem's loss, delay and jitter per link, in userspace: this kernel has no
``sch_netem``), and outages as real link state (``ip link set ... down``).

Lockstep must be bit-identical to the single-host run under loss and delay (DDS repairs what is
lost; the stamp check applies no stale command), and with ``on_missing_node: pause`` across an
outage; paced mode degrades as a vessel would (the last command held, then the failsafe), and
the figures are measured. Every figure goes to ``log/link_measurements.jsonl`` for the README's
"Links" table. The scenario is s1_n3 with the erratic vessel started 75 % down its lane, so the
encounter (closest approach at 17.7 s) falls inside a 25 s run.
"""

import os

import pytest

from conftest import (analyze_json, assert_bit_identical, batch_row, encounter_scenario,
                      record_measurement, ROOT)
from hosts import Hosts, netns_available, network_env, run_team, sh

DURATION_S = 25.0
OUTAGE_AT_S = 12.0   # the erratic vessel is detected at about 10 s, closest at 17.7 s
OUTAGE_S = 3.0
RADIO = os.path.join(ROOT, 'config', 'fastdds_radio.xml')


def record_link(case, **values):
    """Append one measured link figure to log/link_measurements.jsonl (for the README)."""
    record_measurement('link_measurements', {'case': case, **values})


def bag_losses(bag, ticks, ids, commands_of=None):
    """
    Ticks the bag lacks: of odometry, detections (ticks each) and the commands of the vessels
    ``commands_of`` (default all; ticks - 1 each), counted by distinct stamp (a tick sent again
    is in the bag twice, and counts once). Only vessels that answered every tick belong in
    ``commands_of``: one cut off, or one in paced mode (it answers the newest inputs, skipping
    a tick whose inputs came late), sends no command for some ticks.
    """
    from usv_sim.record.bag import read_bag

    stamps = {}
    for m in read_bag(bag):
        if hasattr(m.msg, 'header'):
            st = m.msg.header.stamp
            stamps.setdefault(m.topic, set()).add(st.sec * 10 ** 9 + st.nanosec)
    counts = {t: len(s) for t, s in stamps.items()}
    missing = 0
    for i in ids:
        missing += max(0, ticks - counts.get(f'/usv_{i}/odom', 0))
        missing += max(0, ticks - counts.get(f'/usv_{i}/detections', 0))
        if commands_of is None or i in commands_of:
            missing += max(0, ticks - 1 - counts.get(f'/usv_{i}/cmd_vel', 0))
    return missing


class Team:
    """The parts of an impaired run: scenario, parameter files, ids, environment, subnet."""

    def __init__(self, tmp_path, ros_env, duration_s=DURATION_S):
        why = netns_available()
        if why:
            pytest.skip(f'network namespaces cannot be made here: {why}')
        self.tmp_path = tmp_path
        self.scenario = encounter_scenario(tmp_path, duration_s)
        self.params = tmp_path / 'params'
        self.ids = [int(i) for i in sh('usv-params', self.scenario, '--out', str(self.params),
                                       '--method', 'eaw').stdout.split()]
        self.env = dict(network_env(ros_env), FASTRTPS_DEFAULT_PROFILES_FILE=RADIO)
        self.subnet = f'10.212.{int(ros_env["ROS_DOMAIN_ID"])}'

    def run(self, impair=None, sim_args=(), during=None, seed=7):
        """Run the team with every vessel's link impaired by ``impair`` (linkem.Switch.set)."""
        with Hosts(['base'] + [f'usv{i}' for i in self.ids], self.subnet, emulated=True,
                   seed=seed) as hosts:
            for i in self.ids:
                hosts.switch.set(f'usv{i}', **(impair or {}))
            run = run_team(hosts, self.env, self.tmp_path, self.params, self.ids, sim_args,
                           None if during is None else (lambda clock: during(hosts, clock)))
            run.frames = sum(c.from_host for c in hosts.switch.counts.values())
            run.frames_lost = sum(c.lost for c in hosts.switch.counts.values())
        assert run.status['state'] == 'done'
        return run


def outage(name, at_s=OUTAGE_AT_S, length_s=OUTAGE_S):
    """A ``during`` that takes host ``name``'s link down at sim time ``at_s`` for ``length_s``."""
    import time

    def during(hosts, clock):
        assert clock.wait_until(at_s), 'the run did not reach the outage'
        hosts.link(name, up=False)
        time.sleep(length_s)
        hosts.link(name, up=True)
    return during


LOSSY = {
    # The property is lockstep's (every tick waits for its commands, re-sent as needed), not
    # the failsafe's: a command timeout that a loaded machine's lost round trips do not reach
    # (a fresh-clone run at real-time factor 0.47 saw one vessel silent 1.0 s at tick 135:
    # two round trips lost 0.5 s apart and the delays; the default 1 s is the failsafe's,
    # tested in test_faults.py and below).
    'loss 5 %, delay 50 ms': (dict(loss=0.05, delay_s=0.05), DURATION_S,
                              ('-p', 'command_timeout_s:=5.0')),
    # 200 ms each way and a repair per lost frame make a tick take about 1 s here: a shorter run,
    # and a command timeout that allows it (with the default 1 s the vessels are failsafed).
    'loss 20 %, delay 200 +- 50 ms': (dict(loss=0.20, delay_s=0.20, jitter_s=0.05), 8.0,
                                      ('-p', 'command_timeout_s:=5.0')),
}


SOAK_RUNS = int(os.environ.get('USV_LINK_RUNS', '1'))
"""Runs of the 20 % loss case, each with a switch seed of its own (USV_LINK_RUNS; CI: 1)."""
CASES = [('no impairment', 7), ('loss 5 %, delay 50 ms', 7)] + [
    ('loss 20 %, delay 200 +- 50 ms', 7 + k) for k in range(SOAK_RUNS)]


@pytest.mark.parametrize('case, seed', CASES)
def test_lockstep_is_bit_identical_under_loss_and_delay(tmp_path, ros_env, case, seed):
    impair, duration_s, sim_args = LOSSY.get(case, ({}, DURATION_S, ()))
    team = Team(tmp_path, ros_env, duration_s)
    scenario, ids, env = team.scenario, team.ids, team.env
    run = team.run(impair, sim_args, seed=seed)
    lost, frames = run.frames_lost, run.frames
    assert run.status['ticks'] == round(duration_s / 0.1) + 1
    assert 'failsafe ticks: {1: 0, 2: 0, 3: 0}' in run.sim_log, run.sim_log[-1500:]
    assert_bit_identical(run.bag, scenario, ids)
    losses = bag_losses(run.bag, run.status['ticks'], ids)
    assert losses == 0
    row = analyze_json(run.bag, env)
    expected = batch_row(scenario, 'eaw')
    assert row == {k: (None if isinstance(v, float) and v != v else v)
                   for k, v in expected.items()}
    record_link(case, mode='lockstep', rtf=round(run.rtf(), 2), failsafe_ticks=0,
                bag_losses=losses, resends=run.status['resends'], frames=frames,
                frames_lost=lost, identical=True, duration_s=duration_s,
                sim_args=' '.join(sim_args), seed=seed)


@pytest.mark.parametrize('case, host', [('a vessel link down 3 s mid-encounter', 'usv2'),
                                        ('the base station link down 3 s', 'base')])
def test_pause_rides_out_an_outage_bit_identically(tmp_path, ros_env, case, host):
    team = Team(tmp_path, ros_env)
    run = team.run(sim_args=('-p', 'on_missing_node:=pause'), during=outage(host))
    assert 'failsafe ticks: {1: 0, 2: 0, 3: 0}' in run.sim_log, run.sim_log[-1500:]
    assert 'paused at tick' in run.sim_log  # it did wait, and said so
    assert_bit_identical(run.bag, team.scenario, team.ids)
    losses = bag_losses(run.bag, run.status['ticks'], team.ids)
    assert losses == 0
    record_link(case, mode='lockstep, on_missing_node pause', rtf=round(run.rtf(), 2),
                failsafe_ticks=0, bag_losses=losses, resends=run.status['resends'],
                identical=True, duration_s=DURATION_S)


def test_failsafe_stops_a_vessel_cut_off_mid_encounter(tmp_path, ros_env):
    """The default: the cut-off vessel is failsafed, and lockstep runs ahead without it."""
    from usv_guidance.metrics import ROW_FIELDS

    team = Team(tmp_path, ros_env)
    run = team.run(during=outage('usv2'))
    failsafe = run.status['failsafe_ticks']
    # The others are waited for as before; once usv_2 is failsafed the loop runs at full speed,
    # so the rest of the run may pass before its link is back (it rejoins if it is not over).
    assert failsafe['1'] == 0 and failsafe['3'] == 0 and failsafe['2'] > 0
    assert 'usv_2 silent for' in run.sim_log
    assert bag_losses(run.bag, run.status['ticks'], team.ids, commands_of=(1, 3)) == 0
    row, clean = analyze_json(run.bag, team.env), batch_row(team.scenario, 'eaw')
    assert not row['collided']
    record_link('a vessel link down 3 s mid-encounter', mode='lockstep, failsafe (default)',
                rtf=round(run.rtf(), 2), failsafe_ticks=failsafe['2'],
                failsafe_s=round(failsafe['2'] * 0.1, 1), bag_losses=0,
                min_obstacle_distance_m=row['min_obstacle_distance_m'],
                clean_min_obstacle_distance_m=clean['min_obstacle_distance_m'],
                identical=all(row[k] == clean[k] for k in ROW_FIELDS))


PACED = {
    'loss 5 %, delay 50 ms': (dict(loss=0.05, delay_s=0.05), None),
    'loss 20 %, delay 200 +- 50 ms': (dict(loss=0.20, delay_s=0.20, jitter_s=0.05), None),
    'a vessel link down 3 s mid-encounter': ({}, 'usv2'),
}


@pytest.mark.parametrize('case', list(PACED))
def test_paced_mode_holds_late_commands_then_failsafes(tmp_path, ros_env, case):
    """Real time (RTF 1): commands late or lost are held up to command_timeout_s, then stop."""
    impair, cut = PACED[case]
    team = Team(tmp_path, ros_env)
    run = team.run(impair, ('-p', 'lockstep:=false', '-p', 'real_time_factor:=1.0'),
                   during=None if cut is None else outage(cut))
    held, failsafe = run.status['held_ticks'], run.status['failsafe_ticks']
    ticks = run.status['ticks'] - 1
    if cut is None:
        assert sum(held.values()) > 0  # the delay alone makes every answer a tick or more late
    else:
        # 3 s without commands: held for command_timeout_s (1 s), then the failsafe, for the
        # cut vessel only; the others go on: never a whole command timeout (10 ticks) of
        # failsafe. (They usually see 0-1 failsafe ticks; one fresh-clone CI run saw 8 for a
        # vessel whose link was up, while the cut one had 23: the userspace switch and the
        # base station share 2 cores at RTF 1.)
        assert failsafe['1'] < 10 and failsafe['3'] < 10, failsafe
        assert 10 <= failsafe['2'] <= 35, failsafe
    row, clean = analyze_json(run.bag, team.env), batch_row(team.scenario, 'eaw')
    assert not row['collided']
    record_link(case, mode='paced, RTF 1', held_ticks=held, failsafe_ticks=failsafe,
                ticks=ticks, min_obstacle_distance_m=row['min_obstacle_distance_m'],
                clean_min_obstacle_distance_m=clean['min_obstacle_distance_m'],
                clean_max_cross_track_m=clean['max_cross_track_m'],
                min_inter_usv_distance_m=row.get('min_inter_usv_distance_m'),
                max_cross_track_m=row['max_cross_track_m'],
                bag_losses=bag_losses(run.bag, run.status['ticks'], team.ids, commands_of=()))
