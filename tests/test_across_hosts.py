"""
The team across hosts: the simulator and every guidance node in a network namespace of its
own (veth pairs to a bridge, addresses of the test's own), DDS discovery over that network
(not localhost-only, not shared memory), s1_n3 EAW in lockstep: the same metrics as a
single-host run. Skipped, saying why, where network namespaces cannot be made.
"""

import os
import shutil
import subprocess
import time
import uuid

import pytest

from conftest import analyze_json, batch_row, ROOT, short_scenario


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
    """A bridge and one namespace per host, 10.211.<k>.0/24 of the test's own."""

    def __init__(self, names, subnet):
        self.tag = uuid.uuid4().hex[:5]
        self.bridge = f'ub{self.tag}'
        self.subnet = subnet
        self.ns = {n: f'u{self.tag}{n}' for n in names}
        self.addr = {}

    def __enter__(self):
        sh('ip', 'link', 'add', self.bridge, 'type', 'bridge')
        sh('ip', 'link', 'set', self.bridge, 'up')
        for k, (name, ns) in enumerate(self.ns.items(), start=2):
            host_if, ns_if = f'v{self.tag}{k}a', f'v{self.tag}{k}b'
            sh('ip', 'netns', 'add', ns)
            sh('ip', 'link', 'add', host_if, 'type', 'veth', 'peer', 'name', ns_if)
            sh('ip', 'link', 'set', host_if, 'master', self.bridge)
            sh('ip', 'link', 'set', host_if, 'up')
            sh('ip', 'link', 'set', ns_if, 'netns', ns)
            addr = f'{self.subnet}.{k}'
            sh('ip', 'netns', 'exec', ns, 'ip', 'addr', 'add', f'{addr}/24', 'dev', ns_if)
            sh('ip', 'netns', 'exec', ns, 'ip', 'link', 'set', ns_if, 'up', 'multicast', 'on')
            sh('ip', 'netns', 'exec', ns, 'ip', 'link', 'set', 'lo', 'up')
            # DDS discovery is multicast: route it over the test network.
            sh('ip', 'netns', 'exec', ns, 'ip', 'route', 'add', '224.0.0.0/4', 'dev', ns_if)
            self.addr[name] = addr
        return self

    def __exit__(self, *exc):
        for ns in self.ns.values():
            for pid in sh('ip', 'netns', 'pids', ns, check=False).stdout.split():
                subprocess.run(['kill', '-9', pid], capture_output=True)
            sh('ip', 'netns', 'del', ns, check=False)
        sh('ip', 'link', 'del', self.bridge, check=False)

    def run(self, name, cmd, env, log):
        return subprocess.Popen(['ip', 'netns', 'exec', self.ns[name]] + cmd, env=env,
                                stdout=open(log, 'w'), stderr=subprocess.STDOUT, cwd=ROOT)


def test_s1_n3_eaw_across_network_namespaces(tmp_path, ros_env):
    why = netns_available()
    if why:
        pytest.skip(f'network namespaces cannot be made here: {why}')
    scenario = short_scenario(tmp_path, duration_s=80.0)
    params = tmp_path / 'params'
    ids = sh('usv-params', scenario, '--out', str(params), '--method', 'eaw').stdout.split()
    env = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET', FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    env.pop('ROS_STATIC_PEERS', None)
    bag = tmp_path / 'bag'
    procs = []
    with Hosts(['base'] + [f'usv{i}' for i in ids],
               f'10.211.{int(ros_env["ROS_DOMAIN_ID"])}') as hosts:
        procs.append(hosts.run('base', ['recorder_node', '--ros-args', '-p', f'output:={bag}',
                                        '-p', 'use_sim_time:=true'], env, tmp_path / 'rec.log'))
        procs.append(hosts.run('base', ['planner_node', '--ros-args', '--params-file',
                                        str(params / 'planner.yaml')], env,
                               tmp_path / 'planner.log'))
        for i in ids:
            procs.append(hosts.run(f'usv{i}', ['guidance_node', '--ros-args', '-r',
                                               f'__ns:=/usv_{i}', '--params-file',
                                               str(params / f'guidance_{i}.yaml')], env,
                                   tmp_path / f'guidance_{i}.log'))
        sim = hosts.run('base', ['sim_node', '--ros-args', '--params-file',
                                 str(params / 'sim.yaml'), '-p', 'wait_for_recorder:=true'],
                        env, tmp_path / 'sim.log')
        try:
            assert sim.wait(timeout=240) == 0, open(tmp_path / 'sim.log').read()[-2000:]
            assert procs[0].wait(timeout=30) == 0  # the recorder closes the bag itself
        finally:
            for p in procs + [sim]:
                if p.poll() is None:
                    p.send_signal(2)
            time.sleep(1.0)
    sim_log = open(tmp_path / 'sim.log').read()
    assert "failsafe ticks: {1: 0, 2: 0, 3: 0}" in sim_log
    row = analyze_json(str(bag), env)
    expected = batch_row(scenario, 'eaw')
    assert row == {k: (None if isinstance(v, float) and v != v else v)
                   for k, v in expected.items()}
