"""Nodes refuse bad parameters, survive bad messages, and fail safe when their peers die."""

import math
import os
import signal
import subprocess
import time

from geometry_msgs.msg import PoseStamped, TwistStamped
from mcap.reader import make_reader
from nav_msgs.msg import Odometry, Path
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, PointCloud2
from usv_msgs_py.domain import ObstacleObservation, UsvState, WaypointPath
from usv_msgs_py.ros import convert, qos

from conftest import LOADED_S, processes_of, record_fault, ROOT, short_scenario

INPUT_TIMEOUT_S = 2.0
"""guidance_node's default input_timeout_s [s] (the demo's guidance nodes run with it)."""
WATCHDOG_S = 0.2
"""guidance_node's watchdog period [s]."""

GUIDANCE = ['guidance_node', '--ros-args', '-r', '__ns:=/usv_1', '-p', 'team:=[1]',
            '-p', 'usv_id:=1', '-p', 'leader_id:=1']


@pytest.fixture
def ros(ros_env):
    """A real rclpy context and node of the test, on the test's own domain."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('tester', context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        yield node, executor, ros_env
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def spin_for(executor, seconds, until=None):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
        if until is not None and until():
            return True
    return until is None


def start(cmd, env, log):
    return subprocess.Popen(cmd, env=env, stdout=open(log, 'w'), stderr=subprocess.STDOUT,
                            cwd=ROOT)


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            return proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
    return proc.wait()


@pytest.mark.parametrize('override, name', [
    ('t_r_s:=-1.0', 't_r_s'), ('repel_ratio:=1.5', 'repel_ratio'), ('method:=best', 'method'),
    ('z_points:=1', 'z_points'), ('fov_radius_m:=-5.0', 'fov_radius_m'),
    ('sbmpc.speed_factors:=[0.5, 2.0]', 'sbmpc.speed_factors'),
    ('colregs.offsets_deg:=[50.0, 40.0]', 'colregs.offsets_deg'),
    ('clearance_m:=4:wide', 'clearance_m'), ('team_clearance_m:=2:-3.0', 'team_clearance_m'),
    ('guard.team_horizon_tr:=0.0', 'guard.team_horizon_tr')])
def test_guidance_node_refuses_bad_parameters_at_start(ros_env, override, name):
    proc = subprocess.run(GUIDANCE + ['-p', override], env=ros_env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert name in proc.stderr and 'Traceback' not in proc.stderr


def test_planner_node_refuses_a_goal_on_land(ros_env):
    proc = subprocess.run(['planner_node', '--ros-args', '-p', 'goal:=[200.0, 6000.0]'],
                          env=ros_env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and 'on land' in proc.stderr and 'Traceback' not in proc.stderr


def _param(name, value):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                     double_value=value))


def test_bad_set_parameter_is_rejected_and_the_old_value_kept(ros, tmp_path):
    node, executor, env = ros
    proc = start(GUIDANCE, env, tmp_path / 'guidance.log')
    try:
        setter = node.create_client(SetParameters, '/usv_1/guidance_node/set_parameters')
        getter = node.create_client(GetParameters, '/usv_1/guidance_node/get_parameters')
        assert spin_for(executor, 30, setter.service_is_ready)
        for name, value, ok in (('repel_ratio', 1.5, False), ('eta_3', -1.0, False),
                                ('eta_3', 0.03, True)):
            future = setter.call_async(SetParameters.Request(parameters=[_param(name, value)]))
            assert spin_for(executor, 10, future.done)
            assert future.result().results[0].successful is ok, (name, value)
        future = getter.call_async(GetParameters.Request(names=['repel_ratio', 'eta_3']))
        assert spin_for(executor, 10, future.done)
        values = [v.double_value for v in future.result().values]
        assert values == [0.8, 0.03]
    finally:
        assert stop(proc) == 0


def test_guidance_node_survives_bad_messages_and_never_commands_nan(ros, tmp_path):
    node, executor, env = ros
    proc = start(GUIDANCE, env, tmp_path / 'guidance.log')
    got = []
    try:
        node.create_subscription(TwistStamped, '/usv_1/cmd_vel', got.append, qos.LOCKSTEP)
        diag = {}
        node.create_subscription(
            JointState, '/usv_1/guidance/diagnostics',
            lambda m: diag.__setitem__(convert.time_to_ns(m.header.stamp),
                                       dict(zip(m.name, m.position))), qos.LOCKSTEP)
        path_pub = node.create_publisher(Path, '/planner/path', qos.LATCHED)
        odom_pub = node.create_publisher(Odometry, '/usv_1/odom', qos.LOCKSTEP)
        det_pub = node.create_publisher(PointCloud2, '/usv_1/detections', qos.LOCKSTEP)
        assert spin_for(executor, 30, lambda: odom_pub.get_subscription_count() > 0
                        and path_pub.get_subscription_count() > 0)
        short = convert.waypoints_to_path(WaypointPath.from_points([(0, 0), (1, 1)]))
        short.poses = short.poses[:1]
        path_pub.publish(short)  # fewer than two poses: refused
        spin_for(executor, 1.0)
        path_pub.publish(convert.waypoints_to_path(
            WaypointPath.from_points([(1961.0, 2490.0), (1664.0, 3859.0)])))
        spin_for(executor, 1.0)

        def tick(k, x=1961.0, det=None):
            stamp = k * 100_000_000
            odom_pub.publish(convert.state_to_odometry(
                UsvState(x, 2490.0, 1.78, 3.0, 0.0, stamp), 1))
            det_pub.publish(convert.detections_to_cloud(det or [], stamp))
            spin_for(executor, 0.3)

        tick(1, x=math.nan)                                   # NaN odometry: dropped
        tick(2, det=[ObstacleObservation(99, math.inf, 0.0, 200_000_000)])  # inf detection
        tick(3, det=[ObstacleObservation(12345, 1970.0, 2560.0, 300_000_000)])  # unknown id
        tick(5)
        tick(4)                                               # out of order: dropped
        tick(6)
        assert spin_for(executor, 5, lambda: len(got) >= 4)
        stamps = [convert.time_to_ns(m.header.stamp) for m in got]
        assert 400_000_000 not in stamps and stamps == sorted(stamps)
        assert all(math.isfinite(m.twist.linear.x) and math.isfinite(m.twist.angular.z)
                   for m in got)
        assert proc.poll() is None  # still alive
        log = open(tmp_path / 'guidance.log').read()
        assert 'path refused' in log and 'non-finite odometry' in log
        assert 'non-finite detections dropped' in log
        assert spin_for(executor, 5, lambda: {200_000_000, 300_000_000} <= set(diag))
        # The inf detection was dropped: no obstacle that tick.
        assert diag[200_000_000]['w_s'] == 0.0
        # An id never seen before is a new vessel in view: tracked and repelled from at once.
        assert diag[300_000_000]['nearest_obstacle_m'] == pytest.approx(math.hypot(9.0, 70.0))
        assert diag[300_000_000]['w_s'] > 0.0
    finally:
        assert stop(proc) == 0


def test_guidance_nodes_stop_their_usv_when_the_simulator_dies(ros, tmp_path):
    node, executor, env = ros
    scenario = short_scenario(tmp_path, duration_s=400.0)
    logs = tmp_path / 'logs'
    demo = subprocess.Popen(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, 'eaw'],
                            env=dict(env, USV_BAG=str(tmp_path / 'bag'), USV_LOG_DIR=str(logs)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT)
    got = []
    node.create_subscription(TwistStamped, '/usv_1/cmd_vel',
                             lambda m: got.append((time.monotonic(), m)), qos.LOCKSTEP)
    assert spin_for(executor, 60, lambda: len(got) > 50)
    sim = int(subprocess.run(['pgrep', '-f', f'{logs}/params/sim.yaml'], capture_output=True,
                             text=True).stdout.split()[0])
    os.kill(sim, signal.SIGKILL)
    killed = time.monotonic()
    spin_for(executor, 5.0)
    after = [m for t, m in got if t > killed]
    assert after and after[-1].twist.linear.x == 0.0 and after[-1].twist.angular.z == 0.0
    first_zero = min(t for t, m in got if t > killed and m.twist.linear.x == 0.0)
    # The guidance node's watchdog (every WATCHDOG_S) stops the USV input_timeout_s after its
    # last input, which came before the kill: the zero command leaves at most
    # input_timeout_s + WATCHDOG_S after the kill, plus the scheduling delays of a loaded
    # 2-core machine (the watchdog timer late, the message's delivery, this test's spin) for
    # which LOADED_S allows. One fresh-clone CI run measured 2.85 s against the bound of
    # 2.5 s this test had (0.3 s for delays); never sooner than input_timeout_s less the time
    # since its last input (a tick or two).
    assert INPUT_TIMEOUT_S - 1.0 <= first_zero - killed <= INPUT_TIMEOUT_S + WATCHDOG_S + LOADED_S
    record_fault('simulator SIGKILL', zero_command_after_s=round(first_zero - killed, 2))
    out, err = demo.communicate(timeout=60)
    assert demo.returncode == 1 and 'sim (exit' in err
    assert processes_of(logs) == []
    for i in (1, 2, 3):
        log = open(logs / f'guidance_{i}.log').read()
        assert 'publishing a zero command' in log and 'Traceback' not in log


def test_recorder_finishes_the_bag_on_sigint_and_sigterm(ros, tmp_path):
    node, executor, env = ros
    for sig in (signal.SIGINT, signal.SIGTERM):
        # A publisher per run, as each run has its own simulator: /clock is transient local, so
        # the second recorder would also get the first run's ticks from the same one.
        pub = node.create_publisher(Clock, '/clock', qos.CLOCK)
        bag = tmp_path / f'bag-{sig.name}'
        rec = start(['recorder_node', '--ros-args', '-p', f'output:={bag}'], env,
                    tmp_path / f'rec-{sig.name}.log')
        assert spin_for(executor, 30, lambda: pub.get_subscription_count() > 0)
        for k in range(100):
            pub.publish(Clock(clock=convert.ns_to_time(k * 100_000_000)))
            spin_for(executor, 0.01)
        spin_for(executor, 0.5)
        rec.send_signal(sig)
        # More signals while it finishes the bag (a second Ctrl-C, demo.sh's SIGTERM): they
        # must not cut the close short (a loaded CI run saw that leave the MCAP unfinished).
        for extra in (signal.SIGINT, signal.SIGTERM, signal.SIGINT):
            time.sleep(0.02)
            if rec.poll() is None:
                rec.send_signal(extra)
        assert rec.wait(timeout=20) == 0
        with open(bag / f'{bag.name}.mcap', 'rb') as f:
            summary = make_reader(f).get_summary()
        assert summary is not None and summary.statistics.message_count == 100
        assert (bag / 'metadata.yaml').exists()
        record_fault(f'recorder {sig.name}', messages_lost=0, sent=100)
        node.destroy_publisher(pub)


def test_recorder_gets_the_ticks_published_before_it_matched(ros, tmp_path):
    """A writer's last 100 ticks reach a recorder that matches late (usv_msgs_py.ros.qos.TICK)."""
    node, executor, env = ros
    pub = node.create_publisher(TwistStamped, '/usv_1/cmd_vel', qos.TICK)
    ticks = 30
    for k in range(ticks):
        msg = TwistStamped()
        msg.header.stamp = convert.ns_to_time(k * 100_000_000)
        msg.twist.linear.x = float(k)
        pub.publish(msg)
    bag = tmp_path / 'bag-late'
    rec = start(['recorder_node', '--ros-args', '-p', f'output:={bag}'], env,
                tmp_path / 'rec.log')
    # A controller's volatile subscription matches the same writer and gets none of the past.
    live = []
    node.create_subscription(TwistStamped, '/usv_1/cmd_vel', live.append, qos.LOCKSTEP)
    assert spin_for(executor, 30, lambda: pub.get_subscription_count() >= 2)
    spin_for(executor, 1.5)
    rec.send_signal(signal.SIGINT)
    assert rec.wait(timeout=20) == 0
    from usv_sim.record.bag import read_bag
    kept = [m.msg.twist.linear.x for m in read_bag(str(bag)) if m.topic == '/usv_1/cmd_vel']
    assert kept == [float(k) for k in range(ticks)]
    assert live == []


def test_recorder_sigkill_loses_at_most_a_flush_period(ros, tmp_path):
    node, executor, env = ros
    bag = tmp_path / 'bag-kill'
    rec = start(['recorder_node', '--ros-args', '-p', f'output:={bag}'], env,
                tmp_path / 'rec.log')
    pub = node.create_publisher(PoseStamped, '/usv_1/pose', qos.LOCKSTEP)
    assert spin_for(executor, 30, lambda: pub.get_subscription_count() > 0)
    sent = []
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < 4.0:
        k += 1
        pub.publish(convert.state_to_pose_stamped(UsvState(k, 0.0, 0.0, stamp_ns=k)))
        sent.append((time.monotonic(), k))
        spin_for(executor, 0.02)
    rec.kill()
    killed = time.monotonic()
    rec.wait(timeout=10)
    from usv_sim.record.bag import read_bag
    kept = [m.msg.pose.position.x for m in read_bag(str(bag / 'bag-kill.mcap'))
            if m.topic == '/usv_1/pose']
    assert kept, 'nothing survived the kill'
    # What survives is exactly the first messages sent, none missing in between ...
    assert kept == list(range(1, len(kept) + 1))
    newest_kept = max(kept)
    lost_wall = killed - next(t for t, k in sent if k == newest_kept)
    # ... up to at most flush_period_s (0.5 s) of wall time before the kill, plus the drain
    # timer's period (0.02 s) and the delays of a loaded machine (timers late, delivery).
    assert lost_wall <= 0.5 + 0.02 + LOADED_S, f'{lost_wall:.2f} s of messages lost'
    record_fault('recorder SIGKILL', messages_lost=len(sent) - len(kept), sent=len(sent),
                 lost_wall_s=round(lost_wall, 2))


def test_demo_ctrl_c_stops_every_process_and_finishes_the_bag(ros_env, tmp_path):
    scenario = short_scenario(tmp_path, duration_s=400.0)
    logs, bag = tmp_path / 'logs', tmp_path / 'bag'
    def as_from_a_terminal():
        # A terminal's shell starts the demo with SIGINT at its default and unblocked; a test
        # process may not have it so (the demo's trap cannot be set on a signal ignored on
        # entry). Three fresh-clone runs saw the trap never run (no "interrupted" line).
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])

    demo = subprocess.Popen(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, 'eaw'],
                            env=dict(ros_env, USV_BAG=str(bag), USV_LOG_DIR=str(logs)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT, start_new_session=True, preexec_fn=as_from_a_terminal)
    end = time.monotonic() + 60
    while time.monotonic() < end and not (bag / 'bag.mcap').exists():
        time.sleep(0.2)
    time.sleep(4.0)
    with open(f'/proc/{demo.pid}/status', encoding='utf-8') as f:
        masks = [line.strip() for line in f if line.startswith(('SigBlk', 'SigIgn', 'SigCgt'))]
    os.killpg(demo.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
    t0 = time.monotonic()
    _, err = demo.communicate(timeout=30)
    assert demo.returncode == 130, (masks, err[-3000:])
    assert processes_of(logs) == []
    # demo.sh gives SIGINT 5 s, then SIGTERM 1 s, then SIGKILL, and the recorder, finishing
    # the bag, RECORDER_CLOSE_S (10 s) from the SIGINT: that and the polls at most, and a
    # loaded machine's delays at each of its steps (a fresh-clone run beside other tests
    # measured 8.4 s, another 9.1 s, the recorder then SIGKILLed mid-close: now it is not).
    assert time.monotonic() - t0 < 10.0 + 3 * LOADED_S
    record_fault('demo.sh Ctrl-C', all_stopped_after_s=round(time.monotonic() - t0, 2))
    with open(bag / 'bag.mcap', 'rb') as f:
        assert make_reader(f).get_summary() is not None  # finalized, not truncated


def test_recorder_waits_for_the_answers_the_simulator_heard(ros, tmp_path):
    """
    The run is done, every odometry is in, but the recorder's copy of the last command is late
    (on a lossy link it is repaired a heartbeat and a round trip after the simulator's copy
    arrived): the bag must still get it. Before the fix the recorder closed 0.3 s after the
    last odometry and lost it (the impaired-link test's lost tick).
    """
    import json

    from std_msgs.msg import String
    from usv_sim.record.bag import read_bag

    node, executor, env = ros
    dt_ns, ticks, late_s = 100_000_000, 20, 1.5
    status_pub = node.create_publisher(String, '/sim/status', qos.LATCHED)
    odom_pub = node.create_publisher(Odometry, '/usv_1/odom', qos.TICK)
    cmd_pub = node.create_publisher(TwistStamped, '/usv_1/cmd_vel', qos.TICK)
    clock_pub = node.create_publisher(Clock, '/clock', qos.CLOCK)
    bag = tmp_path / 'bag-late-answer'
    rec = start(['recorder_node', '--ros-args', '-p', f'output:={bag}'], env,
                tmp_path / 'rec.log')
    pubs = (status_pub, odom_pub, cmd_pub, clock_pub)
    assert spin_for(executor, 30, lambda: all(p.get_subscription_count() > 0 for p in pubs))

    def status(state, **extra):
        status_pub.publish(String(data=json.dumps(dict(state=state, start_ns=0, usv_ids=[1],
                                                        ticks=ticks, **extra))))

    def command(k):
        msg = TwistStamped()
        msg.header.stamp = convert.ns_to_time(k * dt_ns)
        msg.twist.linear.x = float(k + 1)
        cmd_pub.publish(msg)

    status('running')
    for k in range(ticks):
        clock_pub.publish(Clock(clock=convert.ns_to_time(k * dt_ns)))
        odom_pub.publish(convert.state_to_odometry(UsvState(float(k), 0.0, 0.0,
                                                            stamp_ns=k * dt_ns), 1))
        if k < ticks - 2:
            command(k)
        spin_for(executor, 0.01)
    # The simulator applied the answer to tick ticks - 2 (it says so), then ended the run.
    status('done', answered_ns={'1': (ticks - 2) * dt_ns})
    spin_for(executor, late_s)
    command(ticks - 2)  # the recorder's copy, late
    assert rec.wait(timeout=60) == 0
    kept = [m.msg.twist.linear.x for m in read_bag(str(bag)) if m.topic == '/usv_1/cmd_vel']
    assert kept == [float(k + 1) for k in range(ticks - 1)]
