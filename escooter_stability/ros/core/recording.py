"""
What the simulator publishes and records, without ROS: its readings and their messages.

The simulator node (:mod:`escooter_stability.ros.simulator_node`) publishes, at each
output time, ``odom`` (nav_msgs/Odometry) and ``joint_states`` (sensor_msgs/JointState)
filled from :func:`readings`; with ``record.path`` it also writes them, and the
``cmd_vel`` it receives, to a bag (:class:`~.bags.BagWriter`). ``simulate --bag OUT``
writes the same three topics from an offline run (:func:`record_response`), the
messages built here as ``rosbags`` messages (:func:`odometry`, :func:`joint_state`,
:func:`twist`), so both bags are read the same way by ``replay``.
"""

import math

import numpy as np

__all__ = ['JOINTS', 'RECORDED_TOPICS', 'joint_state', 'odometry', 'readings',
           'record_response', 'twist']

#: Joints of ``joint_states``: (name, coordinate).
JOINTS = (('lean', 'phi_b'), ('steer', 'delta'), ('pitch', 'theta_b'),
          ('rear_wheel', 'theta_R'), ('front_wheel', 'theta_F'),
          ('front_suspension', 's'), ('rear_suspension', 'theta_SR'))

#: The topics the simulator records and their types.
RECORDED_TOPICS = (('odom', 'nav_msgs/msg/Odometry'),
                   ('joint_states', 'sensor_msgs/msg/JointState'),
                   ('cmd_vel', 'geometry_msgs/msg/Twist'))


def readings(position, velocity, rear_contact, forward_speed):
    """
    Return the sensor readings of one simulated instant.

    :param position: ``position(coordinate)`` -> value (a coordinate of Eq. (1) the
        simulation does not carry, ``s`` or ``theta_SR`` when rigid, has its fixed value).
    :param velocity: ``velocity(coordinate)`` -> its time derivative (0 when fixed).
    :param rear_contact: (x, y) of the rear contact point P in the ground plane (m).
    :param forward_speed: speed of P along the heading (m/s), the odometry's
        twist.linear.x; the yaw rate psi_b' is its twist.angular.z.
    :returns: {'x', 'y', 'heading', 'speed', 'yaw_rate', 'joints': [(name, position,
        velocity)]}.
    """
    return {'x': float(rear_contact[0]), 'y': float(rear_contact[1]),
            'heading': float(position('psi_b')), 'speed': float(forward_speed),
            'yaw_rate': float(velocity('psi_b')),
            'joints': [(name, float(position(c)), float(velocity(c))) for name, c in JOINTS]}


def _stamp(store, ns):
    time = store.types['builtin_interfaces/msg/Time']
    return time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def _header(store, ns, frame):
    return store.types['std_msgs/msg/Header'](stamp=_stamp(store, ns), frame_id=frame)


def _vector(store, x=0.0, y=0.0, z=0.0):
    return store.types['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)


def odometry(store, ns, reading, frame_id='odom', child_frame_id='base_link'):
    """Return the ``rosbags`` nav_msgs/Odometry of a :func:`readings` result at ``ns``."""
    t = store.types
    half = reading['heading'] / 2
    pose = t['geometry_msgs/msg/Pose'](
        position=t['geometry_msgs/msg/Point'](x=reading['x'], y=reading['y'], z=0.0),
        orientation=t['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=math.sin(half),
                                                      w=math.cos(half)))
    moving = t['geometry_msgs/msg/Twist'](linear=_vector(store, reading['speed']),
                                          angular=_vector(store, z=reading['yaw_rate']))
    return t['nav_msgs/msg/Odometry'](
        header=_header(store, ns, frame_id), child_frame_id=child_frame_id,
        pose=t['geometry_msgs/msg/PoseWithCovariance'](pose=pose,
                                                       covariance=np.zeros(36)),
        twist=t['geometry_msgs/msg/TwistWithCovariance'](twist=moving,
                                                         covariance=np.zeros(36)))


def joint_state(store, ns, reading):
    """Return the ``rosbags`` sensor_msgs/JointState of a :func:`readings` result."""
    joints = reading['joints']
    return store.types['sensor_msgs/msg/JointState'](
        header=_header(store, ns, ''), name=[j[0] for j in joints],
        position=np.array([j[1] for j in joints]), velocity=np.array([j[2] for j in joints]),
        effort=np.zeros(0))


def twist(store, speed):
    """Return the ``rosbags`` geometry_msgs/Twist of a speed command (m/s)."""
    return store.types['geometry_msgs/msg/Twist'](linear=_vector(store, float(speed)),
                                                  angular=_vector(store))


def record_response(path, response, command, start_ns=0):
    """
    Write a simulated ride to a new bag at ``path``: odom, joint_states, cmd_vel.

    :param response: a :class:`~escooter_stability.simulation.NonlinearResponse`
        (its coordinates, speeds, contacts and forward speed at each time).
    :param command: the speed command (m/s), written once on ``cmd_vel`` at the start.
    :param start_ns: the bag time of t = 0 (ns).
    :returns: the number of messages written.
    """
    from .bags import BagWriter
    from .bags import typestore
    store = typestore()
    writer = BagWriter(path, RECORDED_TOPICS)
    try:
        writer.write_message('cmd_vel', start_ns, twist(store, command))
        for k, t in enumerate(response.time):
            ns = start_ns + int(round(float(t) * 1e9))
            reading = readings(lambda c: response.coordinates[c][k],
                               lambda c: response.velocities[c][k],
                               (response.contacts['rear_x'][k], response.contacts['rear_y'][k]),
                               response.forward_speed[k])
            writer.write_message('odom', ns, odometry(store, ns, reading))
            writer.write_message('joint_states', ns, joint_state(store, ns, reading))
    finally:
        writer.close()
    return writer.count
