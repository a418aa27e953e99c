#!/usr/bin/env python3
"""
Benchmark: what the live bridge costs the graph (``USV_LIVE=1 scripts/demo.sh``).

``s1_n3 eaw`` in lockstep (as fast as the graph goes) three ways: without the bridge, with the
bridge and no viewer connected, and with the bridge and a client subscribed to every topic (a
Foxglove WebSocket protocol client that reads everything, as a viewer does); then paced at a
real-time factor of 4 with that client, to see the pace held. The real-time factor is the
simulator's own (sim seconds / wall seconds from tick 0 to the end). Not a test: it measures
and prints. Last line: ``live_bridge_rtf_without=.. with_client=.. cost_pct=..``.
"""

import json
import os
import subprocess
import sys
import tempfile
import threading

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'tests'))

from foxglove_ws import LiveClient  # noqa: E402
from usv_sim.record.bag import read_bag  # noqa: E402

PORT = 8797


def one(label: str, live: bool, client: bool, lockstep: bool = True, rtf: float = 4.0) -> float:
    """Run the demo once; return the simulator's real-time factor."""
    bag = os.path.join(tempfile.mkdtemp(prefix='bench-live-'), 'bag')
    env = dict(os.environ, USV_BAG=bag, USV_LOCKSTEP='true' if lockstep else 'false',
               USV_RTF=str(rtf))
    if live:
        env.update(USV_LIVE='1', USV_LIVE_PORT=str(PORT))
    received = []

    def listen():
        c = LiveClient(f'ws://127.0.0.1:{PORT}', connect_timeout_s=120)
        while not c.closed:
            c.run(1.0)
        received.append(len(c.messages))

    reader = threading.Thread(target=listen, daemon=True) if client else None
    if reader:
        reader.start()
    subprocess.run(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), 's1_n3', 'eaw'], env=env,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    if reader:
        reader.join(timeout=30)
    status = next(json.loads(m.msg.data) for m in read_bag(bag, ['/sim/status'])
                  if json.loads(m.msg.data)['state'] == 'done')
    sim_s = (status['ticks'] - 1) * 0.1
    value = sim_s / status['loop_wall_s']
    extra = f'; the client received {received[0]} messages' if received else ''
    print(f'{label}: {status["ticks"]} ticks in {status["loop_wall_s"]:.2f} s wall, '
          f'real-time factor {value:.2f}{extra}', flush=True)
    return value


def main() -> None:
    without = one('lockstep, no bridge', live=False, client=False)
    idle = one('lockstep, bridge, no client', live=True, client=False)
    full = one('lockstep, bridge, a client on every topic', live=True, client=True)
    paced = one('paced at 4, bridge, a client on every topic', live=True, client=True,
                lockstep=False)
    cost = 100.0 * (1.0 - full / without)
    print(f'bridge with no client: {100.0 * (1.0 - idle / without):.1f} % slower; with a '
          f'client on every topic: {cost:.1f} % slower; paced at 4 it holds {paced:.2f} '
          f'({os.cpu_count()} cores)')
    print(f'live_bridge_rtf_without={without:.2f} with_client={full:.2f} cost_pct={cost:.1f}')


if __name__ == '__main__':
    main()
