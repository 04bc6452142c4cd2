"""
ROS 2 parameters of the ``escooter_stability`` node: names, types, descriptors.

This module maps the model's parameter specifications
(:func:`escooter_stability.parameters.parameter_specs`) and the node's own
analysis parameters to ``rcl_interfaces`` descriptors, and converts values
between ROS parameters and Python. It holds no science and no node: the
:mod:`escooter_stability.node` module declares what is listed here.

Conventions:

* Every model parameter keeps its dotted name (``rear_body.mass``). Scalars
  are ``double``, arrays ``double[]`` (``rear_body.inertia`` is
  ``[Ixx, Iyy, Izz, Ixz]``; an empty ``rear_wheel.inertia`` means "derived from
  the torus"), ``suspension.enabled`` is ``bool``.
* The description of each descriptor ends with the unit in brackets; a
  ``FloatingPointRange`` is attached where the model gives a bound (a missing
  side is the largest finite double). The range is a coarse first check: the
  node's validation callback gives the precise reason (for example a mass of
  exactly 0 passes the range but is refused as not positive).
* Integers are accepted for ``double`` parameters and integer lists for
  ``double[]`` (``ros2 param set ... rear_body.mass 80`` works): see
  :func:`coerce_parameter`.
"""

import math
import sys

from escooter_stability.parameters import parameter_specs
from escooter_stability.parameters import PRESETS
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

#: Name of the parameter that selects the preset the model parameters start from.
PRESET = 'preset'
#: Preset used when none is given.
DEFAULT_PRESET = 'seat-exs-es2'

#: Speed message types accepted by ``speed.message_type`` and the field read.
SPEED_MESSAGE_TYPES = {
    'TwistStamped': 'geometry_msgs/msg/TwistStamped (twist.linear.x)',
    'Odometry': 'nav_msgs/msg/Odometry (twist.twist.linear.x)',
    'Float64': 'std_msgs/msg/Float64 (data)',
}
#: Reliability of the speed subscription.
SPEED_RELIABILITIES = ('best_effort', 'reliable')

_DOUBLE_MAX = sys.float_info.max

#: Analysis and interface parameters: (name, default, unit, description,
#: minimum, maximum, read_only, additional_constraints).
ANALYSIS_SPECS = (
    ('sweep.v_min', 0.0, 'm/s', 'Lowest speed of the ~/sweep service and of the '
     'stable speed ranges.', None, None, False, 'finite, below sweep.v_max'),
    ('sweep.v_max', 10.0, 'm/s', 'Highest speed of the ~/sweep service and of the '
     'stable speed ranges.', None, None, False, 'finite, above sweep.v_min'),
    ('sweep.step', 0.01, 'm/s', 'Speed step of the ~/sweep service. The stable speed '
     'ranges use the same grid, coarsened to at most 2001 speeds, and refine every '
     'boundary by root finding.', 0.0, None, False, 'positive'),
    ('sweep.max_points', 20001, '1', 'Largest number of speeds ~/sweep computes; a '
     'larger request is refused with a reason.', 2, 10000001, True, 'read-only'),
    ('speed.topic', 'speed', '-', 'Topic of the measured forward speed (relative '
     'names resolve in the node namespace).', None, None, False, 'a valid topic name'),
    ('speed.message_type', 'TwistStamped', '-', 'Message type on speed.topic: '
     + '; '.join('%s = %s' % kv for kv in SPEED_MESSAGE_TYPES.items()) + '.',
     None, None, False, 'one of ' + ', '.join(SPEED_MESSAGE_TYPES)),
    ('speed.reliability', 'best_effort', '-', 'QoS reliability of the speed '
     'subscription: best_effort matches every publisher (sensor data and reliable '
     'ones); reliable matches only reliable publishers.', None, None, False,
     'one of ' + ', '.join(SPEED_RELIABILITIES)),
    ('speed.timeout', 0.0, 's', 'Age after which the last speed counts as stale '
     '(diagnostics ERROR); 0 disables the check.', 0.0, None, False, '>= 0'),
)


def model_parameter_names():
    """Return the dotted names of the model parameters, in the model's order."""
    return [spec[0] for spec in parameter_specs()]


def analysis_parameter_names():
    """Return the names of the analysis and interface parameters."""
    return [spec[0] for spec in ANALYSIS_SPECS]


def _ros_type(default):
    if isinstance(default, bool):
        return ParameterType.PARAMETER_BOOL
    if isinstance(default, int):
        return ParameterType.PARAMETER_INTEGER
    if isinstance(default, float):
        return ParameterType.PARAMETER_DOUBLE
    if isinstance(default, str):
        return ParameterType.PARAMETER_STRING
    if isinstance(default, (tuple, list)):
        return ParameterType.PARAMETER_DOUBLE_ARRAY
    raise TypeError('no ROS parameter type for %r' % (default,))


def _bounded(value):
    return value is not None and math.isfinite(value)


def _descriptor(name, default, unit, description, minimum, maximum,
                read_only=False, constraints=''):
    kind = _ros_type(default)
    text = description.rstrip()
    if unit and unit not in ('-', ''):
        text += ' [%s]' % unit
    descriptor = ParameterDescriptor(
        name=name, type=kind, description=text, read_only=read_only,
        additional_constraints=constraints)
    if kind == ParameterType.PARAMETER_DOUBLE and (_bounded(minimum) or _bounded(maximum)):
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(minimum) if _bounded(minimum) else -_DOUBLE_MAX,
            to_value=float(maximum) if _bounded(maximum) else _DOUBLE_MAX,
            step=0.0)]
    elif kind == ParameterType.PARAMETER_INTEGER and (
            minimum is not None or maximum is not None):
        descriptor.integer_range = [IntegerRange(
            from_value=int(minimum) if minimum is not None else -2 ** 63,
            to_value=int(maximum) if maximum is not None else 2 ** 63 - 1,
            step=1)]
    return descriptor


def _model_constraints(name, default, minimum, maximum):
    if isinstance(default, bool):
        return 'true or false'
    if name == 'rider.model':
        return 'table or yeadon'
    if isinstance(default, str):
        return 'a path, or empty; checked with the whole set (the rider must build)'
    if isinstance(default, tuple):
        if name.endswith('wheel.inertia'):
            return '[] (derived from the torus) or [Ixx, Iyy] with 0 < Iyy <= 2 Ixx'
        if name.endswith('.inertia'):
            return ('[Ixx, Iyy, Izz, Ixz]: positive definite, principal moments obey '
                    'the triangle inequality')
        return '%d numbers' % len(default)
    parts = ['finite']
    if minimum is not None:
        parts.append('>= %g' % minimum)
    if maximum is not None:
        parts.append('<= %g' % maximum)
    return ', '.join(parts) + '; checked with the whole set (the model must build)'


def model_declarations(base):
    """
    Return [(name, default, descriptor)] for the model parameters.

    :param base: the :class:`~escooter_stability.parameters.ScooterParameters`
        whose values are the defaults (the selected preset).
    """
    out = []
    for name, _, unit, description, minimum, maximum in parameter_specs():
        default = base.get(name)
        descriptor = _descriptor(
            name, default, unit, description, minimum, maximum,
            constraints=_model_constraints(name, default, minimum, maximum))
        out.append((name, to_python(default), descriptor))
    return out


def preset_declaration(default=DEFAULT_PRESET):
    """Return (name, default, descriptor) of the ``preset`` parameter."""
    description = (
        'Named parameter set the model parameters start from: '
        + ', '.join(PRESETS) + '. Setting it (ros2 param set) loads that preset into '
        'every model parameter at once; other parameters set in the same atomic '
        'request are applied on top of it.')
    descriptor = _descriptor(PRESET, default, '-', description, None, None,
                             constraints='one of ' + ', '.join(PRESETS))
    return PRESET, default, descriptor


def analysis_declarations():
    """Return [(name, default, descriptor)] for the analysis and interface parameters."""
    out = []
    for name, default, unit, description, minimum, maximum, read_only, constraints \
            in ANALYSIS_SPECS:
        out.append((name, default, _descriptor(name, default, unit, description,
                                               minimum, maximum, read_only, constraints)))
    return out


def to_python(value):
    """Return ``value`` as a ROS parameter accepts it (tuples become float lists)."""
    if isinstance(value, (tuple, list)):
        return [float(v) for v in value]
    return value


def ros_parameter(name, value):
    """Return an rclpy :class:`Parameter` for ``value`` (float lists as double[])."""
    value = to_python(value)
    if isinstance(value, list):
        return Parameter(name, Parameter.Type.DOUBLE_ARRAY, value)
    return Parameter(name, value=value)


def coerce_parameter(parameter, expected_type):
    """
    Return ``parameter`` converted to ``expected_type`` where that is lossless.

    Integers become doubles and integer lists double lists, for ``double``
    and ``double[]`` parameters; an unset value for a ``double[]`` parameter
    becomes the empty list (what a params file's ``[]`` gives). Anything else
    is returned unchanged (the type check then refuses it with ROS's reason).
    """
    kind = parameter.type_
    if expected_type == ParameterType.PARAMETER_DOUBLE and kind == Parameter.Type.INTEGER:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
    if expected_type == ParameterType.PARAMETER_DOUBLE_ARRAY:
        if kind == Parameter.Type.INTEGER_ARRAY:
            return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY,
                             [float(v) for v in parameter.value])
    return parameter


def parameter_value(parameter):
    """Return the Python value of an rclpy parameter (arrays as tuples)."""
    value = parameter.value
    if parameter.type_ in (Parameter.Type.DOUBLE_ARRAY, Parameter.Type.INTEGER_ARRAY,
                           Parameter.Type.BOOL_ARRAY, Parameter.Type.STRING_ARRAY,
                           Parameter.Type.BYTE_ARRAY):
        return tuple(value)
    return value


def format_value(value):
    """Return a short human-readable rendering of a parameter value."""
    if isinstance(value, (tuple, list)):
        return '[' + ', '.join(format_value(v) for v in value) + ']'
    if isinstance(value, float):
        return '%.6g' % value
    return str(value)
