"""
Hand-made speed bags, written with ``rosbags`` directly (not the package's BagWriter).

:func:`write_speed_bag` writes a sequence of (time, speed, yaw rate) as one topic of
Odometry, TwistStamped or Float64 messages, in MCAP or sqlite3 storage.
"""

from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
MSGTYPES = {'Odometry': 'nav_msgs/msg/Odometry',
            'TwistStamped': 'geometry_msgs/msg/TwistStamped',
            'Float64': 'std_msgs/msg/Float64'}


def _header(ns):
    return T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id='odom')


def _twist(v, yaw):
    vector = T['geometry_msgs/msg/Vector3']
    return T['geometry_msgs/msg/Twist'](linear=vector(x=v, y=0.0, z=0.0),
                                        angular=vector(x=0.0, y=0.0, z=yaw))


def speed_message(type_name, ns, v, yaw=0.0):
    """Return a ``rosbags`` message of ``type_name`` carrying speed ``v`` (and yaw rate)."""
    import numpy as np
    if type_name == 'Float64':
        return T['std_msgs/msg/Float64'](data=v)
    if type_name == 'TwistStamped':
        return T['geometry_msgs/msg/TwistStamped'](header=_header(ns), twist=_twist(v, yaw))
    pose = T['geometry_msgs/msg/Pose'](
        position=T['geometry_msgs/msg/Point'](x=0.0, y=0.0, z=0.0),
        orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))
    return T['nav_msgs/msg/Odometry'](
        header=_header(ns), child_frame_id='base_link',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](twist=_twist(v, yaw),
                                                         covariance=np.zeros(36)))


def write_speed_bag(path, type_name, samples, topic='/speed', storage='mcap',
                    extra_topics=()):
    """
    Write ``samples`` [(time s, speed[, yaw rate])] to a new bag at ``path``.

    :param extra_topics: [(topic, type name)] of further speed topics, each with the
        same samples (for the autodetection tests).
    """
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    writer = Writer(path, version=8, storage_plugin=plugin)
    writer.open()
    topics = [(topic, type_name)] + list(extra_topics)
    connections = [(writer.add_connection(t, MSGTYPES[n], typestore=STORE), n)
                   for t, n in topics]
    for sample in samples:
        t, v = sample[0], sample[1]
        yaw = sample[2] if len(sample) > 2 else 0.0
        ns = 10**9 + int(round(t * 1e9))
        for connection, name in connections:
            writer.write(connection, ns, STORE.serialize_cdr(
                speed_message(name, ns, v, yaw), MSGTYPES[name]))
    writer.close()
    return path
