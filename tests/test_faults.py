"""Faults of the graph are survived: a killed guidance node, a restarted one, two demos at once."""

import json
import os
import signal
import subprocess
import time

import pytest
from usv_sim.record.bag import read_bag

from conftest import processes_of, record_fault, ROOT, short_scenario


def start_demo(env, tmp_path, scenario, tag, extra=None):
    bag, logs = str(tmp_path / f'bag-{tag}'), str(tmp_path / f'logs-{tag}')
    e = dict(env, USV_BAG=bag, USV_LOG_DIR=logs, **(extra or {}))
    proc = subprocess.Popen(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, 'eaw'],
                            env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT)
    return proc, bag, logs


def node_pid(logs, stem, timeout=60.0):
    """Return the pid of the node started with ``<logs>/params/<stem>.yaml``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        out = subprocess.run(['pgrep', '-f', f'{logs}/params/{stem}.yaml'],
                             capture_output=True, text=True).stdout.split()
        if out:
            return int(out[0])
        time.sleep(0.1)
    pytest.fail(f'{stem} never started')


def wait_for_ticks(logs, ticks=100, timeout=120.0):
    """Wait until the simulator logs that it reached tick ``ticks`` (a multiple of 100)."""
    end = time.monotonic() + timeout
    sim_log = os.path.join(logs, 'sim.log')
    while time.monotonic() < end:
        if os.path.exists(sim_log) and f': tick {ticks} (' in open(sim_log).read():
            return
        time.sleep(0.02)
    pytest.fail(f'the run never reached tick {ticks} (no progress line in sim.log)')


def bag_summary(bag):
    status, applied = None, []
    for m in read_bag(bag):
        if m.topic == '/sim/status':
            status = json.loads(m.msg.data)
        elif m.topic == '/usv_2/cmd_applied':
            applied.append((m.log_time_ns, m.msg.twist.linear.x, m.msg.twist.angular.z))
    return status, applied


def sent_commands(bag, topic='/usv_2/cmd_vel'):
    """Return {stamp [ns]: (speed, yaw rate)} of the commands a guidance node sent."""
    return {m.log_time_ns: (m.msg.twist.linear.x, m.msg.twist.angular.z)
            for m in read_bag(bag, [topic])}


def failsafe_block(applied, sent):
    """Return (first, last) index of the ticks whose applied command is not the one sent."""
    replaced = [k for k, (stamp, v, w) in enumerate(applied) if sent.get(stamp) != (v, w)]
    assert replaced, 'no tick was failsafed'
    return replaced[0], replaced[-1], replaced


def test_killed_guidance_node_gets_the_failsafe_and_the_run_completes(ros_env, tmp_path):
    # Killed at tick 100; 300 ticks of failsafe after it tell as much as the 900 there were.
    ticks = 401
    scenario = short_scenario(tmp_path, duration_s=(ticks - 1) * 0.1)
    proc, bag, logs = start_demo(ros_env, tmp_path, scenario, 'kill')
    victim = node_pid(logs, 'guidance_2')
    wait_for_ticks(logs, 100)
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 1, err[-2000:]
    assert 'guidance_2 died' in err and 'the run completed' in err
    status, applied = bag_summary(bag)
    assert status['state'] == 'done' and status['ticks'] == ticks
    assert status['failsafe_ticks']['2'] > 0
    assert status['failsafe_ticks']['1'] == status['failsafe_ticks']['3'] == 0
    # The bag records the failsafe: every tick up to the kill applied what usv_2 sent, every
    # tick from the kill on the failsafe (stop, hold course), and the count says so.
    assert len(applied) == ticks - 1
    sent = sent_commands(bag)
    first, last, replaced = failsafe_block(applied, sent)
    # The node's last answer can reach the simulator and not the recorder (killed right after
    # publishing): that one tick applies a real command the bag does not hold. At most one,
    # at the start of the block; every other replaced tick is a counted failsafe.
    unrecorded = [k for k in replaced if applied[k][0] not in sent and
                  (applied[k][1], applied[k][2]) != (0.0, 0.0)]
    assert unrecorded in ([], [first]), unrecorded
    if unrecorded:
        first += 1
        replaced = replaced[1:]
    assert replaced == list(range(first, ticks - 1)) and first > 0
    assert len(replaced) == status['failsafe_ticks']['2']
    assert all(v == 0.0 and w == 0.0 for _, v, w in applied[first:])
    assert processes_of(logs) == []
    sim_log = open(os.path.join(logs, 'sim.log')).read()
    assert 'usv_2 silent' in sim_log
    record_fault('guidance node SIGKILL, not restarted',
                 failsafe_ticks=status['failsafe_ticks']['2'],
                 cmd_vel_lost=status['failsafe_ticks']['2'], ticks=status['ticks'])


def test_restarted_guidance_node_rejoins(ros_env, tmp_path):
    # 1001 ticks: stopped at tick 100, the restart measured 95-107 ticks of failsafe (2-5 s of
    # wall time at 20-40 ticks/s); the 15 s it may take at most leaves 300 ticks and more
    # after the rejoin. (It ran 2001 ticks, half of them after every check had its answer.)
    scenario = short_scenario(tmp_path, duration_s=100.0)
    # At most 10 times real time (100 ticks/s): lockstep does not wait for a failsafed node,
    # and uncapped it ran 786 of the 900 ticks left while the node restarted (290 ticks/s).
    proc, bag, logs = start_demo(ros_env, tmp_path, scenario, 'respawn',
                                 {'USV_RESPAWN': '1', 'USV_MAX_RTF': '10'})
    victim = node_pid(logs, 'guidance_2')
    wait_for_ticks(logs, 100)
    # Frozen until the simulator failsafes it, then killed (a hung node a watchdog kills): a
    # node killed outright was restarted and answering within command_timeout_s (1 s) on a
    # quick machine (a fresh-clone CI run, 2f2a656), so lockstep only waited for it and there
    # was no failsafe and no rejoin to check.
    os.kill(victim, signal.SIGSTOP)
    sim_path = os.path.join(logs, 'sim.log')
    end = time.monotonic() + 60.0
    while 'usv_2 silent' not in open(sim_path).read() and time.monotonic() < end:
        time.sleep(0.02)
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    assert 'guidance_2 restarted' in err
    status, applied = bag_summary(bag)
    assert status['state'] == 'done' and status['ticks'] == 1001
    # Failsafe only while it was down and starting again: one block of ticks, and from the
    # rejoin to the end of the run every tick applies exactly the command the restarted node
    # sent for it (re-admitted to lockstep, not failsafed nor run past). Lockstep does not wait
    # for a dead node, so the others tick fast meanwhile: a second of restart is hundreds of
    # ticks.
    lost = status['failsafe_ticks']['2']
    sent = sent_commands(bag)
    stopped = [k for k, (stamp, v, w) in enumerate(applied)
               if (v, w) == (0.0, 0.0) and sent.get(stamp) != (0.0, 0.0)]
    first, last = stopped[0], stopped[-1]
    assert stopped == list(range(first, last + 1)) and len(stopped) == lost
    assert last < len(applied) - 100, 'rejoined too late to tell'
    after = applied[last + 1:]
    assert all(sent[stamp] == (v, w) for stamp, v, w in after if stamp in sent)
    # The recorder matches the restarted node's new publisher a little after the simulator
    # does: its first commands are applied but missing from the bag (a few hundred ms).
    unrecorded = sum(stamp not in sent for stamp, _, _ in after)
    assert all(stamp in sent for stamp, _, _ in after[unrecorded:])
    sim_log = open(os.path.join(logs, 'sim.log')).read()
    assert 'rejoined' in sim_log
    stamps = [float(line.split('[')[2].split(']')[0]) for line in sim_log.splitlines()
              if 'usv_2 silent' in line or 'rejoined' in line]
    # Silence to rejoin: command_timeout_s (1 s) before the silence is noticed, then the kill,
    # the respawn and a cold start of the node (rclpy, the map, discovery). 15 s is the bound.
    recover = stamps[-1] - stamps[0] + 1.0
    assert recover < 15.0
    record_fault('guidance node SIGKILL, restarted', failsafe_ticks=lost, cmd_vel_lost=lost,
                 recover_wall_s=round(recover, 2), unrecorded_after_rejoin=unrecorded)
    assert any(v > 0.0 for _, v, _ in applied[last + 1:])
    assert processes_of(logs) == []


@pytest.mark.parametrize('mode', ['pause', 'failsafe'])
def test_a_frozen_guidance_node_pauses_the_run_or_gets_the_failsafe(ros_env, tmp_path, mode):
    """
    SIGSTOP one guidance node for 3 s (a process or a link that stops answering), then SIGCONT.

    ``on_missing_node: pause``: lockstep waits, no tick is failsafed, and the run is bit for bit
    the uninterrupted one (every metric equal to the in-process run). ``failsafe`` (the
    default): the frozen node's USV gets the failsafe while lockstep runs on.
    """
    from conftest import analyze_json, batch_row

    scenario = short_scenario(tmp_path, duration_s=30.0)
    proc, bag, logs = start_demo(ros_env, tmp_path, scenario, f'stop-{mode}',
                                 {'USV_ON_MISSING': mode})
    victim = node_pid(logs, 'guidance_2')
    wait_for_ticks(logs, 100)
    # No shared-memory transport between the nodes (config/fastdds_localhost.xml): a reader
    # stopped while holding a port's interprocess mutex would block the simulator's publishes
    # for the whole freeze, so that no silence is seen (docs/FAILURES.md).
    with open(f'/proc/{node_pid(logs, "sim")}/maps') as maps:
        assert not [line for line in maps if '/dev/shm/fastrtps' in line]
    os.kill(victim, signal.SIGSTOP)
    time.sleep(3.0)
    os.kill(victim, signal.SIGCONT)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    status, applied = bag_summary(bag)
    assert status['state'] == 'done' and status['on_missing_node'] == mode
    sim_log = open(os.path.join(logs, 'sim.log')).read()
    if mode == 'pause':
        assert status['failsafe_ticks'] == {'1': 0, '2': 0, '3': 0}
        assert 'paused at tick' in sim_log and 'usv_2' in sim_log and 'run resumed' in sim_log
        row, expected = analyze_json(bag), batch_row(scenario, 'eaw')
        for k, v in expected.items():
            if k in row:
                got = row[k] if row[k] is not None else float('nan')
                assert got == v or (got != got and v != v), (k, got, v)
        record_fault('guidance node frozen 3 s, pause', failsafe_ticks=0)
    else:
        assert status['failsafe_ticks']['2'] > 0 and 'usv_2 silent' in sim_log
        record_fault('guidance node frozen 3 s, failsafe',
                     failsafe_ticks=status['failsafe_ticks']['2'])


def test_the_simulator_stays_until_a_recorder_that_fell_behind_has_the_run(ros_env, tmp_path):
    """
    Stop the recorder (SIGSTOP) for the run's last 80 ticks and past its end: no tick lost.

    A reliable writer repairs a sample its reader lost only while it lives. A fresh-clone CI
    run (96fc1f8) lost the last 2 to 3 ticks of the demo's bag under load: the simulator left
    0.5 s after its last tick, and the datagrams the recorder's full socket had dropped were
    never sent again. Here the recorder's socket overflows while it is stopped; the simulator
    must wait until the recorder has acknowledged everything (or has left the graph).
    """
    ticks = 281
    scenario = short_scenario(tmp_path, duration_s=(ticks - 1) * 0.1)
    proc, bag, logs = start_demo(ros_env, tmp_path, scenario, 'behind')
    sim = node_pid(logs, 'sim')
    recorder = int(subprocess.run(['pgrep', '-f', f'output:={bag}'], capture_output=True,
                                  text=True).stdout.split()[0])
    wait_for_ticks(logs, 200)
    os.kill(recorder, signal.SIGSTOP)
    try:
        sim_log = os.path.join(logs, 'sim.log')
        end = time.monotonic() + 60.0
        while 'run over' not in open(sim_log).read() and time.monotonic() < end:
            time.sleep(0.05)
        assert 'run over' in open(sim_log).read()
        time.sleep(1.5)  # three times the 0.5 s the simulator once stayed after the run
        assert os.path.exists(f'/proc/{sim}') and \
            open(f'/proc/{sim}/stat').read().split()[2] != 'Z', \
            'the simulator left while the recorder lacked the end of the run'
    finally:
        os.kill(recorder, signal.SIGCONT)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    counts = {}
    for m in read_bag(bag):
        counts[m.topic] = counts.get(m.topic, 0) + 1
    status, applied = bag_summary(bag)
    assert status is not None and status['state'] == 'done' and status['ticks'] == ticks
    for i in (1, 2, 3):
        assert counts.get(f'/usv_{i}/odom') == ticks, (i, counts)
        assert counts.get(f'/usv_{i}/cmd_applied') == ticks - 1, (i, counts)
    assert counts.get('/tf') == ticks
    assert 'missing' not in open(os.path.join(logs, 'recorder.log')).read()
    assert processes_of(logs) == []


def test_two_demos_at_once(tmp_path):
    scenario = short_scenario(tmp_path, duration_s=15.0)
    # Each demo picks its own domain (scripts/domain.sh): no ROS_DOMAIN_ID is given.
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    runs = [start_demo(env, tmp_path, scenario, f'twin{k}') for k in range(2)]
    for proc, bag, logs in runs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
        assert f'bag: {bag}' in out
        assert processes_of(logs) == []
    assert runs[0][1] != runs[1][1]
    for _, bag, _ in runs:
        status, applied = bag_summary(bag)
        assert status['state'] == 'done' and status['ticks'] == 151
        assert len(applied) == 150 and sum(status['failsafe_ticks'].values()) == 0
