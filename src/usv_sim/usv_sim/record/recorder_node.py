"""
``recorder_node``: records every topic of the graph into one rosbag2 MCAP bag.

It discovers topics as they appear (every ``discovery_period_s``), subscribes to each as serialized
messages (``raw=True``: the CDR bytes, no decoding) with a QoS matched to the publishers'
(transient local where they offer it: the latched map and path, and the last 100 ticks of every
per-tick topic, so a writer it matched late loses it nothing), and writes them through
:class:`usv_sim.record.bag.BagWriter`. Log and publish times are sim-time nanoseconds: a message's
own header stamp where it has one, else the latest ``/clock``, and never before the run's start
(tick 0, from the simulator's status or first /clock: latched and headerless messages wait for it),
so the bag spans the run and not the decades since a clock that had not started. From the odometry
of each tick it adds one ``/tf`` message (tf2_msgs/TFMessage holding every transform of the tick,
map -> usv_<i>/base_link and obstacle_<k>, encoded with rosbags' Jazzy typestore since tf2_msgs
does not install here for rclpy; see :class:`usv_sim.record.bag.TfBatcher`), so the bag replays
with the whole frame tree on any Jazzy machine, after any seek. A message byte for byte equal to
the one before it on its topic (a lockstep tick the simulator sent again, a guidance node's
repeated answer to it) is written once; the log says how many were.

It closes the bag properly (last chunk, summary, index, metadata) when the simulator reports
``done`` on ``sim/status``, every message the simulator says it published is in (``sent``), and,
of every USV, the command (and its diagnostics) answering the newest tick the simulator heard it
answer (``answered_ns`` in the status; at most :data:`usv_sim.record.recording.DONE_WAIT_S` of
wall time; the simulator stays on the graph meanwhile, so what the recorder lost is repaired),
and on SIGINT or
SIGTERM; chunks are closed every ``flush_period_s``, so a SIGKILL loses at most about that much.
Waiting for the answers matters on a lossy link: the simulator and the recorder get their copies of
a vessel's command in datagrams of their own, so the recorder's copy may still be under repair (a
heartbeat and a round trip, 0.5 s and more at 200 ms each way) when the simulator publishes the
last tick; closing on the odometry alone (local, at once) lost that command. Parameters: ``output``
(bag folder, must not exist; default ``bags/run-<time>``), ``discovery_period_s``,
``flush_period_s``, ``stop_on_done``.

At close it writes the run into the bag's metadata (rosbag2 ``custom_data``, in ``metadata.yaml``
and the MCAP file): ``usv.start_time`` (the date of tick 0), ``usv.scenario``, ``usv.method``,
``usv.trial``, ``usv.seed`` and the other keys of :data:`usv_sim.record.recording.RUN_KEYS`, from
the simulator's latest ``sim/status``.
"""

import os
import signal
import sys
import time
from typing import List, Optional

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from usv_msgs_py.ros import qos
from usv_msgs_py.ros.discovery import RawTopics, TopicInfo
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare
from usv_sim.record.bag import BagWriter
from usv_sim.record.recording import DONE_WAIT_S, Recording

_WALL = Clock(clock_type=ClockType.STEADY_TIME)


class RecorderNode(Node):
    """Thin adapter around one :class:`usv_sim.record.recording.Recording`; see the docstring."""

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
        self.recording = Recording(self.bag, qos.LOCKSTEP_DEPTH)
        self.finished = False
        self.topics = RawTopics(self, self._on_topic, self.recording.message,
                                self.discovery_period_s)
        self.create_timer(0.02, self._drain, clock=_WALL)
        self.get_logger().info(f'recording to {self.bag.mcap_path}')

    def _on_topic(self, info: TopicInfo) -> bool:
        if not self.recording.add_topic(info.topic, info.msgtype, info.reliable, info.durable,
                                        info.depth):
            self.get_logger().warning(f'{info.topic}: type {info.msgtype} unknown to the '
                                      'typestore, not recorded', once=True)
            return False
        return True

    def _drain(self) -> None:
        now = time.monotonic()
        self.recording.drain(now)
        if not self.stop_on_done or self.finished:
            return
        missing = self.recording.finished(now)
        if missing is None:
            return
        if missing:
            self.get_logger().warning(f'run done but after {DONE_WAIT_S:.0f} s still '
                                      f'missing: {", ".join(missing)}')
        self.finished = True

    def close(self) -> None:
        """Write what is pending and finish the bag."""
        self.recording.close(time.monotonic())
        self.get_logger().info(f'bag closed: {self.bag.count} messages in '
                               f'{self.bag.mcap_path} ({self.recording.repeats} repeated '
                               'messages, byte for byte the one before on their topic, written '
                               'once)')


def _close(node: RecorderNode) -> None:
    """Finish the bag, deaf to further signals (only SIGKILL can cut it short now)."""
    # A second Ctrl-C, or demo.sh's SIGTERM 5 s after its SIGINT, raised KeyboardInterrupt
    # inside the bag's close on a loaded machine and left the MCAP without its summary.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    node.close()


def main(args: Optional[List[str]] = None) -> int:
    """Record until the run is done or SIGINT/SIGTERM; the bag is always closed."""
    # SIGTERM ends the spin like SIGINT does, so the bag is finished either way.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    return run_node('recorder_node', RecorderNode, args, errors=(OSError,),
                    done=lambda node: node.finished, on_exit=_close)


if __name__ == '__main__':
    sys.exit(main())
