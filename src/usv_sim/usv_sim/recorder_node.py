"""
``recorder_node``: records every topic of the graph into one rosbag2 MCAP bag.

It discovers topics as they appear (every ``discovery_period_s``), subscribes to each as
serialized messages (``raw=True``: the CDR bytes, no decoding) with a QoS matched to the
publishers' (transient local for the latched map and path), and writes them through
:class:`usv_sim.bag.BagWriter`. Log and publish times are sim-time nanoseconds: a message's own
header stamp where it has one, else the latest ``/clock``. From the odometry of each tick it adds
one ``/tf`` message (tf2_msgs/TFMessage holding every transform of the tick, map ->
usv_<i>/base_link and obstacle_<k>, encoded with rosbags' Jazzy typestore since tf2_msgs does
not install here for rclpy; see :class:`usv_sim.bag.TfBatcher`), so the bag replays with the
whole frame tree on any Jazzy machine, after any seek.

It closes the bag properly (last chunk, summary, index, metadata) when the simulator reports
``done`` on ``sim/status`` and every tick's odometry is in, and on SIGINT or SIGTERM; chunks are
closed every ``flush_period_s``, so a SIGKILL loses at most about that much. Parameters:
``output`` (bag folder, must not exist; default ``bags/run-<time>``), ``discovery_period_s``,
``flush_period_s``, ``stop_on_done``.
"""

import importlib
import json
import os
import signal
import sys
import time
from typing import Dict, List, Optional, Tuple

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from usv_msgs_py import names
from usv_msgs_py.ros import qos
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare
from usv_sim.bag import (BagWriter, header_stamp_ns, odometry_tf_frame, qos_of, tf_message,
                         TfBatcher, TYPESTORE)

_EXCLUDED = ('/rosout', '/parameter_events')
_WALL = Clock(clock_type=ClockType.STEADY_TIME)


def _message_class(msgtype: str) -> type:
    pkg, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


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
        self._subs: Dict[str, object] = {}
        self._clock_ns = 0
        self._odom_counts: Dict[str, int] = {}
        self._done: Optional[dict] = None
        self._done_wall = None
        self.finished = False
        self.create_timer(self.discovery_period_s, self._discover, clock=_WALL)
        self.create_timer(0.02, self._drain, clock=_WALL)
        self.get_logger().info(f'recording to {self.bag.mcap_path}')

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in _EXCLUDED or not types:
                continue
            msgtype = types[0]
            if msgtype not in TYPESTORE.types:
                self.get_logger().warning(f'{topic}: type {msgtype} unknown to the typestore, '
                                          'not recorded', once=True)
                self._subs[topic] = None
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                # Seen through a subscriber only: wait for a publisher, whose QoS (latched or
                # not) decides how to subscribe.
                continue
            latched = any(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for i in infos)
            reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                           for i in infos)
            depth = max((i.qos_profile.depth for i in infos), default=qos.LOCKSTEP_DEPTH)
            profile = QoSProfile(
                depth=1 if latched else qos.LOCKSTEP_DEPTH,
                reliability=(ReliabilityPolicy.RELIABLE if reliable
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                            else DurabilityPolicy.VOLATILE))
            self.bag.add_topic(topic, msgtype, [qos_of(reliable, latched, depth)])
            self._subs[topic] = self.create_subscription(
                _message_class(msgtype), topic, lambda data, t=topic: self._on_message(t, data),
                profile, raw=True)

    # The callback stores; the drain timer writes.
    def _on_message(self, topic: str, data: bytes) -> None:
        self._pending.append((topic, data))

    def _drain(self) -> None:
        pending, self._pending = self._pending, []
        for topic, data in pending:
            self._write(topic, data)
        if self._done is not None and self.stop_on_done:
            self._maybe_finish()

    def _write(self, topic: str, data: bytes) -> None:
        msgtype = self.bag.types[topic]
        stamp = header_stamp_ns(msgtype, data)
        if msgtype == 'rosgraph_msgs/msg/Clock' and stamp is not None:
            self._clock_ns = max(self._clock_ns, stamp)
        if stamp is None:
            stamp = self._clock_ns
        self.bag.write(topic, stamp, data)
        if msgtype == 'nav_msgs/msg/Odometry':
            self._odom_counts[topic] = self._odom_counts.get(topic, 0) + 1
            self._write_tf(data, stamp)
        elif topic == '/' + names.TOPIC_SIM_STATUS:
            status = json.loads(TYPESTORE.deserialize_cdr(data, msgtype).data)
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
        ticks = int(self._done.get('ticks', 0))
        ids = self._done.get('usv_ids', [])
        complete = all(self._odom_counts.get(f'/usv_{i}/odom', 0) >= ticks for i in ids)
        waited = time.monotonic() - self._done_wall
        # A short linger after the last odometry lets the guidance nodes' last answers in.
        if (complete and waited > 0.3) or waited > 10.0:
            if not complete:
                self.get_logger().warning('run done but odometry incomplete after 10 s')
            self.finished = True

    def close(self) -> None:
        """Write what is pending and finish the bag."""
        self._drain_all()
        self._write_tf_batches(self._tf.flush())
        self.bag.close()
        self.get_logger().info(f'bag closed: {self.bag.count} messages in '
                               f'{self.bag.mcap_path}')

    def _drain_all(self) -> None:
        pending, self._pending = self._pending, []
        for topic, data in pending:
            self._write(topic, data)


def main(args: Optional[List[str]] = None) -> int:
    """Record until the run is done or SIGINT/SIGTERM; the bag is always closed."""
    # SIGTERM ends the spin like SIGINT does, so the bag is finished either way.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    return run_node('recorder_node', RecorderNode, args, errors=(OSError,),
                    done=lambda node: node.finished, on_exit=lambda node: node.close())


if __name__ == '__main__':
    sys.exit(main())
