"""
The recorder's core (ROS-free): what a message's log time is, what waits, when the run is in.

:class:`Recording` takes topics and their CDR bytes as ``recorder_node`` receives them and
writes them through a :class:`usv_sim.record.bag.BagWriter`: repeats written once, messages
without a time of their own held until the run's start is known (for as long as it takes once a
simulator's status topic is in the graph, else at most :data:`HOLD_S`), one
``/tf`` per tick from the odometry, and, once the simulator reports ``done``, the answer to
whether the bag holds the whole run (:meth:`Recording.missing`, :meth:`Recording.finished`).
The rules are the node's (see :mod:`usv_sim.record.recorder_node`); wall times are passed in.
"""

import json
from typing import Dict, List, Optional, Tuple

from usv_msgs_py import names
from usv_sim.record.bag import (BagWriter, header_stamp_ns, odometry_tf_frame, qos_of, tf_message,
                                TfBatcher, TYPESTORE)

HOLD_S = 15.0
"""
Longest wall time messages wait for the run's start on a graph with no simulator yet [s].

Once ``sim/status`` is discovered they wait for its start however long it takes: the status is
latched, so it comes. Before that, a simulator may still be starting: in ``scripts/demo.sh`` it
is started after the planner, whose latched map and path reach the recorder first, and on a
loaded 2-core machine (CI's parallel system tests) its start has come more than 2 s (this bound's
earlier value) after them, so the map was logged at time 0 and the bag spanned 55 years.
"""
DONE_WAIT_S = 10.0
"""Longest wall time after ``done`` the recorder waits for the run's last messages [s] (a repair
under 20 % loss takes well under 2 s; a node killed between its answer and its diagnostics
never sends them, and the bag then closes with a warning naming them)."""
LINGER_S = 0.3
"""Wall time after the last expected message, for the guidance nodes' answers to the last tick."""


def run_start_ns(messages: List[Tuple[str, bytes]], types: Dict[str, str]) -> Optional[int]:
    """
    Return the run's start [ns] from the first sim status or ``/clock`` among ``messages``.

    :param types: message type by topic. None: neither is among them yet.
    """
    for topic, data in messages:
        msgtype = types[topic]
        if topic == '/' + names.TOPIC_SIM_STATUS:
            status = json.loads(TYPESTORE.deserialize_cdr(data, msgtype).data)
            if 'start_ns' in status:
                return int(status['start_ns'])
        elif msgtype == 'rosgraph_msgs/msg/Clock':
            stamp = header_stamp_ns(msgtype, data)
            if stamp is not None:
                return stamp
    return None


class Recording:
    """
    One bag being recorded from a graph's messages.

    :ivar repeats: messages byte for byte the one before on their topic (written once).
    :ivar status: the simulator's latest ``sim/status`` (None before the first).
    """

    def __init__(self, bag: BagWriter, tf_depth: int) -> None:
        """Record into ``bag`` (open, no topic yet); ``/tf`` gets history depth ``tf_depth``."""
        self.bag, self._tf_depth = bag, tf_depth
        self._tf = TfBatcher()
        self._pending: List[Tuple[str, bytes]] = []
        self._last: Dict[str, bytes] = {}
        self._durable: set = set()
        self._held_since: Optional[float] = None
        self._held: List[Tuple[str, bytes]] = []
        self.repeats = 0
        self._clock_ns = 0
        self._odom_counts: Dict[str, int] = {}
        self._received: Dict[str, int] = {}
        self._newest: Dict[str, int] = {}
        self._done: Optional[dict] = None
        self.status: Optional[dict] = None
        self._start_ns: Optional[int] = None
        self._done_wall: Optional[float] = None
        self._simulator = False

    def add_topic(self, topic: str, msgtype: str, reliable: bool, durable: bool,
                  depth: int) -> bool:
        """Add a discovered topic with its publishers' QoS; False if its type is unknown."""
        if msgtype not in TYPESTORE.types:
            return False
        self.bag.add_topic(topic, msgtype, [qos_of(reliable, durable, depth)])
        if durable:
            self._durable.add(topic)
        self._simulator |= topic == '/' + names.TOPIC_SIM_STATUS
        return True

    def message(self, topic: str, data: bytes) -> None:
        """Take a message as received; :meth:`drain` writes it."""
        self._received[topic] = self._received.get(topic, 0) + 1
        if self._last.get(topic) == data:
            # The same bytes again on a topic: the simulator sending a waiting tick again, a
            # guidance node answering it again (same stamp, same content). Written once.
            self.repeats += 1
            return
        self._last[topic] = data
        self._pending.append((topic, data))

    def drain(self, now: float) -> None:
        """Write what can be written at wall time ``now`` [s]."""
        pending, self._pending = self._pending, []
        if self._start_ns is None:
            self._start_ns = run_start_ns(self._held + pending, self.bag.types)
            if self._start_ns is not None:
                self._clock_ns = max(self._clock_ns, self._start_ns)
        if self._start_ns is None:
            # Before the run's start is known (the simulator's latched status or its first
            # /clock), what has no time of its own yet is held: messages of durable topics (the
            # latched map and path, stamped by a clock that had not started; ticks a writer
            # kept for a late reader) and messages without a header (markers), which would be
            # logged at the latest /clock, still 0. Stamped messages are written at once. On a
            # graph without our simulator the start never comes: after HOLD_S of wall time
            # with no sim/status topic the held messages are written with the time there is.
            stamped = []
            for t, d in pending:
                if t in self._durable or header_stamp_ns(self.bag.types[t], d) is None:
                    self._held.append((t, d))
                else:
                    stamped.append((t, d))
            if self._held and self._held_since is None:
                self._held_since = now
            pending = stamped
            if (not self._simulator and self._held_since is not None
                    and now - self._held_since > HOLD_S):
                pending, self._held = self._held + pending, []
        else:
            pending, self._held = self._held + pending, []
        for topic, data in pending:
            self._write(topic, data, now)

    def _write(self, topic: str, data: bytes, now: float) -> None:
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
            if names.TOPIC_TF not in self.bag.connections:
                self.bag.add_topic(names.TOPIC_TF, 'tf2_msgs/msg/TFMessage',
                                   [qos_of(True, False, self._tf_depth)])
            self._write_tf(self._tf.add(odometry_tf_frame(data)))
        elif topic == '/' + names.TOPIC_SIM_STATUS:
            status = json.loads(TYPESTORE.deserialize_cdr(data, msgtype).data)
            if self.status is None and status.get('odometry_frames'):
                # The simulator says which frames each tick has: a tick closes once whole, and
                # a topic may fall as far behind the others as a writer keeps samples for.
                self._write_tf(self._tf.expect(status['odometry_frames'], self._tf_depth))
            self.status = status
            if status.get('state') == 'done':
                self._done, self._done_wall = status, now

    def _write_tf(self, batches: list) -> None:
        for stamp, frames in batches:
            self.bag.write(names.TOPIC_TF, stamp, tf_message(frames))

    def finished(self, now: float) -> Optional[List[str]]:
        """Return None until done and complete for LINGER_S (or DONE_WAIT_S); then missing()."""
        if self._done is None:
            return None
        waited = now - self._done_wall
        missing = self.missing()
        if (not missing and waited > LINGER_S) or waited > DONE_WAIT_S:
            return missing
        return None

    def missing(self) -> List[str]:
        """Return what the bag still lacks of a run the simulator reported done (see below)."""
        if self._done is None:
            return []
        return missing_of(self._done, self._received, self._odom_counts, self._newest,
                          self.bag.types)

    def close(self, now: float) -> None:
        """Write everything pending and held, the last /tf, the run's metadata; close the bag."""
        pending, self._pending, self._held = self._held + self._pending, [], []
        for topic, data in pending:
            self._write(topic, data, now)
        self._write_tf(self._tf.flush())
        if self.status is not None:
            self.bag.set_custom_data(run_custom_data(self.status))
        self.bag.close()


def missing_of(done: dict, received: Dict[str, int], odom_counts: Dict[str, int],
               newest: Dict[str, int], types: Dict[str, str]) -> List[str]:
    """
    Return what a bag lacks of the run of ``done``, the simulator's last status (empty: none).

    Every message the simulator says it sent (``sent``: count by topic, re-sent ticks
    included: a repeat counts as received), every tick's odometry of every USV, and of
    every USV the simulator heard, ``cmd_vel`` and ``guidance/diagnostics`` up to the newest
    tick it answered (by header stamp; a reliable reader gets a writer's samples in order,
    so the newest implies the rest).

    :param received: messages received by topic; ``odom_counts``: odometry written by topic;
        ``newest``: the newest stamp written by topic [ns]; ``types``: the bag's topics.
    """
    out = [f'{topic}: {received.get(topic, 0)} of {n}'
           for topic, n in sorted(done.get('sent', {}).items()) if received.get(topic, 0) < n]
    ticks = int(done.get('ticks', 0))
    out += [f'/usv_{i}/odom' for i in done.get('usv_ids', [])
            if odom_counts.get(f'/usv_{i}/odom', 0) < ticks]
    for i, stamp in sorted(done.get('answered_ns', {}).items()):
        for name in (names.TOPIC_CMD_VEL, names.TOPIC_DIAGNOSTICS):
            topic = '/' + names.usv_topic(int(i), name)
            if name != names.TOPIC_CMD_VEL and topic not in types:
                continue  # no diagnostics on this graph (a node of a test, not ours)
            if newest.get(topic, -1) < stamp:
                out.append(f'{topic} @ {stamp} ns')
    return out


RUN_KEYS = ('start_time', 'start_ns', 'dt_s', 'scenario', 'method', 'trial', 'seed', 'family',
            'lockstep', 'state', 'ticks', 'goal_reached')
"""The simulator's status keys the recorder puts into the bag's metadata (custom_data)."""


def run_custom_data(status: dict) -> Dict[str, str]:
    """Return the bag metadata of a run, ``{'usv.<key>': str}``, from its latest sim status."""
    return {f'usv.{k}': json.dumps(status[k]) if not isinstance(status[k], str) else status[k]
            for k in RUN_KEYS if k in status}
