"""
The node's array topics as ``std_msgs/Float64MultiArray``: layouts and data.

Each message is one flat row-major ``data`` array with ``layout.dim`` giving
its shape, outermost first; a label ``kind:name,name,...`` names the rows of
a dimension (the README's "Reading the array topics" shows one decoded
example of each).
"""

import array

import numpy as np
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout

__all__ = ['as_doubles', 'eigen_layout', 'jacobian_layout', 'labelled', 'ranges_message',
           'sweep_messages', 'vector_layout']


def dimension(label, size, stride):
    """Return one ``MultiArrayDimension``."""
    return MultiArrayDimension(label=label, size=size, stride=stride)


def labelled(kind, names):
    """Return a dimension label ``kind:name,name,...`` (``kind`` alone without names)."""
    return kind + ':' + ','.join(names) if names else kind


def as_doubles(values):
    """Return a contiguous float64 numpy array as the array.array a message takes."""
    return array.array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())


def ranges_message(ranges):
    """Return the ``~/stable_speed_ranges`` message: [k, 2] = (low, high) in m/s."""
    k = len(ranges)
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[
        dimension('range', k, 2 * k), dimension('bound:low,high', 2, 2)])
    msg.data = array.array('d', [float(x) for pair in ranges for x in pair])
    return msg


def jacobian_layout(states):
    """Return the [n, n] layout of ``~/jacobian``, rows and columns named by the states."""
    n = len(states)
    return MultiArrayLayout(dim=[dimension(labelled('row', states), n, n * n),
                                 dimension(labelled('column', states), n, n)])


def vector_layout(kind, names):
    """Return the [n] layout of a vector whose entries are named, e.g. ``~/turn``."""
    return MultiArrayLayout(dim=[dimension(labelled(kind, names), len(names), len(names))])


def eigen_layout(modes):
    """Return the [n, 2] layout of ``~/eigenvalues``: a mode name per eigenvalue, (re, im)."""
    n = len(modes)
    return MultiArrayLayout(dim=[dimension(labelled('mode', modes), n, 2 * n),
                                 dimension('part:re,im', 2, 2)])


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
