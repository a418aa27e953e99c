"""
rosbag2 MCAP writing and reading helpers that need no ROS install (rosbags and mcap only).

The recorder node writes through :class:`BagWriter`; the analyzer reads through
:func:`read_bag`. Writing: ``rosbags.rosbag2.Writer(version=9, storage_plugin=MCAP)`` makes a
Jazzy-compatible bag folder (``<name>/<name>.mcap`` + ``metadata.yaml``): profile ``ros2``,
one ``ros2msg`` schema per type with the full definition text (dependencies included, from
rosbags' Jazzy typestore), ``cdr`` encoding, each channel's offered QoS in its metadata, the
``rosbag2`` metadata record at the end. Chunks are zstd-compressed (STORAGE mode) and closed
at least every ``flush_period_s`` of wall time, so a hard kill loses at most that much.
"""

from dataclasses import dataclass
import os
import struct
import time
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.typesys import get_typestore, Stores
from usv_msgs_py.cdr import odometry_frames, odometry_state
from usv_msgs_py.geometry import yaw_to_quaternion

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

# Types whose CDR payload starts with a std_msgs/Header (or is a Clock): the log time of such
# a message is its own stamp, read from bytes 4..12 (after the CDR encapsulation header).
STAMPED_TYPES = {
    'nav_msgs/msg/Odometry', 'nav_msgs/msg/Path', 'nav_msgs/msg/OccupancyGrid',
    'sensor_msgs/msg/PointCloud2', 'sensor_msgs/msg/JointState',
    'geometry_msgs/msg/TwistStamped', 'geometry_msgs/msg/PoseStamped',
    'rosgraph_msgs/msg/Clock',
}


def header_stamp_ns(msgtype: str, data: bytes) -> Optional[int]:
    """Return the stamp [ns] at the start of a CDR message of a stamped type, else None."""
    if msgtype not in STAMPED_TYPES or len(data) < 12:
        return None
    little = data[1] == 1
    sec, nsec = struct.unpack('<iI' if little else '>iI', data[4:12])
    return sec * 1_000_000_000 + nsec


def qos_of(reliable: bool, transient_local: bool, depth: int) -> Qos:
    """Return a rosbags QoS record (what rosbag2 stores as offered_qos_profiles)."""
    infinite = QosTime(sec=2147483647, nsec=4294967295)
    return Qos(history=QosHistory.KEEP_LAST, depth=int(depth),
               reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
               durability=(QosDurability.TRANSIENT_LOCAL if transient_local
                           else QosDurability.VOLATILE),
               deadline=infinite, lifespan=infinite, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=infinite, avoid_ros_namespace_conventions=False)


class BagWriter:
    """A rosbag2 MCAP bag being written; see the module docstring."""

    def __init__(self, path: str, flush_period_s: float = 0.5) -> None:
        """Create the bag folder ``path`` (it must not exist)."""
        self.path = path
        if os.path.exists(path):
            raise FileExistsError(f'{path}: a bag there exists already; not overwriting')
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self.writer.open()
        self.connections: Dict[str, object] = {}
        self.types: Dict[str, str] = {}
        self.flush_period_s = flush_period_s
        self._last_flush = time.monotonic()
        self.count = 0
        self.closed = False

    @property
    def mcap_path(self) -> str:
        """Return the .mcap file inside the bag folder."""
        return os.path.join(self.path, os.path.basename(os.path.normpath(self.path)) + '.mcap')

    def add_topic(self, topic: str, msgtype: str, qos_profiles: Sequence[Qos] = ()) -> None:
        """Register a topic of type ``msgtype`` ('nav_msgs/msg/Odometry')."""
        if topic in self.connections:
            return
        self.connections[topic] = self.writer.add_connection(
            topic, msgtype, typestore=TYPESTORE, offered_qos_profiles=list(qos_profiles))
        self.types[topic] = msgtype

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Write one CDR message at log time ``stamp_ns``; flush a chunk when due."""
        self.writer.write(self.connections[topic], int(stamp_ns), data)
        self.count += 1
        if time.monotonic() - self._last_flush >= self.flush_period_s:
            self.flush()

    def flush(self) -> None:
        """Close the pending chunk and push it to the file (rosbags has no public flush)."""
        storage = self.writer.storage
        if storage is not None and storage.chunk.bio.tell():
            storage.close_chunk()
            storage.bio.flush()
        self._last_flush = time.monotonic()

    def set_custom_data(self, data: Mapping[str, object]) -> None:
        """
        Put ``{key: value}`` into the bag's metadata (``custom_data``, strings; written at close).

        rosbag2 keeps ``custom_data`` in ``metadata.yaml`` and in the MCAP file's ``rosbag2``
        metadata record, so any rosbag2 reader shows it.
        """
        for key, value in data.items():
            self.writer.set_custom_data(str(key), str(value))

    def close(self) -> None:
        """Finish the bag: last chunk, summary, index, metadata record and metadata.yaml."""
        if not self.closed:
            self.closed = True
            self.writer.close()


def serialize(msg: object, msgtype: str) -> bytes:
    """CDR-serialize a rosbags message object of ``msgtype``."""
    return bytes(TYPESTORE.serialize_cdr(msg, msgtype))


def tf_message(frames: Sequence[Tuple[str, str, int, float, float, float, float]]) -> bytes:
    """
    Return the CDR bytes of a tf2_msgs/TFMessage of planar transforms.

    :param frames: (parent, child, stamp_ns, x, y, qz, qw) per transform.
    """
    t = TYPESTORE.types
    transforms = []
    for parent, child, stamp_ns, x, y, qz, qw in frames:
        stamp = t['builtin_interfaces/msg/Time'](sec=stamp_ns // 1_000_000_000,
                                                 nanosec=stamp_ns % 1_000_000_000)
        transforms.append(t['geometry_msgs/msg/TransformStamped'](
            header=t['std_msgs/msg/Header'](stamp=stamp, frame_id=parent),
            child_frame_id=child,
            transform=t['geometry_msgs/msg/Transform'](
                translation=t['geometry_msgs/msg/Vector3'](x=x, y=y, z=0.0),
                rotation=t['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=qz, w=qw))))
    return serialize(t['tf2_msgs/msg/TFMessage'](transforms=transforms),
                     'tf2_msgs/msg/TFMessage')


TfFrame = Tuple[str, str, int, float, float, float, float]
"""One planar transform: (parent, child, stamp_ns, x [m], y [m], qz, qw)."""


def odometry_tf_frame(data: bytes) -> TfFrame:
    """
    Return the transform parent -> child that a CDR ``nav_msgs/Odometry`` pose gives.

    Yaw psi (counter-clockwise from east, the ROS convention) becomes the quaternion
    (0, 0, sin(psi / 2), cos(psi / 2)), stamped with the odometry's own stamp.
    """
    state = odometry_state(data)
    parent, child = odometry_frames(data)
    _, _, qz, qw = yaw_to_quaternion(state.yaw)
    return (parent, child, state.stamp_ns, state.x, state.y, qz, qw)


class TfBatcher:
    """
    Gathers every transform of one tick into one ``/tf`` message.

    A viewer that seeks restores only the latest message of each topic: with one message per
    tick holding every frame, the whole tree is there after any seek. The batches of the
    ``open_ticks`` newest ticks stay open: a transform of a later tick closes the oldest (or
    :meth:`flush` does), so a subscriber that takes one vessel's odometry of tick k + 1 before
    another's of tick k (each topic is a reader of its own; a loaded machine interleaves them)
    still writes tick k whole. (With one tick open, the first version, the recorder and the
    live bridge each wrote such a tick in two parts, where their interleavings differed: a CI
    run's bridge served a /tf the bag did not hold.) Once the frames of a tick are known
    (:meth:`expect`, from the simulator's status), a tick closes as soon as it holds them all,
    and up to that call's ``open_ticks`` incomplete ones stay open: a recorder that fell tens of
    ticks behind on one topic and caught up (its repairs come topic by topic) still writes every
    tick whole. A transform of a tick already closed goes out alone, at its own stamp. A second
    transform of the same child in one tick replaces the first.
    """

    def __init__(self, open_ticks: int = 3) -> None:
        """Start empty, keeping the batches of the ``open_ticks`` newest ticks open."""
        self._depth = _open_ticks(open_ticks)
        self._open: Dict[int, Dict[str, TfFrame]] = {}
        self._floor: Optional[int] = None  # every stamp up to this one is closed
        self._closed: set = set()  # closed stamps above the floor
        self._expected: Optional[frozenset] = None

    def expect(self, children: Iterable[str],
               open_ticks: int) -> List[Tuple[int, List[TfFrame]]]:
        """
        Close each tick once it holds every child frame of ``children``; return those now whole.

        Up to ``open_ticks`` incomplete ticks stay open.
        """
        self._expected, self._depth = frozenset(children), _open_ticks(open_ticks)
        return [self._close(s) for s in sorted(self._open) if self._complete(s)]

    def _complete(self, stamp: int) -> bool:
        return bool(self._expected) and self._expected <= self._open[stamp].keys()

    def add(self, frame: TfFrame) -> List[Tuple[int, List[TfFrame]]]:
        """Take one transform; return the batches now complete, as (stamp_ns, frames)."""
        stamp = frame[2]
        if stamp in self._closed or (self._floor is not None and stamp <= self._floor):
            return [(stamp, [frame])]
        self._open.setdefault(stamp, {})[frame[1]] = frame
        out = [self._close(stamp)] if self._complete(stamp) else []
        # The oldest open tick closes, whole or not, once ``open_ticks`` newer ticks were seen.
        while self._open:
            oldest = min(self._open)
            if sum(1 for t in self._closed | self._open.keys() if t > oldest) < self._depth:
                break
            out.append(self._close(oldest))
        return out

    def _close(self, stamp: int) -> Tuple[int, List[TfFrame]]:
        frames = self._open.pop(stamp)
        self._closed.add(stamp)
        # The closed stamps below every open one become the floor (kept as one number).
        oldest = min(self._open) if self._open else None
        below = [s for s in self._closed if oldest is None or s < oldest]
        if below:
            self._floor = max(below)
            self._closed.difference_update(below)
        return stamp, sorted(frames.values(), key=lambda f: f[1])

    def flush(self) -> List[Tuple[int, List[TfFrame]]]:
        """Return the open batches, oldest first, and start empty."""
        return [self._close(s) for s in sorted(self._open)]


def _open_ticks(n: int) -> int:
    if n < 1:
        raise ValueError(f'open_ticks must be >= 1, got {n}')
    return int(n)


@dataclass
class BagMessage:
    """One message read back: topic, type, log time [ns] and the decoded rosbags object."""

    topic: str
    msgtype: str
    log_time_ns: int
    msg: object


def read_bag(path: str, topics: Optional[Sequence[str]] = None) -> Iterator[BagMessage]:
    """
    Yield the messages of a rosbag2 bag (folder or .mcap file).

    A finished bag (its folder has ``metadata.yaml`` and the file its summary) is read with
    rosbags' AnyReader, in log-time order. A file without a summary (a recorder killed with
    SIGKILL), or a .mcap file without its metadata.yaml, is read by a streaming pass with the
    ``mcap`` library instead, as far as it goes, in the order the messages were written.

    :raises FileNotFoundError: no .mcap file at ``path``.
    """
    from pathlib import Path

    from rosbags.highlevel import AnyReader

    p = Path(path)
    mcap_files = [p] if p.suffix == '.mcap' else sorted(p.glob('*.mcap'))
    if not mcap_files or not mcap_files[0].is_file():
        raise FileNotFoundError(f'{path}: no .mcap file there')
    folder = mcap_files[0].parent
    if (folder / 'metadata.yaml').is_file() and _has_summary(str(mcap_files[0])):
        with AnyReader([folder], default_typestore=TYPESTORE) as reader:
            conns = [c for c in reader.connections if topics is None or c.topic in topics]
            for conn, stamp, raw in reader.messages(connections=conns):
                yield BagMessage(conn.topic, conn.msgtype, stamp,
                                 reader.deserialize(raw, conn.msgtype))
        return
    yield from _stream_mcap(str(mcap_files[0]), topics)


def _has_summary(file: str) -> bool:
    """Return True when the MCAP file ends with a footer that points to a summary."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    try:
        with open(file, 'rb') as f:
            return make_reader(f).get_summary() is not None
    except (McapError, EOFError, struct.error, ValueError, OSError):
        return False


def _stream_mcap(file: str, topics: Optional[Sequence[str]]) -> Iterator[BagMessage]:
    from mcap.exceptions import McapError
    from mcap.stream_reader import StreamReader
    from mcap.records import Channel, Message, Schema

    schemas: Dict[int, str] = {}
    channels: Dict[int, Tuple[str, str]] = {}
    with open(file, 'rb') as f:
        reader = StreamReader(f, skip_magic=False, emit_chunks=False)
        try:
            for record in reader.records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ''))
                elif isinstance(record, Message):
                    topic, msgtype = channels[record.channel_id]
                    if topics is not None and topic not in topics:
                        continue
                    yield BagMessage(topic, msgtype, record.log_time,
                                     TYPESTORE.deserialize_cdr(record.data, msgtype))
        except (McapError, EOFError, struct.error, ValueError):
            return
