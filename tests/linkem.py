"""
A radio-link emulator for the multi-host tests: a userspace Ethernet switch between the veth
ends of the test's network namespaces, with netem's impairments per link.

Why not ``tc qdisc ... netem``: the kernel of this machine (and of CI) has no ``sch_netem``
("Specified qdisc kind is unknown"); :func:`netem_available` says so where it is asked. This
switch gives the same model in userspace, with stdlib sockets only: each host's link has a loss
probability, a delay and a jitter (uniform in delay +- jitter, independent per frame, so frames
may be reordered, as with netem's default), applied to every frame that crosses it, in both
directions (a frame from a vessel to the base station crosses the vessel's link and the base
station's link). A frame flooded to several hosts (multicast discovery, broadcast ARP) is lost
on the sender's link once, then on each receiver's link independently, as a radio broadcast is.
Outages are real link state: ``ip link set <switch end> down`` (the namespace's end then has no
carrier, as when a radio loses its peer), and the switch drops what it cannot send.

A veth leaves the UDP checksum of a local datagram to "hardware" (checksum offload), which a
switch in userspace does not have, and there is no ethtool here to turn that off: the switch
zeroes the UDP checksum of every IPv4 datagram's first fragment instead, which IPv4 allows
(RFC 768: zero means no checksum) and which the receiving kernel accepts.

Loss applies to IP frames only; address resolution (ARP) is delayed but never lost. Chosen so:
a lost ARP reply makes the kernel queue the datagrams to that host for its 1 s retry and more
(seen here: 1-5 s stalls of every topic at once, while DDS repaired its own losses in
milliseconds), which measures the kernel's neighbour cache, not the DDS stack; a fielded radio
network would pin its few neighbours (static ARP) for the same reason.

The switch learns source MAC addresses (unicast goes to one port, unknown and group addresses
are flooded), and it is seeded: the loss draws and jitter are reproducible for a given frame
sequence (the frame sequence itself depends on the DDS stack's timing).
"""

import dataclasses
import heapq
import os
import random
import select
import socket
import subprocess
import threading
import time
from typing import Dict, List, Optional, Tuple

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4


def netem_available() -> Optional[str]:
    """Return None if ``tc qdisc ... netem`` works here, else why not (the tc error)."""
    tag = f'nt{os.getpid() % 100000}'
    add = subprocess.run(['ip', 'link', 'add', f'{tag}a', 'type', 'veth', 'peer', 'name',
                          f'{tag}b'], capture_output=True, text=True)
    if add.returncode != 0:
        return add.stderr.strip()
    try:
        tc = subprocess.run(['tc', 'qdisc', 'add', 'dev', f'{tag}a', 'root', 'netem', 'loss',
                             '1%'], capture_output=True, text=True)
        return None if tc.returncode == 0 else tc.stderr.strip()
    finally:
        subprocess.run(['ip', 'link', 'del', f'{tag}a'], capture_output=True)


def without_udp_checksum(frame: bytes) -> bytes:
    """Return an Ethernet frame with its IPv4 UDP checksum zeroed (first fragments only)."""
    if len(frame) < 42 or frame[12:14] != b'\x08\x00' or frame[23] != 17:
        return frame
    if int.from_bytes(frame[20:22], 'big') & 0x1FFF:
        return frame  # a later fragment: no UDP header in it
    at = 14 + (frame[14] & 0x0F) * 4 + 6
    return frame[:at] + b'\x00\x00' + frame[at + 2:]


@dataclasses.dataclass
class Impairment:
    """One link's impairment: loss probability [0, 1], delay [s], jitter [s] (uniform +-)."""

    loss: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0

    def __post_init__(self) -> None:
        """Refuse what netem would refuse."""
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError(f'loss must be in [0, 1], got {self.loss}')
        if self.delay_s < 0.0 or self.jitter_s < 0.0 or self.jitter_s > self.delay_s:
            raise ValueError(f'need 0 <= jitter_s <= delay_s, got {self.delay_s}, '
                             f'{self.jitter_s}')


@dataclasses.dataclass
class LinkCounts:
    """Frames of one link: sent into it by its host, lost on it, delivered out of it."""

    from_host: int = 0
    lost: int = 0
    to_host: int = 0
    unsendable: int = 0


class Switch:
    """See the module docstring. ``ports``: host name -> switch-side interface name."""

    def __init__(self, ports: Dict[str, str], seed: int = 0) -> None:
        """Open a raw socket on each switch-side interface (root needed)."""
        self.ports = dict(ports)
        self.impairment: Dict[str, Impairment] = {n: Impairment() for n in ports}
        self.counts: Dict[str, LinkCounts] = {n: LinkCounts() for n in ports}
        self._rng = random.Random(seed)
        self._socks: Dict[str, socket.socket] = {}
        for name, ifname in ports.items():
            s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
            s.bind((ifname, 0))
            s.setblocking(False)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
            self._socks[name] = s
        self._by_fd = {s.fileno(): n for n, s in self._socks.items()}
        self._mac: Dict[bytes, str] = {}
        self._queue: List[Tuple[float, int, str, bytes]] = []
        self._seq = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name='linkem', daemon=True)

    def set(self, host: str, loss: float = 0.0, delay_s: float = 0.0,
            jitter_s: float = 0.0) -> None:
        """Impair ``host``'s link from now on (netem's ``loss``, ``delay``, jitter)."""
        imp = Impairment(loss, delay_s, jitter_s)
        with self._lock:
            self.impairment[host] = imp

    def start(self) -> 'Switch':
        """Start forwarding in a thread of this process."""
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop forwarding and close the sockets."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        for s in self._socks.values():
            s.close()

    def __enter__(self) -> 'Switch':
        """Start the switch."""
        return self.start()

    def __exit__(self, *exc) -> None:
        """Stop the switch."""
        self.close()

    def _crosses(self, host: str, ip: bool) -> Optional[float]:
        """Draw one crossing of ``host``'s link: its delay [s], or None if the frame is lost."""
        imp = self.impairment[host]
        if ip and imp.loss and self._rng.random() < imp.loss:
            self.counts[host].lost += 1
            return None
        if imp.jitter_s:
            return imp.delay_s + self._rng.uniform(-imp.jitter_s, imp.jitter_s)
        return imp.delay_s

    def _forward(self, src: str, frame: bytes, now: float) -> None:
        self.counts[src].from_host += 1
        frame = without_udp_checksum(frame)
        dst_mac, src_mac = frame[:6], frame[6:12]
        self._mac[src_mac] = src
        ip = frame[12:14] == b'\x08\x00'
        with self._lock:
            out = self._crosses(src, ip)
            if out is None:
                return
            known = self._mac.get(dst_mac) if not dst_mac[0] & 1 else None
            for dst in ([known] if known is not None else self.ports):
                if dst == src:
                    continue
                into = self._crosses(dst, ip)
                if into is None:
                    continue
                self._seq += 1
                heapq.heappush(self._queue, (now + out + into, self._seq, dst, frame))

    def _send_due(self, now: float) -> Optional[float]:
        """Send every frame due by ``now``; return the wait until the next one [s]."""
        while self._queue and self._queue[0][0] <= now:
            _, _, dst, frame = heapq.heappop(self._queue)
            try:
                self._socks[dst].send(frame)
                self.counts[dst].to_host += 1
            except OSError:
                # The link is down (an outage) or its queue is full: the frame is gone.
                self.counts[dst].unsendable += 1
        return self._queue[0][0] - now if self._queue else None

    def _loop(self) -> None:
        poll = select.epoll()
        for fd in self._by_fd:
            poll.register(fd, select.EPOLLIN)
        try:
            while not self._stop.is_set():
                wait = self._send_due(time.monotonic())
                timeout = 0.05 if wait is None else min(0.05, max(wait, 0.0))
                for fd, _ in poll.poll(timeout):
                    src = self._by_fd[fd]
                    sock = self._socks[src]
                    while True:
                        try:
                            frame, addr = sock.recvfrom(65536)
                        except (BlockingIOError, InterruptedError):
                            break
                        except OSError:
                            break  # the link is down
                        if addr[2] == PACKET_OUTGOING:
                            continue  # what this switch itself sent out of the port
                        self._forward(src, frame, time.monotonic())
        finally:
            poll.close()
