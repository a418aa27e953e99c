"""
``bridge_node``: a running graph served live to Foxglove or Lichtblick (Foxglove WebSocket).

Every topic of the graph is discovered as the recorder discovers it
(:class:`usv_msgs_py.ros.discovery.RawTopics`) and becomes a channel of a Foxglove SDK WebSocket
server (``foxglove-sdk``): schema encoding ``ros2msg`` (the message definition from rosbags' Jazzy
typestore, as in the bags), message encoding ``cdr``; each message's CDR bytes go out as they came
from DDS, neither decoded nor re-encoded. Latched topics (the map, the path) are latched on the
WebSocket too: a client that subscribes later gets their last message (it is logged again on each
subscription, so every subscriber may see it twice). Like the recorder it adds one ``/tf`` message
per tick from the odometry (:class:`usv_sim.record.bag.TfBatcher`), so the live view has the frame
tree a bag has, and it advertises the ``Time`` capability and broadcasts sim time from ``/clock``:
the viewer's clock follows the simulator, paused or paced. The shipped layout works live as it does
on a bag.

It logs the address to connect to (``ws://HOST:PORT``, and the viewer URL with
``?ds=foxglove-websocket&ds.url=...``). Parameters: ``host`` [127.0.0.1] (``0.0.0.0`` serves
other hosts: the protocol has no authentication, see the README), ``port`` [8765; 0: any free
port], ``discovery_period_s`` [0.1], ``name`` [usv-live].
"""

import sys
from typing import Dict, List, Optional, Tuple

import foxglove
from foxglove.websocket import Capability, ChannelView, Client, ServerListener
from rclpy.node import Node
from usv_msgs_py import names
from usv_msgs_py.ros.discovery import RawTopics, TopicInfo
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare
from usv_sim.record.bag import header_stamp_ns, odometry_tf_frame, tf_message, TfBatcher, TYPESTORE

TF_TYPE = 'tf2_msgs/msg/TFMessage'


def ros2msg_schema(msgtype: str) -> foxglove.Schema:
    """Return the ``ros2msg`` schema of ``msgtype`` (its definition with every dependency)."""
    text, _ = TYPESTORE.generate_msgdef(msgtype, ros_version=2)
    return foxglove.Schema(name=msgtype, encoding='ros2msg', data=text.encode())


class BridgeNode(Node):
    """See the module docstring."""

    def __init__(self) -> None:
        """Start the WebSocket server and the discovery of the graph's topics."""
        super().__init__('bridge_node')
        host = declare(self, 'host', '127.0.0.1', 'address to serve on')
        port = declare(self, 'port', 8765, 'TCP port (0: any free port)', 0, 65535)
        period = declare(self, 'discovery_period_s', 0.1, 'wall period of topic discovery [s]',
                         0.01, 60.0)
        name = declare(self, 'name', 'usv-live', 'server name shown by the viewer')
        self.latched: Dict[str, Tuple[bytes, int]] = {}
        self.server = foxglove.start_server(name=name, host=host, port=port,
                                            capabilities=[Capability.Time],
                                            server_listener=_Latch(self))
        self.port = self.server.port
        self.channels: Dict[str, foxglove.Channel] = {}
        self.types: Dict[str, str] = {}
        self.count = 0
        self._clock_ns = 0
        self._tf = TfBatcher()
        self.topics = RawTopics(self, self._on_topic, self._on_message, period)
        url = f'ws://{host}:{self.port}'
        self.get_logger().info(
            f'serving the graph live at {url} (Foxglove WebSocket); in Lichtblick or Foxglove: '
            f'Open connection -> Foxglove WebSocket -> {url}, or the URL '
            f'?ds=foxglove-websocket&ds.url={url}')

    def _channel(self, topic: str, msgtype: str) -> foxglove.Channel:
        channel = self.channels.get(topic)
        if channel is None:
            channel = self.channels[topic] = foxglove.Channel(
                topic, schema=ros2msg_schema(msgtype), message_encoding='cdr')
            self.types[topic] = msgtype
        return channel

    def _on_topic(self, info: TopicInfo) -> bool:
        if info.msgtype not in TYPESTORE.types:
            self.get_logger().warning(f'{info.topic}: type {info.msgtype} unknown to the '
                                      'typestore, not served', once=True)
            return False
        self._channel(info.topic, info.msgtype)
        if info.durable:  # the last message of a durable topic goes to each new client
            self.latched.setdefault(info.topic, (b'', -1))
        return True

    def _on_message(self, topic: str, data: bytes) -> None:
        msgtype = self.types[topic]
        stamp = header_stamp_ns(msgtype, data)
        if msgtype == 'rosgraph_msgs/msg/Clock' and stamp is not None:
            if stamp > self._clock_ns:
                self._clock_ns = stamp
                self.server.broadcast_time(stamp)
        if stamp is None:
            stamp = self._clock_ns
        data, stamp = bytes(data), max(int(stamp), 0)
        if topic in self.latched:
            self.latched[topic] = (data, stamp)
        self.channels[topic].log(data, log_time=stamp)
        self.count += 1
        if msgtype == 'nav_msgs/msg/Odometry':
            tf = self._channel(names.TOPIC_TF, TF_TYPE)
            for tick, frames in self._tf.add(odometry_tf_frame(data)):
                tf.log(tf_message(frames), log_time=tick)

    def resend_latched(self, topic: str) -> None:
        """Log a latched topic's last message again (a client subscribed after it was sent)."""
        data, stamp = self.latched.get(topic, (b'', -1))
        if stamp >= 0:
            self.channels[topic].log(data, log_time=stamp)

    def close(self) -> None:
        """Stop the server (clients see the connection close)."""
        self.server.stop()
        self.get_logger().info(f'bridge stopped after {self.count} messages')


class _Latch(ServerListener):
    """Transient local on the WebSocket: a latched topic's last message to each new subscriber."""

    def __init__(self, bridge: BridgeNode) -> None:
        self.bridge = bridge

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        if channel.topic in self.bridge.latched:
            self.bridge.resend_latched(channel.topic)


def main(args: Optional[List[str]] = None) -> int:
    """Serve the graph until SIGINT; exit 2 when the port cannot be opened."""
    return run_node('bridge_node', BridgeNode, args, errors=(RuntimeError, OSError),
                    on_exit=lambda node: node.close())


if __name__ == '__main__':
    sys.exit(main())
