"""
The contract between the stability node and its clients, stated once.

The node (:mod:`~escooter_stability.ros.stability_node`, its publishers in
:mod:`~escooter_stability.ros.result_publishers`) and every client (the
``monitor`` subcommand, the test client) take from here:

* the topic names (:data:`RESULT_TOPICS`, relative to the node, and
  :data:`DIAGNOSTICS_TOPIC`) with their message types, and the services
  (:data:`SERVICES`);
* the QoS profiles: :data:`LATCHED_QOS` for the results that describe the
  current model (the latest is kept for late subscribers), :func:`latched_qos`
  for a subscriber that wants a longer history, :data:`DIAGNOSTICS_DEPTH`;
* the name of the node's diagnostics status (:func:`status_name`);
* the array layouts of the ``std_msgs/Float64MultiArray`` topics, each with its
  encoder and its decoder (:data:`__all__` lists them in pairs).

Each array message is one flat row-major ``data`` array with ``layout.dim``
giving its shape, outermost first; a label ``kind:name,name,...`` names the rows
of a dimension (:func:`labelled`, :func:`label_names`; the docs' "Reading the
array topics" shows one decoded example of each).

This module imports rclpy and message types at module level (it is under
``ros/``); the ``monitor`` subcommand imports it only inside its functions, so
the other subcommands never load rclpy.
"""

import array

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Bool
from std_msgs.msg import Float64
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout
from std_srvs.srv import Trigger

__all__ = [
    # topics, services, QoS, diagnostics
    'DIAGNOSTICS_DEPTH', 'DIAGNOSTICS_TOPIC', 'DIAGNOSTICS_TYPE', 'LATCHED_QOS',
    'RESULT_TOPICS', 'SERVICES',
    'SIMULATION_STATUS', 'STABILITY_STATUS', 'find_status', 'latched_qos', 'node_topic',
    'status_level', 'status_name', 'status_of',
    # labels and the generic decoder
    'array_of', 'as_doubles', 'label_names', 'labelled',
    # encoders and decoders, per layout
    'eigen_layout', 'eigenvalues_message', 'eigenvalues_of',
    'jacobian_layout', 'jacobian_message', 'jacobian_of',
    'ranges_message', 'ranges_of',
    'TURN_LAYOUT', 'TURN_QUANTITIES', 'turn_message', 'turn_of',
    'vector_layout', 'vector_of',
    'sweep_messages', 'sweep_of',
]


# -- topics, services, QoS and the diagnostics status name -------------------------------
def latched_qos(depth=1):
    """Return the latched QoS (reliable, transient local) keeping the last ``depth``."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: QoS of the results that describe the current model: the latest one is kept
#: for late subscribers. A subscriber with this profile gets the latest result at once.
LATCHED_QOS = latched_qos()

#: The node's result topics (relative to the node: ``~/NAME``), all latched, and their types.
RESULT_TOPICS = {
    'eigenvalues': Float64MultiArray,
    'is_stable': Bool,
    'stability_margin': Float64,
    'jacobian': Float64MultiArray,
    'stable_speed_ranges': Float64MultiArray,
    'turn': Float64MultiArray,
    'sweep/eigenvalues': Float64MultiArray,
    'sweep/speeds': Float64MultiArray,
}

#: The node's own services (relative to the node) and their types.
SERVICES = {'sweep': Trigger, 'reset_parameters': Trigger}

#: Where both nodes publish their ``diagnostic_msgs/DiagnosticArray``, and its depth.
DIAGNOSTICS_TOPIC = '/diagnostics'
DIAGNOSTICS_DEPTH = 10
DIAGNOSTICS_TYPE = DiagnosticArray

#: What the status of each node is about: its name is ``NODE: WHAT`` (:func:`status_name`).
STABILITY_STATUS = 'self-stability'
SIMULATION_STATUS = 'simulation'


def node_topic(node, name):
    """Return the full name of topic or service ``name`` (a key above) of ``node``."""
    return node.rstrip('/') + '/' + name


def status_name(node, what=STABILITY_STATUS):
    """
    Return the name of the diagnostics status of ``node``: ``BASE: what``.

    ``node`` is the node's name (``Node.get_name()``) or its full name
    (``/ns/escooter_stability``); the status names the node by its base name.
    """
    return node.rstrip('/').rsplit('/', 1)[-1] + ': ' + what


def status_level(status):
    """Return the level of a ``DiagnosticStatus`` as an int (rclpy gives a byte)."""
    level = status.level
    return level[0] if isinstance(level, (bytes, bytearray)) else int(level)


def status_of(status):
    """Return (level, message, {key: value}) of a ``DiagnosticStatus``."""
    return status_level(status), status.message, {kv.key: kv.value for kv in status.values}


def find_status(msg, node, what=STABILITY_STATUS):
    """Return the status of ``node`` in the ``DiagnosticArray`` ``msg``, or None."""
    name = status_name(node, what)
    for status in msg.status:
        if status.name == name:
            return status
    return None


# -- labels and the generic decoder ------------------------------------------------------
def dimension(label, size, stride):
    """Return one ``MultiArrayDimension``."""
    return MultiArrayDimension(label=label, size=size, stride=stride)


def labelled(kind, names):
    """Return a dimension label ``kind:name,name,...`` (``kind`` alone without names)."""
    return kind + ':' + ','.join(names) if names else kind


def label_names(label):
    """Return the names of a ``kind:name,name,...`` label ([] for ``kind`` alone)."""
    return label.split(':', 1)[1].split(',') if ':' in label else []


def as_doubles(values):
    """Return a contiguous float64 numpy array as the array.array a message takes."""
    return array.array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())


def array_of(msg):
    """Return (numpy array shaped by the layout, [dimension labels]) of an array message."""
    shape = [d.size for d in msg.layout.dim]
    data = np.asarray(msg.data, dtype=float)
    return data.reshape(shape), [d.label for d in msg.layout.dim]


# -- ~/eigenvalues [n, 2] -----------------------------------------------------------------
def eigen_layout(modes):
    """Return the [n, 2] layout of ``~/eigenvalues``: a mode name per eigenvalue, (re, im)."""
    n = len(modes)
    return MultiArrayLayout(dim=[dimension(labelled('mode', modes), n, 2 * n),
                                 dimension('part:re,im', 2, 2)])


def eigenvalues_message(modes, eigenvalues):
    """Return an ``~/eigenvalues`` message of complex ``eigenvalues`` named by ``modes``."""
    msg = Float64MultiArray()
    msg.layout = eigen_layout(tuple(modes))
    msg.data = as_doubles(np.ascontiguousarray(eigenvalues, dtype=np.complex128)
                          .view(np.float64))
    return msg


def eigenvalues_of(msg):
    """Return [(mode name, complex eigenvalue)] of an ``~/eigenvalues`` message."""
    dims = msg.layout.dim
    names = label_names(dims[0].label) if dims else []
    data = list(msg.data)
    values = [complex(data[2 * i], data[2 * i + 1]) for i in range(len(data) // 2)]
    names += [''] * (len(values) - len(names))
    return list(zip(names, values))


# -- ~/jacobian [n, n] --------------------------------------------------------------------
def jacobian_layout(states):
    """Return the [n, n] layout of ``~/jacobian``, rows and columns named by the states."""
    n = len(states)
    return MultiArrayLayout(dim=[dimension(labelled('row', states), n, n * n),
                                 dimension(labelled('column', states), n, n)])


def jacobian_message(states, jacobian):
    """Return a ``~/jacobian`` message of the [n, n] ``jacobian`` over ``states``."""
    msg = Float64MultiArray()
    msg.layout = jacobian_layout(tuple(states))
    msg.data = as_doubles(jacobian)
    return msg


def jacobian_of(msg):
    """Return (the [n, n] Jacobian, [state names]) of a ``~/jacobian`` message."""
    values, labels = array_of(msg)
    return values, label_names(labels[0])


# -- ~/stable_speed_ranges [k, 2] ----------------------------------------------------------
def ranges_message(ranges):
    """Return the ``~/stable_speed_ranges`` message: [k, 2] = (low, high) in m/s."""
    k = len(ranges)
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[
        dimension('range', k, 2 * k), dimension('bound:low,high', 2, 2)])
    msg.data = array.array('d', [float(x) for pair in ranges for x in pair])
    return msg


def ranges_of(msg):
    """Return [(low, high)] of a ``~/stable_speed_ranges`` message."""
    data = list(msg.data)
    return [(data[i], data[i + 1]) for i in range(0, len(data) - 1, 2)]


# -- named vectors [n], ~/turn -------------------------------------------------------------
def vector_layout(kind, names):
    """Return the [n] layout of a vector whose entries are named, e.g. ``~/turn``."""
    return MultiArrayLayout(dim=[dimension(labelled(kind, names), len(names), len(names))])


def vector_of(msg):
    """Return {name: value} of a named vector message (:func:`vector_layout`)."""
    return dict(zip(label_names(msg.layout.dim[0].label), (float(x) for x in msg.data)))


#: Layout of ``~/turn``: lean, steer (rad), steer torque (N m), curvature (1/m).
TURN_QUANTITIES = ('lean', 'steer', 'steer_torque', 'curvature')
TURN_LAYOUT = vector_layout('quantity', TURN_QUANTITIES)


def turn_message(turn, msg=None):
    """Return (or fill ``msg`` as) the ``~/turn`` message of ``turn`` (lean, steer, ...)."""
    msg = Float64MultiArray() if msg is None else msg
    msg.layout = TURN_LAYOUT
    msg.data = [float(getattr(turn, name)) for name in TURN_QUANTITIES]
    return msg


def turn_of(msg):
    """Return {quantity: value} of a ``~/turn`` message (:data:`TURN_QUANTITIES`)."""
    return vector_of(msg)


# -- ~/sweep/eigenvalues [N, n, 2] and ~/sweep/speeds [N] ---------------------------------
def sweep_messages(sweep):
    """Return the ``~/sweep/eigenvalues`` [N, n, 2] and ``~/sweep/speeds`` [N] messages."""
    speeds = np.asarray(sweep.speeds, dtype=np.float64)
    eig = np.ascontiguousarray(sweep.eigenvalues, dtype=np.complex128)
    count, n = eig.shape
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[
        dimension('speed', count, count * n * 2),
        dimension(labelled('mode', tuple(sweep.modes)), n, n * 2),
        dimension('part:re,im', 2, 2)])
    msg.data = as_doubles(eig.view(np.float64))
    speeds_msg = Float64MultiArray()
    speeds_msg.layout = MultiArrayLayout(dim=[dimension('speed', count, count)])
    speeds_msg.data = as_doubles(speeds)
    return msg, speeds_msg


def sweep_of(msg, speeds_msg):
    """Return (speeds [N], [mode names], complex eigenvalues [N, n]) of a sweep's messages."""
    values, labels = array_of(msg)
    speeds = np.asarray(speeds_msg.data, dtype=float)
    return speeds, label_names(labels[1]), values[..., 0] + 1j * values[..., 1]
