#!/usr/bin/env python3
"""
Benchmark: the ROS graph in lockstep, ``scripts/demo.sh s1_n6 eaw`` and ``s1_n3 eaw``.

For each: the run loop's wall time (tick 0 to the end, as the simulator measures it) and its
real-time factor (sim seconds / wall seconds), the whole command's wall time (set-up, node
start-up and discovery, analysis included), and whether the bag lost a message (every tick's
clock, odometry, detections and applied command present). Not a test: it measures and prints.
Last line: ``graph_rtf_s1_n6=<value>``.
"""

import json
import os
import subprocess
import tempfile
import time

from usv_sim.record.bag import read_bag

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def one(scenario: str) -> float:
    bag = os.path.join(tempfile.mkdtemp(prefix='bench-graph-'), 'bag')
    t0 = time.perf_counter()
    subprocess.run(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), scenario, 'eaw'],
                   env=dict(os.environ, USV_BAG=bag), check=True, stdout=subprocess.DEVNULL,
                   cwd=ROOT)
    total = time.perf_counter() - t0
    counts, status = {}, None
    for m in read_bag(bag):
        counts[m.topic] = counts.get(m.topic, 0) + 1
        if m.topic == '/sim/status':
            status = json.loads(m.msg.data)
    ticks = status['ticks']
    expected = {'/clock': ticks}
    for i in status['usv_ids']:
        expected.update({f'/usv_{i}/odom': ticks, f'/usv_{i}/detections': ticks,
                         f'/usv_{i}/cmd_applied': ticks - 1})
    lost = sum(max(0, n - counts.get(t, 0)) for t, n in expected.items())
    sim_s = (ticks - 1) * 0.1
    rtf = sim_s / status['loop_wall_s']
    print(f'{scenario}: {ticks} ticks = {sim_s:.1f} s sim in {status["loop_wall_s"]:.2f} s '
          f'wall: real-time factor {rtf:.2f}; whole demo.sh {total:.1f} s; '
          f'messages lost {lost}')
    return rtf


def main() -> None:
    rtf3 = one('s1_n3')
    rtf6 = one('s1_n6')
    print(f'goal: s1_n6 at a real-time factor >= 10 (dt = 0.1 s): {rtf6:.2f}; s1_n3 {rtf3:.2f}')
    print(f'graph_rtf_s1_n6={rtf6:.2f}')


if __name__ == '__main__':
    main()
