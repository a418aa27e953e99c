"""
``recorder_node``: records every topic of the graph into one rosbag2 MCAP bag.

It discovers topics as they appear (every ``discovery_period_s``), subscribes to each as serialized
messages (``raw=True``: the CDR bytes, no decoding) with a QoS matched to the publishers'
(transient local where they offer it: the latched map and path, and the last 100 ticks of every
per-tick topic, so a writer it matched late loses it nothing), and writes them through
:class:`usv_sim.bag.BagWriter`. Log and publish times are sim-time nanoseconds: a message's own
header stamp where it has one, else the latest ``/clock``, and never before the run's start (tick
0, from the simulator's status or first /clock: latched and headerless messages wait for it),
so the bag spans the run and not the decades since a clock that had not started. From the odometry
of each tick it adds one ``/tf`` message (tf2_msgs/TFMessage holding every transform of the tick,
map -> usv_<i>/base_link and obstacle_<k>, encoded with rosbags' Jazzy typestore since tf2_msgs
does not install here for rclpy; see :class:`usv_sim.bag.TfBatcher`), so the bag replays with the
whole frame tree on any Jazzy machine, after any seek. A message byte for byte equal to the one
before it on its topic (a lockstep tick the simulator sent again, a guidance node's repeated
answer to it) is written once; the log says how many were.

It closes the bag properly (last chunk, summary, index, metadata) when the simulator reports
``done`` on ``sim/status``, every tick's odometry is in and, of every USV, the command (and its
diagnostics) answering the newest tick the simulator heard it answer (``answered_ns`` in the
status; at most :data:`DONE_WAIT_S` of wall time), and on SIGINT or SIGTERM; chunks are closed
every ``flush_period_s``, so a SIGKILL loses at most about that much. Waiting for the answers
matters on a lossy link: the simulator and the recorder get their copies of a vessel's command
in datagrams of their own, so the recorder's copy may still be under repair (a heartbeat and a
round trip, 0.5 s and more at 200 ms each way) when the simulator publishes the last tick;
closing on the odometry alone (local, at once) lost that command. Parameters:
``output`` (bag folder, must not exist; default ``bags/run-<time>``), ``discovery_period_s``,
``flush_period_s``, ``stop_on_done``.

At close it writes the run into the bag's metadata (rosbag2 ``custom_data``, in
``metadata.yaml`` and the MCAP file): ``usv.start_time`` (the date of tick 0), ``usv.scenario``,
``usv.method``, ``usv.trial``, ``usv.seed`` and the other keys of :data:`RUN_KEYS`, from the
simulator's latest ``sim/status``.
"""

import json
import os
import signal
import sys
import time
from typing import Dict, List, Optional, Tuple

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from usv_msgs_py import names
from usv_msgs_py.ros import qos
from usv_msgs_py.ros.discovery import RawTopics, TopicInfo
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare
from usv_sim.bag import (BagWriter, header_stamp_ns, odometry_tf_frame, qos_of, tf_message,
                         TfBatcher, TYPESTORE)

_WALL = Clock(clock_type=ClockType.STEADY_TIME)


HOLD_S = 2.0
"""Longest wall time messages wait for the run's start before they are written anyway [s]."""
DONE_WAIT_S = 10.0
"""Longest wall time after ``done`` the recorder waits for the run's last messages [s] (a repair
under 20 % loss takes well under 2 s; a node killed between its answer and its diagnostics
never sends them, and the bag then closes with a warning naming them)."""
LINGER_S = 0.3
"""Wall time after the last expected message, for the guidance nodes' answers to the last tick."""


class RecorderNode(Node):
    """See the module docstring."""

    def __init__(self) -> None:
        """Open the bag and start discovering topics."""
        super().__init__('recorder_node')
        default = os.path.join('bags', time.strftime('run-%Y%m%d-%H%M%S-') + str(os.getpid()))
        self.output = declare(self, 'output', default, 'bag folder to create (must not exist)')
        self.discovery_period_s = declare(self, 'discovery_period_s', 0.1,
                                          'wall period of topic discovery [s]', 0.01, 60.0)
        flush = declare(self, 'flush_period_s', 0.5,
                        'longest wall time a message waits in memory [s]', 0.01, 60.0)
        self.stop_on_done = declare(self, 'stop_on_done', True,
                                    'close and exit when the simulator reports done')
        parent = os.path.dirname(os.path.abspath(self.output))
        os.makedirs(parent, exist_ok=True)
        self.bag = BagWriter(self.output, flush)
        self._tf = TfBatcher()
        self._pending: List[Tuple[str, bytes]] = []
        self._last: Dict[str, bytes] = {}
        self._durable: set = set()
        self._held_since: Optional[float] = None
        self.repeats = 0
        self._held: List[Tuple[str, bytes]] = []
        self._subs: Dict[str, object] = {}
        self._clock_ns = 0
        self._odom_counts: Dict[str, int] = {}
        self._newest: Dict[str, int] = {}
        self._done: Optional[dict] = None
        self._status: Optional[dict] = None
        self._start_ns: Optional[int] = None
        self._done_wall = None
        self.finished = False
        self.topics = RawTopics(self, self._on_topic, self._on_message,
                                self.discovery_period_s)
        self.create_timer(0.02, self._drain, clock=_WALL)
        self.get_logger().info(f'recording to {self.bag.mcap_path}')

    def _on_topic(self, info: TopicInfo) -> bool:
        if info.msgtype not in TYPESTORE.types:
            self.get_logger().warning(f'{info.topic}: type {info.msgtype} unknown to the '
                                      'typestore, not recorded', once=True)
            return False
        self.bag.add_topic(info.topic, info.msgtype,
                           [qos_of(info.reliable, info.durable, info.depth)])
        if info.durable:
            self._durable.add(info.topic)
        return True

    # The callback stores; the drain timer writes.
    def _on_message(self, topic: str, data: bytes) -> None:
        if self._last.get(topic) == data:
            # The same bytes again on a topic: the simulator sending a waiting tick again, a
            # guidance node answering it again (same stamp, same content). Written once.
            self.repeats += 1
            return
        self._last[topic] = data
        self._pending.append((topic, data))

    def _drain(self) -> None:
        pending, self._pending = self._pending, []
        if self._start_ns is None and not self._find_start(self._held + pending):
            # Before the run's start is known (the simulator's latched status or its first
            # /clock), what has no time of its own yet is held: messages of durable topics (the
            # latched map and path, stamped by a clock that had not started; ticks a writer
            # kept for a late reader) and messages without a header (markers), which would be
            # logged at the latest /clock, still 0. Stamped messages are written at once. On a
            # graph without our simulator the start never comes: after HOLD_S of wall time
            # the held messages are written with the time there is.
            now = time.monotonic()
            stamped = []
            for t, d in pending:
                if t in self._durable or header_stamp_ns(self.bag.types[t], d) is None:
                    self._held.append((t, d))
                else:
                    stamped.append((t, d))
            if self._held and self._held_since is None:
                self._held_since = now
            pending = stamped
            if self._held_since is not None and now - self._held_since > HOLD_S:
                pending, self._held = self._held + pending, []
        else:
            pending, self._held = self._held + pending, []
        for topic, data in pending:
            self._write(topic, data)
        if self._done is not None and self.stop_on_done:
            self._maybe_finish()

    def _find_start(self, messages: List[Tuple[str, bytes]]) -> bool:
        """Learn the run's start [ns] from a sim status or a /clock among ``messages``."""
        for topic, data in messages:
            msgtype = self.bag.types[topic]
            if topic == '/' + names.TOPIC_SIM_STATUS:
                status = json.loads(TYPESTORE.deserialize_cdr(data, msgtype).data)
                if 'start_ns' in status:
                    self._start_ns = int(status['start_ns'])
            elif msgtype == 'rosgraph_msgs/msg/Clock':
                self._start_ns = header_stamp_ns(msgtype, data)
            if self._start_ns is not None:
                self._clock_ns = max(self._clock_ns, self._start_ns)
                return True
        return False

    def _write(self, topic: str, data: bytes) -> None:
        msgtype = self.bag.types[topic]
        stamp = header_stamp_ns(msgtype, data)
        if msgtype == 'rosgraph_msgs/msg/Clock' and stamp is not None:
            self._clock_ns = max(self._clock_ns, stamp)
        if stamp is None:
            stamp = self._clock_ns
        if self._start_ns is not None:
            # What was published before tick 0 (the planner's latched map and path, stamped
            # by a clock that had not started) is logged at tick 0: the bag starts with the run.
            stamp = max(stamp, self._start_ns)
        self.bag.write(topic, stamp, data)
        self._newest[topic] = max(stamp, self._newest.get(topic, stamp))
        if msgtype == 'nav_msgs/msg/Odometry':
            self._odom_counts[topic] = self._odom_counts.get(topic, 0) + 1
            self._write_tf(data, stamp)
        elif topic == '/' + names.TOPIC_SIM_STATUS:
            status = json.loads(TYPESTORE.deserialize_cdr(data, msgtype).data)
            self._status = status
            if status.get('state') == 'done':
                self._done, self._done_wall = status, time.monotonic()

    def _write_tf(self, data: bytes, stamp: int) -> None:
        if names.TOPIC_TF not in self.bag.connections:
            self.bag.add_topic(names.TOPIC_TF, 'tf2_msgs/msg/TFMessage',
                               [qos_of(True, False, qos.LOCKSTEP_DEPTH)])
        self._write_tf_batches(self._tf.add(odometry_tf_frame(data)))

    def _write_tf_batches(self, batches: list) -> None:
        for stamp, frames in batches:
            self.bag.write(names.TOPIC_TF, stamp, tf_message(frames))

    def _maybe_finish(self) -> None:
        waited = time.monotonic() - self._done_wall
        missing = self.missing()
        if (not missing and waited > LINGER_S) or waited > DONE_WAIT_S:
            if missing:
                self.get_logger().warning(f'run done but after {DONE_WAIT_S:.0f} s still '
                                          f'missing: {", ".join(missing)}')
            self.finished = True

    def missing(self) -> List[str]:
        """
        Return what the bag still lacks of a run the simulator reported done (empty: complete).

        Every tick's odometry of every USV, and of every USV the simulator heard, ``cmd_vel``
        and ``guidance/diagnostics`` up to the newest tick it answered (by header stamp; a
        reliable reader gets a writer's samples in order, so the newest implies the rest).
        """
        ticks = int(self._done.get('ticks', 0))
        out = [f'/usv_{i}/odom' for i in self._done.get('usv_ids', [])
               if self._odom_counts.get(f'/usv_{i}/odom', 0) < ticks]
        for i, stamp in sorted(self._done.get('answered_ns', {}).items()):
            for name in (names.TOPIC_CMD_VEL, names.TOPIC_DIAGNOSTICS):
                topic = '/' + names.usv_topic(int(i), name)
                if name != names.TOPIC_CMD_VEL and topic not in self.bag.types:
                    continue  # no diagnostics on this graph (a node of a test, not ours)
                if self._newest.get(topic, -1) < stamp:
                    out.append(f'{topic} @ {stamp} ns')
        return out

    def close(self) -> None:
        """Write what is pending and finish the bag."""
        self._drain_all()
        self._write_tf_batches(self._tf.flush())
        if self._status is not None:
            self.bag.set_custom_data(run_custom_data(self._status))
        self.bag.close()
        self.get_logger().info(f'bag closed: {self.bag.count} messages in '
                               f'{self.bag.mcap_path} ({self.repeats} repeated messages, '
                               'byte for byte the one before on their topic, written once)')

    def _drain_all(self) -> None:
        pending, self._pending, self._held = self._held + self._pending, [], []
        for topic, data in pending:
            self._write(topic, data)


RUN_KEYS = ('start_time', 'start_ns', 'dt_s', 'scenario', 'method', 'trial', 'seed', 'family',
            'lockstep', 'state', 'ticks', 'goal_reached')
"""The simulator's status keys the recorder puts into the bag's metadata (custom_data)."""


def run_custom_data(status: dict) -> Dict[str, str]:
    """Return the bag metadata of a run, ``{'usv.<key>': str}``, from its latest sim status."""
    return {f'usv.{k}': json.dumps(status[k]) if not isinstance(status[k], str) else status[k]
            for k in RUN_KEYS if k in status}


def main(args: Optional[List[str]] = None) -> int:
    """Record until the run is done or SIGINT/SIGTERM; the bag is always closed."""
    # SIGTERM ends the spin like SIGINT does, so the bag is finished either way.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    return run_node('recorder_node', RecorderNode, args, errors=(OSError,),
                    done=lambda node: node.finished, on_exit=lambda node: node.close())


if __name__ == '__main__':
    sys.exit(main())
