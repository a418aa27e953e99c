"""
``USV_LIVE=1 scripts/demo.sh``: the live bridge serves a paced run over the Foxglove WebSocket.

A protocol client (``foxglove_ws.LiveClient``) connects while the run goes on: every topic the
recorder records is advertised with its ``ros2msg`` schema (the bag's own) and ``cdr``
encoding, every message it receives is byte for byte a message of the bag (CDR passed through,
not re-encoded), the latched map and path reach a client that connected after they were sent,
and the server's time follows sim time from the run's start date. The same layout in the real
viewer, live, is checked in ``test_viewer.py``.
"""

import os
import socket
import subprocess
import time

from conftest import (bag_mcap, free_port, LOADED_S, short_scenario, start_live_demo,
                      wait_for_tick0)
from foxglove_ws import LiveClient
from mcap.reader import make_reader
from usv_msgs_py.domain import STOP_STAMP_NS
from usv_sim.record.bag import header_stamp_ns


def test_live_bridge_serves_the_run_bytes_untouched(ros_env, tmp_path):
    port = free_port()
    scenario = short_scenario(tmp_path, duration_s=40.0)
    proc, bag, logs = start_live_demo(ros_env, tmp_path, scenario, 4.0, port)
    try:
        wait_for_tick0(logs, proc)
        time.sleep(1.0)  # connect after the latched map and path went out
        client = LiveClient(f'ws://127.0.0.1:{port}')
        while proc.poll() is None and not client.closed:
            client.run(1.0)
        client.run(0.5)
        client.close()
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err[-3000:]
    assert f'live at ws://127.0.0.1:{port}' in out
    assert client.server_info['name'] == 'usv-live' and 'time' in client.server_info[
        'capabilities']
    # Every recorded topic is served, with the bag's schema and encoding.
    with open(bag_mcap(bag), 'rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        recorded = {}
        for _, channel, message in reader.iter_messages():
            recorded.setdefault(channel.topic, set()).add(bytes(message.data))
    served = {c['topic']: c for c in client.channels.values()}
    assert set(served) == set(schemas)
    for topic, c in served.items():
        assert (c['encoding'], c['schemaEncoding']) == ('cdr', 'ros2msg')
        assert (c['schemaName'], c['schema']) == (schemas[topic].name,
                                                  schemas[topic].data.decode()), topic
    # Byte for byte what DDS delivered (the recorder writes the same bytes).
    got = {}
    for topic, _, payload in client.messages:
        got.setdefault(topic, []).append(payload)
    # One exception, after the run: the recorder closes the bag once it holds the whole run,
    # and a guidance node whose inputs then stop for input_timeout_s publishes its watchdog
    # stop (stamped STOP_STAMP_NS, answering no tick) while the bridge still serves. A CI run
    # on a loaded machine served one so; served before the run was done it must be in the bag.
    done_at = next((i for i, (t, _, p) in enumerate(client.messages)
                    if t == '/sim/status' and b'"done"' in p), len(client.messages))
    for k, (topic, _, payload) in enumerate(client.messages):
        if payload in recorded.get(topic, ()):
            continue
        after_run = k > done_at and topic.endswith('/cmd_vel') and header_stamp_ns(
            'geometry_msgs/msg/TwistStamped', payload) == STOP_STAMP_NS
        assert after_run, (f'{topic}: message {k} of {len(client.messages)} served is not in '
                           f'the bag (the run was done at message {done_at})')
    # Connected after they were sent, the latched map and path still arrived; each tick's
    # odometry and /tf since the connection did too.
    assert got.get('/map') and got.get('/planner/path')
    ticks = len(got['/usv_1/odom'])
    assert ticks >= 300 and len(got['/tf']) >= ticks - 2
    # The server's clock is sim time: from the run's start date, increasing, to the last tick.
    start = 1_735_732_800 * 1_000_000_000
    assert client.times == sorted(client.times)
    assert start < client.times[0] and client.times[-1] == start + 400 * 100_000_000
    # Paced at RTF 4 with the bridge serving a client: 400 ticks in 10 s of wall time, no
    # sooner (5 % for timer jitter), and later by no more than a loaded machine's delays. A
    # tick whose lockstep round trip outlasts its 25 ms period slips the rest of the run, so
    # the slack grows with the run: the run's own length again plus LOADED_S (fresh-clone
    # runs beside three other graph tests on 2 cores measured 10.32 s, 11.78 s and 14.36 s,
    # the last failing the former 25 %; unpaced the same run takes far less than 9.5 s, and
    # on an idle machine benchmarks/bench_live.py holds 4.00 over 2478 ticks).
    sim_log = open(os.path.join(logs, 'sim.log')).read()
    wall = float(sim_log.split(' s of wall time (real-time factor')[0].rsplit(' ', 1)[1])
    assert 0.95 * 10.0 <= wall <= 2.0 * 10.0 + LOADED_S, sim_log[-400:]


def test_bridge_on_a_busy_port_is_one_line_and_exit_2(ros_env):
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        proc = subprocess.run(['bridge_node', '--ros-args', '-p', f'port:={port}'],
                              env=ros_env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    lines = [x for x in proc.stderr.splitlines() if x.startswith('bridge_node: error:')]
    assert len(lines) == 1 and 'Address already in use' in lines[0], proc.stderr
