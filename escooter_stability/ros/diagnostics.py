"""
The ``/diagnostics`` message of the package's nodes (``diagnostic_msgs/DiagnosticArray``).

Both nodes (:mod:`~escooter_stability.ros.stability_node`,
:mod:`~escooter_stability.ros.simulator_node`) report one ``DiagnosticStatus``
each; they decide its level, message and key/values without ROS
(:mod:`escooter_stability.ros.core.status`) and build the message here. A level is
named as ``DiagnosticStatus`` names it: ``'OK'``, ``'WARN'``, ``'ERROR'`` (or
``'STALE'``).
"""

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue

__all__ = ['LEVELS', 'diagnostic_array']

#: The level names and their ``DiagnosticStatus`` byte.
LEVELS = {name: getattr(DiagnosticStatus, name) for name in ('OK', 'WARN', 'ERROR', 'STALE')}


def diagnostic_array(stamp, level, name, message, hardware_id, values):
    """
    Return a ``DiagnosticArray`` of one status.

    :param stamp: the header stamp (``builtin_interfaces/Time``).
    :param level: a key of :data:`LEVELS`.
    :param values: [(key, text)] in the order to publish.
    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [DiagnosticStatus(
        level=LEVELS[level], name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=k, value=v) for k, v in values])]
    return msg
