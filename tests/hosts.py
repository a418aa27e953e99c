"""
Hosts of their own for the multi-host tests: one network namespace per host, veth pairs joined by
a kernel bridge, or by the userspace radio-link emulator of :mod:`linkem` where links are to be
impaired, addresses of the test's own; the nodes started inside them with DDS discovery over that
network (not localhost-only, not shared memory).
"""

import os
import shutil
import subprocess
import sys
import uuid

from conftest import ROOT
from linkem import Switch


def sh(*args, check=True):
    return subprocess.run(list(args), capture_output=True, text=True, check=check)


def netns_available():
    if os.geteuid() != 0 or shutil.which('ip') is None:
        return 'needs root and iproute2 (ip netns)'
    name = f'usvprobe{uuid.uuid4().hex[:6]}'
    probe = sh('ip', 'netns', 'add', name, check=False)
    if probe.returncode != 0:
        return f'ip netns add failed: {probe.stderr.strip()}'
    sh('ip', 'netns', 'del', name, check=False)
    return None


class Hosts:
    """
    One namespace per host on 10.211.<k>.0/24 of the test's own, joined by a kernel bridge, or
    with ``emulated=True`` by a :class:`linkem.Switch` (``self.switch``) whose links can be
    impaired; :meth:`link` takes a host's link down and up (an outage).
    """

    def __init__(self, names, subnet, emulated=False, seed=0):
        self.tag = uuid.uuid4().hex[:5]
        self.bridge = None if emulated else f'ub{self.tag}'
        self.subnet = subnet
        self.seed = seed
        self.ns = {n: f'u{self.tag}{n}' for n in names}
        self.addr = {}
        self.ports = {}
        self.switch = None

    def __enter__(self):
        try:
            return self._make()
        except BaseException:
            self.__exit__()
            raise

    def _make(self):
        if self.bridge:
            sh('ip', 'link', 'add', self.bridge, 'type', 'bridge')
            sh('ip', 'link', 'set', self.bridge, 'up')
        for k, (name, ns) in enumerate(self.ns.items(), start=2):
            host_if, ns_if = f'v{self.tag}{k}a', f'v{self.tag}{k}b'
            sh('ip', 'netns', 'add', ns)
            sh('ip', 'link', 'add', host_if, 'type', 'veth', 'peer', 'name', ns_if)
            self.ports[name] = host_if
            if self.bridge:
                sh('ip', 'link', 'set', host_if, 'master', self.bridge)
                sh('ip', 'link', 'set', host_if, 'up')
            else:
                sh('ip', 'link', 'set', host_if, 'up', 'promisc', 'on')
            sh('ip', 'link', 'set', ns_if, 'netns', ns)
            addr = f'{self.subnet}.{k}'
            sh('ip', 'netns', 'exec', ns, 'ip', 'addr', 'add', f'{addr}/24', 'dev', ns_if)
            sh('ip', 'netns', 'exec', ns, 'ip', 'link', 'set', ns_if, 'up', 'multicast', 'on')
            sh('ip', 'netns', 'exec', ns, 'ip', 'link', 'set', 'lo', 'up')
            # DDS discovery is multicast: route it over the test network.
            sh('ip', 'netns', 'exec', ns, 'ip', 'route', 'add', '224.0.0.0/4', 'dev', ns_if)
            self.addr[name] = addr
        if not self.bridge:
            self.switch = Switch(self.ports, seed=self.seed).start()
        return self

    def __exit__(self, *exc):
        for ns in self.ns.values():
            for pid in sh('ip', 'netns', 'pids', ns, check=False).stdout.split():
                subprocess.run(['kill', '-9', pid], capture_output=True)
        if self.switch is not None:
            self.switch.close()
        for ns in self.ns.values():
            sh('ip', 'netns', 'del', ns, check=False)
        for host_if in self.ports.values():
            sh('ip', 'link', 'del', host_if, check=False)
        if self.bridge:
            sh('ip', 'link', 'del', self.bridge, check=False)

    def link(self, name, up):
        """Take ``name``'s link down or up (``ip link set``, on its switch end)."""
        sh('ip', 'link', 'set', self.ports[name], 'up' if up else 'down')

    def run(self, name, cmd, env, log):
        return subprocess.Popen(['ip', 'netns', 'exec', self.ns[name]] + cmd, env=env,
                                stdout=open(log, 'w'), stderr=subprocess.STDOUT, cwd=ROOT)


def network_env(env):
    """Return ``env`` with DDS discovery over the test network (UDP, the subnet, no peers)."""
    env = dict(env, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET', FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    env.pop('ROS_STATIC_PEERS', None)
    for name in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE'):
        env.pop(name, None)  # the loopback-only profile of scripts/transport.sh
    return env


class TeamRun:
    """What a team run across hosts left: the simulator's log, the bag, its final status."""

    def __init__(self, sim_log, bag, status, wall_s):
        self.sim_log = sim_log
        self.bag = bag
        self.status = status
        self.wall_s = wall_s

    def rtf(self):
        """Return the run's real-time factor: sim seconds per wall second of the loop."""
        return (self.status['ticks'] - 1) * self.status['dt_s'] / self.status['loop_wall_s']


def run_team(hosts, env, tmp_path, params, ids, sim_args=(), during=None, timeout=300):
    """
    Run the recorder, the planner and the simulator on host ``base`` and each guidance node on
    host ``usv<i>``, with the parameter files of ``usv-params`` in ``params``; call
    ``during(clock)`` while the run goes (``clock()``: the latest sim time [s] seen on the base
    station, read from /clock by a listener of its own); return a :class:`TeamRun`.
    """
    import json
    import time

    from usv_sim.record.bag import read_bag

    bag = tmp_path / 'bag'
    procs = [hosts.run('base', ['recorder_node', '--ros-args', '-p', f'output:={bag}',
                                '-p', 'use_sim_time:=true'], env, tmp_path / 'rec.log'),
             hosts.run('base', ['planner_node', '--ros-args', '--params-file',
                                str(params / 'planner.yaml')], env, tmp_path / 'planner.log')]
    for i in ids:
        procs.append(hosts.run(f'usv{i}', ['guidance_node', '--ros-args', '-r',
                                           f'__ns:=/usv_{i}', '--params-file',
                                           str(params / f'guidance_{i}.yaml')], env,
                               tmp_path / f'guidance_{i}.log'))
    watcher = None
    if during is not None:
        watcher = subprocess.Popen(['ip', 'netns', 'exec', hosts.ns['base'], sys.executable, '-u',
                                    os.path.join(ROOT, 'tests', 'clock_watch.py')], env=env,
                                   stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    sim_log = tmp_path / 'sim.log'
    t0 = time.monotonic()
    sim = hosts.run('base', ['sim_node', '--ros-args', '--params-file',
                             str(params / 'sim.yaml'), '-p', 'wait_for_recorder:=true',
                             *sim_args], env, sim_log)
    try:
        if during is not None:
            during(_ClockReader(watcher))
        assert sim.wait(timeout=timeout) == 0, open(sim_log).read()[-2000:]
        wall = time.monotonic() - t0
        assert procs[0].wait(timeout=30) == 0  # the recorder closes the bag itself
    finally:
        for p in procs + [sim] + ([watcher] if watcher else []):
            if p.poll() is None:
                p.send_signal(2)
        time.sleep(1.0)
    status = [json.loads(m.msg.data) for m in read_bag(str(bag), ['/sim/status'])][-1]
    return TeamRun(open(sim_log).read(), str(bag), status, wall)


class _ClockReader:
    """The sim time since tick 0 [s] printed by tests/clock_watch.py, read as it comes."""

    def __init__(self, proc):
        self.proc = proc
        self.t = -1.0

    def wait_until(self, t_s, timeout_s=120.0):
        """Block until sim time ``t_s`` [s] was seen; return False on timeout or end."""
        import time

        end = time.monotonic() + timeout_s
        while self.t < t_s and time.monotonic() < end:
            line = self.proc.stdout.readline()
            if not line:
                return False
            self.t = float(line)
        return self.t >= t_s
