"""
Topic discovery for the graph's passive listeners (the recorder, the live bridge), in one place.

:class:`RawTopics` polls the graph every ``period_s`` of wall time; for each new topic that has
a publisher it matches the publishers' QoS (transient local where a publisher offers it: the
latched map and path, and the per-tick topics whose writers keep their last 100 samples for a
subscriber that matches late, see usv_msgs_py.ros.qos; reliable only if every publisher is; the
publishers' history depth, or one deep enough for a lockstep burst), asks
``on_topic`` whether to listen, and subscribes to the serialized messages (``raw=True``: the
CDR bytes, no decoding, no re-encoding), handing each to ``on_message(topic, data)``.
"""

from dataclasses import dataclass
import importlib
from typing import Callable, Dict, Optional, Sequence

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from usv_msgs_py.ros import qos

EXCLUDED = ('/rosout', '/parameter_events')
"""Topics no listener takes: the log and the parameter events."""

_WALL = Clock(clock_type=ClockType.STEADY_TIME)


@dataclass(frozen=True)
class TopicInfo:
    """
    A discovered topic: its type ('nav_msgs/msg/Odometry') and its publishers' QoS.

    ``durable``: a publisher offers transient local (the latched map, path and status, and every
    per-tick topic, whose writers keep their last 100 samples). ``depth`` is the largest history
    depth the graph reports, which for a publisher in another process is 0 (DDS discovery does
    not carry it): it cannot tell a latched state from a durable stream, so listeners subscribe
    to both with a depth of 100.
    """

    topic: str
    msgtype: str
    reliable: bool
    durable: bool
    depth: int


def message_class(msgtype: str) -> type:
    """Return the rclpy message class of ``pkg/msg/Name``."""
    pkg, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


class RawTopics:
    """See the module docstring."""

    def __init__(self, node: Node, on_topic: Callable[[TopicInfo], bool],
                 on_message: Callable[[str, bytes], None], period_s: float = 0.1,
                 excluded: Sequence[str] = EXCLUDED) -> None:
        """Start polling the graph of ``node`` every ``period_s`` [s] of wall time."""
        self.node = node
        self.on_topic = on_topic
        self.on_message = on_message
        self.excluded = tuple(excluded)
        self.subscriptions: Dict[str, Optional[object]] = {}
        node.create_timer(period_s, self.discover, clock=_WALL)

    def discover(self) -> None:
        """Subscribe to every topic that appeared since the last call (and that is wanted)."""
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.subscriptions or topic in self.excluded or not types:
                continue
            infos = self.node.get_publishers_info_by_topic(topic)
            if not infos:
                # Seen through a subscriber only: wait for a publisher, whose QoS (latched or
                # not) decides how to subscribe.
                continue
            info = TopicInfo(
                topic, types[0],
                reliable=all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                             for i in infos),
                durable=any(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                            for i in infos),
                depth=max((i.qos_profile.depth for i in infos), default=qos.LOCKSTEP_DEPTH))
            if not self.on_topic(info):
                self.subscriptions[topic] = None
                continue
            profile = QoSProfile(
                depth=max(info.depth, qos.LOCKSTEP_DEPTH),
                reliability=(ReliabilityPolicy.RELIABLE if info.reliable
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if info.durable
                            else DurabilityPolicy.VOLATILE))
            self.subscriptions[topic] = self.node.create_subscription(
                message_class(info.msgtype), topic,
                lambda data, t=topic: self.on_message(t, data), profile, raw=True)
