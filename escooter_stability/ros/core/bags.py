"""
rosbag2 bags without ROS: read a speed topic, write a ride (MCAP), with ``rosbags``.

A bag is ROS *data*, not the ROS graph: reading and writing one needs no rclpy, so this
module sits in ``ros/core/`` (ROS-free, tested without a ROS graph) and is shared by the
``replay`` and ``simulate --bag`` subcommands and by the simulator node's ``record.path``.
The library is ``rosbags`` (pure Python: MCAP and sqlite3 storage, CDR (de)serialization
with the message definitions of ROS 2 Jazzy); it is imported inside the functions, so
the node and the other subcommands never load it.

Reading (:func:`open_speed_bag`): the speed topic is the one named (``topic``) or the
only topic whose type is a speed type (:data:`SPEED_MSGTYPES`, the node's
``speed.message_type`` choices). A bag cut off mid-write (an MCAP file without its
summary, footer or ``metadata.yaml``, as a killed recorder leaves it) is read record by
record up to its last complete message (:func:`_walk_mcap`), with a warning.

Writing (:class:`BagWriter`): a rosbag2 directory with one MCAP file and the
``metadata.yaml`` that ``ros2 bag info`` reads (version 8, ROS 2 Jazzy's), messages
given as CDR bytes (the simulator node serializes its rclpy messages) or as ``rosbags``
messages (:meth:`BagWriter.write_message`).
"""

import os
import struct

__all__ = ['BagError', 'BagWriter', 'SPEED_MSGTYPES', 'SpeedBag', 'open_speed_bag',
           'typestore']

#: The speed message types (ROS names) and the node's ``speed.message_type`` for each.
SPEED_MSGTYPES = {
    'nav_msgs/msg/Odometry': 'Odometry',
    'geometry_msgs/msg/TwistStamped': 'TwistStamped',
    'std_msgs/msg/Float64': 'Float64',
}
#: rosbag2 metadata version written (that of ROS 2 Jazzy's ``ros2 bag``).
METADATA_VERSION = 8


class BagError(ValueError):
    """A bag that cannot be used: the reason on one line."""


_TYPESTORE = None


def typestore():
    """Return the ``rosbags`` type store of ROS 2 Jazzy (made once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import get_typestore
        from rosbags.typesys import Stores
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def _one_line(error):
    return ' '.join(str(error).split()) or type(error).__name__


class SpeedBag:
    """
    The speed topic of a bag: its name, type and messages.

    :ivar topic: the topic name; ``msgtype`` its ROS type, ``type_name`` the node's
        ``speed.message_type`` of it.
    :ivar count: its number of messages (for a truncated bag: of those complete).
    :ivar warning: None, or why the bag was read record by record (cut off mid-write).
    :ivar topics: [(topic, msgtype, count)] of every topic of the bag.
    """

    def __init__(self, path, topics, topic, msgtype, count, storage, warning, read):
        """Keep the parts; ``read()`` yields (log time in ns, CDR bytes)."""
        self.path, self.topics, self.topic, self.msgtype = path, topics, topic, msgtype
        self.type_name = SPEED_MSGTYPES[msgtype]
        self.count, self.storage, self.warning = count, storage, warning
        self._read = read

    def raw(self):
        """Yield (log time in ns, CDR bytes) of each message of the topic, in time order."""
        return self._read()

    def messages(self):
        """Yield (log time in ns, message) with the message deserialized (``rosbags``)."""
        deserialize = typestore().deserialize_cdr
        msgtype = self.msgtype
        for stamp, data in self._read():
            try:
                msg = deserialize(data, msgtype)
            except Exception as e:  # a record that is not the type it claims
                raise BagError('%s: a message on %s is not a valid %s (%s)' % (
                    self.path, self.topic, msgtype, _one_line(e))) from None
            yield stamp, msg


def _choose(path, topics, topic, type_name):
    """Return (topic, msgtype) of the speed topic among ``topics`` [(topic, msgtype, n)]."""
    listed = ', '.join('%s (%s)' % (t, m) for t, m, _ in topics) or 'none'
    if type_name is not None and type_name not in SPEED_MSGTYPES.values():
        raise BagError('--type %s: not a speed type; use one of %s' % (
            type_name, ', '.join(SPEED_MSGTYPES.values())))
    if topic is not None:
        wanted = '/' + topic.lstrip('/')
        found = [(t, m) for t, m, _ in topics if '/' + t.lstrip('/') == wanted]
        if not found:
            raise BagError('%s has no topic %s; its topics: %s' % (path, topic, listed))
        name, msgtype = found[0]
        if msgtype not in SPEED_MSGTYPES:
            raise BagError('topic %s holds %s, not a speed type (%s)' % (
                name, msgtype, ', '.join(SPEED_MSGTYPES)))
        if type_name is not None and SPEED_MSGTYPES[msgtype] != type_name:
            raise BagError('topic %s holds %s, not %s' % (name, msgtype, type_name))
        return name, msgtype
    found = [(t, m) for t, m, _ in topics if m in SPEED_MSGTYPES
             and (type_name is None or SPEED_MSGTYPES[m] == type_name)]
    if not found:
        raise BagError('%s has no %s topic; its topics: %s' % (
            path, type_name or 'speed (%s)' % ', '.join(SPEED_MSGTYPES.values()), listed))
    if len(found) > 1:
        raise BagError('%s has %d candidate speed topics (%s): choose one with --topic' % (
            path, len(found), ', '.join(t for t, _ in found)))
    return found[0]


def open_speed_bag(path, topic=None, type_name=None):
    """
    Return the :class:`SpeedBag` of the speed topic of the bag at ``path``.

    :param path: a rosbag2 directory (MCAP or sqlite3, with its ``metadata.yaml``) or
        one ``.mcap`` file.
    :param topic: the topic to read (``odom`` and ``/odom`` are the same); None: the
        only one whose type is a speed type.
    :param type_name: the speed type required (``Odometry``, ``TwistStamped``,
        ``Float64``), None for any.
    :raises BagError: a missing or unreadable bag, no such topic, a wrong type.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise BagError('%s: no such bag (a rosbag2 directory or an .mcap file)' % path)
    from rosbags.rosbag2 import Reader
    try:
        reader = Reader(path)
        reader.open()
    except Exception as e:
        mcap = _mcap_file(path)
        if mcap is None:
            raise BagError('cannot read the bag %s: %s' % (path, _one_line(e))) from None
        return _walked(path, mcap, topic, type_name, e)
    try:
        topics = [(c.topic, c.msgtype, c.msgcount) for c in reader.connections]
        name, msgtype = _choose(path, topics, topic, type_name)
        connections = [c for c in reader.connections if c.topic == name]
        count = sum(c.msgcount for c in connections)
        storage = 'sqlite3' if os.path.isdir(path) and any(
            f.endswith('.db3') for f in os.listdir(path)) else 'mcap'
    except BaseException:
        reader.close()
        raise

    def read():
        try:
            for _, stamp, data in reader.messages(connections=connections):
                yield stamp, data
        except BagError:
            raise
        except Exception as e:
            raise BagError('cannot read the bag %s: %s' % (path, _one_line(e))) from None
        finally:
            reader.close()

    return SpeedBag(path, topics, name, msgtype, count, storage, None, read)


def _mcap_file(path):
    """Return the one ``.mcap`` file of ``path`` (a file or a directory), else None."""
    if os.path.isfile(path):
        return path if path.endswith('.mcap') else None
    if os.path.isdir(path):
        files = sorted(f for f in os.listdir(path) if f.endswith('.mcap'))
        if len(files) == 1:
            return os.path.join(path, files[0])
    return None


def _walked(path, mcap, topic, type_name, error):
    """Return the SpeedBag of an MCAP file read record by record (no index needed)."""
    try:
        channels, messages, complete = _walk_mcap(mcap)
    except BagError:
        raise
    except Exception as e:
        raise BagError('cannot read the bag %s: %s' % (path, _one_line(e))) from None
    counts = {}
    for channel, _, _ in messages:
        counts[channel] = counts.get(channel, 0) + 1
    topics = [(t, m, counts.get(cid, 0)) for cid, (t, m) in sorted(channels.items())]
    name, msgtype = _choose(path, topics, topic, type_name)
    ids = {cid for cid, (t, _) in channels.items() if t == name}
    mine = sorted(((stamp, data) for cid, stamp, data in messages if cid in ids),
                  key=lambda m: m[0])
    warning = None
    if not complete:
        warning = ('%s was cut off mid-write (%s): read up to its last complete message, '
                   '%d on %s' % (path, _one_line(error), len(mine), name))
    return SpeedBag(path, topics, name, msgtype, len(mine), 'mcap', warning,
                    lambda: iter(mine))


_MAGIC = b'\x89MCAP0\r\n'
_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _FOOTER = 0x03, 0x04, 0x05, 0x06, 0x02


def _walk_mcap(filename):
    """
    Read an MCAP file record by record, without its index.

    Returns ({channel id: (topic, schema name)}, [(channel id, log time, data)], whether
    the file ended with its footer). A record cut off by the end of the file ends the
    walk; so does a cut-off uncompressed chunk, after its complete records (a compressed
    one cut off is skipped whole). The record layouts are those of the MCAP
    specification (mcap.dev/spec): opcode (1 byte), length (uint64 LE), content.
    """
    with open(filename, 'rb') as f:
        data = f.read()
    if not data.startswith(_MAGIC):
        raise BagError('%s is not an MCAP file (no MCAP magic)' % filename)
    schemas, channels, messages = {}, {}, []
    complete = _records(data, len(_MAGIC), schemas, channels, messages, top=True)
    named = {cid: (topic, schemas.get(sid, '')) for cid, (sid, topic) in channels.items()}
    return named, messages, complete


def _string(buf, at):
    (n,) = struct.unpack_from('<I', buf, at)
    return buf[at + 4:at + 4 + n].decode('utf-8'), at + 4 + n


def _records(buf, at, schemas, channels, messages, top):
    """Walk the records of ``buf`` from ``at``; return True when the footer was reached."""
    end = len(buf)
    while at + 9 <= end:
        opcode = buf[at]
        (length,) = struct.unpack_from('<Q', buf, at + 1)
        start, stop = at + 9, at + 9 + length
        cut = stop > end
        if opcode == _FOOTER and top:
            return True
        if cut and not (opcode == _CHUNK and top):
            return False
        if opcode == _SCHEMA:
            (sid,) = struct.unpack_from('<H', buf, start)
            schemas[sid], _ = _string(buf, start + 2)
        elif opcode == _CHANNEL:
            cid, sid = struct.unpack_from('<HH', buf, start)
            channels[cid] = (sid, _string(buf, start + 4)[0])
        elif opcode == _MESSAGE:
            cid, _, log_time, _ = struct.unpack_from('<HIQQ', buf, start)
            messages.append((cid, log_time, bytes(buf[start + 22:stop])))
        elif opcode == _CHUNK:
            records = _chunk_records(buf, start, min(stop, end))
            if records is not None:
                _records(records, 0, schemas, channels, messages, top=False)
            if cut:
                return False
        at = stop
    return False


def _chunk_records(buf, start, stop):
    """Return the records of a chunk (uncompressed), or None for a cut compressed one."""
    at = start + 8 + 8 + 8 + 4  # start and end time, uncompressed size and crc
    compression, at = _string(buf, at)
    (size,) = struct.unpack_from('<Q', buf, at)
    body = buf[at + 8:min(at + 8 + size, stop)]
    if not compression:
        return body
    if len(body) < size:
        return None
    if compression == 'zstd':
        from backports import zstd
        return zstd.decompress(body)
    if compression == 'lz4':
        import lz4.frame
        return lz4.frame.decompress(body)
    raise BagError('unknown MCAP chunk compression %r' % compression)


class BagWriter:
    """
    A rosbag2 bag being written: one MCAP file and its ``metadata.yaml``.

    :param path: the bag directory to create (it must not exist, as with
        ``ros2 bag record -o``).
    :param topics: [(topic, ROS message type)] the bag will hold.
    :raises BagError: when the directory exists or cannot be created.
    """

    def __init__(self, path, topics):
        """Create the bag directory and open its MCAP file."""
        from rosbags.rosbag2 import StoragePlugin
        from rosbags.rosbag2 import Writer
        path = os.fspath(path)
        if os.path.exists(path):
            raise BagError('%s exists: a bag is written to a new directory' % path)
        store = typestore()
        self.path = path
        self._writer = Writer(path, version=METADATA_VERSION,
                              storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()
        except Exception as e:
            raise BagError('cannot write the bag %s: %s' % (path, _one_line(e))) from None
        self._connections = {topic: self._writer.add_connection(topic, msgtype,
                                                                typestore=store)
                             for topic, msgtype in topics}
        self._types = dict(topics)
        self.count = 0

    def write(self, topic, stamp, data):
        """Write one message of ``topic`` as CDR bytes ``data`` at ``stamp`` (ns)."""
        self._writer.write(self._connections[topic], int(stamp), bytes(data))
        self.count += 1

    def write_message(self, topic, stamp, msg):
        """Write the ``rosbags`` message ``msg`` of ``topic`` at ``stamp`` (ns)."""
        self.write(topic, stamp, typestore().serialize_cdr(msg, self._types[topic]))

    def close(self):
        """Finish the MCAP file (summary, footer) and write ``metadata.yaml``."""
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.close()
