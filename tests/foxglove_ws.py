"""
A minimal Foxglove WebSocket protocol client for the live-bridge tests and benchmark.

Subprotocol ``foxglove.sdk.v1`` (what the Foxglove SDK server speaks; Lichtblick offers it too).
It subscribes to every channel as it is advertised and keeps each message's raw payload (the
CDR bytes) with its channel's topic and log time, and the server's time broadcasts.
"""

import json
import struct
import time
from typing import Dict, List, Optional, Tuple

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = 'foxglove.sdk.v1'
OP_MESSAGE_DATA, OP_TIME = 0x01, 0x02


class LiveClient:
    """Connects (retrying until ``connect_timeout_s``) and records what the server sends."""

    def __init__(self, url: str, connect_timeout_s: float = 30.0) -> None:
        deadline = time.monotonic() + connect_timeout_s
        while True:
            try:
                self.ws = connect(url, subprotocols=[SUBPROTOCOL], max_size=None,
                                  open_timeout=5).__enter__()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        self.server_info: Optional[dict] = None
        self.channels: Dict[int, dict] = {}
        self.messages: List[Tuple[str, int, bytes]] = []
        self.times: List[int] = []
        self.statuses: List[str] = []
        self.closed = False

    def _subscribe(self, ids) -> None:
        self.ws.send(json.dumps({'op': 'subscribe',
                                 'subscriptions': [{'id': i, 'channelId': i} for i in ids]}))

    def run(self, seconds: float, until_topic_count: Optional[Dict[str, int]] = None) -> None:
        """Receive for ``seconds`` (or until each topic of ``until_topic_count`` has that many)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not self.closed:
            try:
                m = self.ws.recv(timeout=max(0.05, end - time.monotonic()))
            except TimeoutError:
                break
            except ConnectionClosed:
                self.closed = True  # the server stopped (the run is over)
                break
            if isinstance(m, str):
                d = json.loads(m)
                if d['op'] == 'serverInfo':
                    self.server_info = d
                elif d['op'] == 'advertise':
                    for c in d['channels']:
                        self.channels[c['id']] = c
                    self._subscribe([c['id'] for c in d['channels']])
                elif d['op'] == 'status':
                    self.statuses.append(d['message'])
                    if d['message'].startswith('Unknown channel ID: '):
                        # Subscribed as it was advertised, before the server took it: again.
                        time.sleep(0.1)
                        self._subscribe([int(d['message'].rsplit(' ', 1)[1])])
            elif m[0] == OP_MESSAGE_DATA:
                sid, log_time = struct.unpack_from('<IQ', m, 1)
                self.messages.append((self.channels[sid]['topic'], log_time, bytes(m[13:])))
            elif m[0] == OP_TIME:
                self.times.append(struct.unpack_from('<Q', m, 1)[0])
            if until_topic_count and all(
                    sum(1 for t, _, _ in self.messages if t == topic) >= n
                    for topic, n in until_topic_count.items()):
                break

    def close(self) -> None:
        """Close the connection."""
        self.ws.__exit__(None, None, None)
