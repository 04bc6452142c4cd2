"""
ROS 2 parameters from the specs: descriptors, declaration, value conversion.

This module turns :class:`~escooter_stability.specs.Spec` records into
``rcl_interfaces`` descriptors and declares them on any rclpy node
(:func:`declare`), so that every node of the package (the stability node, a
simulator) declares the same model parameters the same way. It holds no
science: the facts are in the specs.

Conventions:

* ``double`` and ``integer`` specs with bounds get a ``FloatingPointRange`` /
  ``IntegerRange`` with exactly the spec's bounds (a missing side is the
  largest finite double). A range is inclusive; where the spec's bound is
  exclusive the description says so, and validation (:meth:`Spec.check`)
  refuses the bound itself.
* The description is the spec's meaning, then the exclusive note, then the
  unit in brackets; ``additional_constraints`` is :meth:`Spec.allowed`.
* Integers are accepted for ``double`` parameters, integer lists and empty
  lists of any element type for ``double[]`` (:func:`coerce_parameter`).
"""

import array
import sys

from escooter_stability.parameters import MODEL_SPECS
from escooter_stability.parameters import preset as make_preset
from escooter_stability.parameters import PRESETS
from escooter_stability.ros.rclpy_private import parameter_overrides
from escooter_stability.specs import closest_names
from escooter_stability.specs import format_value  # noqa: F401 - re-exported
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.exceptions import InvalidParameterValueException
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.parameter import Parameter

_DOUBLE_MAX = sys.float_info.max
_INT_MIN, _INT_MAX = -2 ** 63, 2 ** 63 - 1

#: ROS parameter type of each spec type.
ROS_TYPES = {
    'double': ParameterType.PARAMETER_DOUBLE,
    'double[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'integer': ParameterType.PARAMETER_INTEGER,
    'bool': ParameterType.PARAMETER_BOOL,
    'string': ParameterType.PARAMETER_STRING,
}

_ARRAY_TYPES = (Parameter.Type.DOUBLE_ARRAY, Parameter.Type.INTEGER_ARRAY,
                Parameter.Type.BOOL_ARRAY, Parameter.Type.STRING_ARRAY,
                Parameter.Type.BYTE_ARRAY)


class DeclarationError(RuntimeError):
    """A value given at start has the wrong type for its parameter."""


def descriptor(spec):
    """Return the ``ParameterDescriptor`` of ``spec``."""
    text = spec.meaning.rstrip()
    if spec.exclusive_note():
        text += ' ' + spec.exclusive_note()
    if spec.unit not in ('-', ''):
        text += ' [%s]' % spec.unit
    d = ParameterDescriptor(name=spec.name, type=ROS_TYPES[spec.kind], description=text,
                            read_only=spec.read_only, additional_constraints=spec.allowed())
    lo, hi = spec.minimum, spec.maximum
    if lo is None and hi is None:
        return d
    if spec.kind == 'double':
        d.floating_point_range = [FloatingPointRange(
            from_value=float(lo) if lo is not None else -_DOUBLE_MAX,
            to_value=float(hi) if hi is not None else _DOUBLE_MAX, step=0.0)]
    elif spec.kind == 'integer':
        d.integer_range = [IntegerRange(
            from_value=int(lo) if lo is not None else _INT_MIN,
            to_value=int(hi) if hi is not None else _INT_MAX, step=1)]
    return d


def declarations(specs, defaults=None):
    """
    Return [(name, default, descriptor)] for ``specs``, defaults as ROS takes them.

    :param defaults: {name: value} overriding the specs' defaults (a preset's values).
    """
    defaults = defaults or {}
    return [(s.name, to_python(defaults.get(s.name, s.default)), descriptor(s))
            for s in specs]


def model_declarations(base):
    """Return :func:`declarations` of the model parameters with ``base``'s values."""
    return declarations(MODEL_SPECS, base.as_dict())


def declare(node, declared, refused=None):
    """
    Declare ``declared`` ([(name, default, descriptor)]) on ``node``; return {name: value}.

    Start-up values (``-p``, params files) are coerced first as
    :func:`coerce_parameter` does, so that ``80`` for a double and ``[]`` for a
    ``double[]`` work at start as at run time. Arrays come back as tuples.

    :param refused: a list; a start-up value of the right type outside its range
        is then not fatal: the parameter is declared with its default and
        (name, the value given) is appended.
    :raises DeclarationError: a start-up value has the wrong type, or (without
        ``refused``) a value outside its range.
    """
    overrides = parameter_overrides(node)
    values = {}
    for name, default, d in declared:
        given = None
        if name in overrides:
            given = overrides[name] = coerce_parameter(overrides[name], d.type)
            if refused is not None and given.type_ == Parameter.Type(d.type) \
                    and not _in_range(given.value, d):
                refused.append((name, parameter_value(given)))
                del overrides[name]
                given = None
        try:
            if d.type == ParameterType.PARAMETER_DOUBLE_ARRAY:
                if given is not None and given.type_ == Parameter.Type.DOUBLE_ARRAY \
                        and len(given.value) == 0:
                    # rclpy would re-type an empty override from its value (as a byte
                    # array): take it out and set [] after declaring the type.
                    del overrides[name]
                    default = []
                # An empty list has no type of its own: declare the type, then the value.
                value = node.declare_parameter(name, Parameter.Type.DOUBLE_ARRAY, d).value
                if value is None:  # nothing given at start, or []
                    node.set_parameters([ros_parameter(name, default)])
                    value = default
                values[name] = tuple(value)
            else:
                values[name] = node.declare_parameter(name, default, d).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as e:
            raise DeclarationError('parameter %s: %s' % (name, e)) from None
    return values


def _in_range(value, d):
    """Tell whether a value of the right type is within descriptor ``d``'s range."""
    for r in list(d.floating_point_range) + list(d.integer_range):
        if not r.from_value <= value <= r.to_value:
            return False
    return True


def unknown_overrides(node):
    """
    Return the start-up values of ``node`` for parameters it does not declare, as text.

    One item per name, with the closest declared names, e.g. ``foo`` or
    ``rear_body.mas (did you mean rear_body.mass?)``; ``qos_overrides.*`` are
    rclpy's own and not listed.
    """
    known = node.list_parameters([], 0).names
    out = []
    for name in sorted(parameter_overrides(node)):
        if node.has_parameter(name) or name.startswith('qos_overrides.'):
            continue
        close = closest_names(name, known)
        out.append(name + (' (did you mean %s?)' % close if close else ''))
    return out


def declare_from_preset(node, preset_spec, specs, refused=None):
    """
    Declare ``preset_spec``, then ``specs`` with the chosen preset's values as defaults.

    The preset decides every other default, so it is declared (and its start-up
    value read) first. Shared by the package's nodes.

    :param refused: as for :func:`declare` (values outside their range).
    :returns: ({name: value} of everything declared, the preset included;
        {name: ROS parameter type}).
    :raises DeclarationError: a start-up value has the wrong type, or the preset is
        unknown.
    """
    preset_declaration = declarations([preset_spec])
    chosen = declare(node, preset_declaration)[preset_spec.name]
    if chosen not in PRESETS:
        raise DeclarationError('unknown preset %r; known: %s' % (chosen, ', '.join(PRESETS)))
    declared = declarations(specs, make_preset(chosen).as_dict())
    values = {preset_spec.name: chosen}
    values.update(declare(node, declared, refused))
    return values, {name: d.type for name, _, d in preset_declaration + declared}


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
    and ``double[]`` parameters; an empty list of any element type (``[]``
    in YAML or on the command line is read as a bool array) becomes the empty
    double list, as does an unset value. Anything else is returned unchanged
    (the type check then refuses it with ROS's reason).
    """
    kind = parameter.type_
    if expected_type == ParameterType.PARAMETER_DOUBLE and kind == Parameter.Type.INTEGER:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
    if expected_type == ParameterType.PARAMETER_DOUBLE_ARRAY:
        if kind == Parameter.Type.INTEGER_ARRAY:
            return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY,
                             [float(v) for v in parameter.value])
        empty = kind == Parameter.Type.NOT_SET or (
            kind in _ARRAY_TYPES and len(parameter.value) == 0)
        if empty and kind != Parameter.Type.DOUBLE_ARRAY:
            return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY, [])
    return parameter


def parameter_value(parameter):
    """Return the Python value of an rclpy parameter (arrays as tuples)."""
    value = parameter.value
    if parameter.type_ in _ARRAY_TYPES:
        return tuple(value)
    return value


def coerce_request(parameters, types):
    """
    Return the parameters of a request with :func:`coerce_parameter` applied (pre-set).

    :param types: {name: ROS parameter type} of the node's parameters; others pass
        unchanged.
    """
    return [coerce_parameter(p, types[p.name]) if p.name in types else p for p in parameters]


def refusal(reason):
    """Return the ``SetParametersResult`` refusing an update, ``reason`` on one line."""
    return SetParametersResult(successful=False, reason=' '.join(str(reason).split()))


def request_key(parameters):
    """Return a hashable key of a request: its (name, type, value) in order."""
    key = []
    for p in parameters:
        value = p.value
        if isinstance(value, (list, array.array)):
            value = tuple(value)
        key.append((p.name, p.type_, value))
    return tuple(key)


def _same(a, b):
    if isinstance(a, (list, tuple, array.array)) or isinstance(b, (list, tuple, array.array)):
        return a is not None and b is not None and list(a) == list(b)
    return a == b


def _triage(node, parameter, specs):
    """
    Return (kind, reason) for one parameter of a request, judged on its own.

    kind is 'unchanged' (read-only, same value), 'refused' or 'ok'; reason is the
    spec's refusal (None when rclpy is to give its own).
    """
    name = parameter.name
    if not node.has_parameter(name):
        known = node.list_parameters([], 0).names
        close = closest_names(name, known)
        return 'refused', 'parameter %r is not declared by %s%s' % (
            name, node.get_fully_qualified_name(),
            '; did you mean %s?' % close if close
            else " ('ros2 param list' lists them)")
    d = node.describe_parameter(name)
    p = coerce_parameter(parameter, d.type)
    if d.read_only:
        same = _same(p.value, node.get_parameter(name).value)
        return ('unchanged', None) if same else ('refused', None)
    if p.type_ != Parameter.Type(d.type):
        return 'refused', None
    spec = specs.get(name)
    if spec is not None:
        try:
            spec.check(parameter_value(p))
        except ValueError as e:
            return 'refused', str(e)
    return 'ok', None


def set_request(node, parameters, atomic, specs, refuse):
    """
    Apply one ``~/set_parameters`` (or atomic) request as a whole; return its result(s).

    A read-only parameter given its current value is a success that changes
    nothing, so that a dump loads back. A value outside its spec is refused
    with the spec's reason (``refuse(reason)`` makes the result), before
    rclpy's range check could give its terser one. In a non-atomic request,
    the parameters that are refused on their own get their reasons one by one;
    the others are first tried together, as one atomic update, so that values
    that are only valid together (a file's) all apply whatever their order.
    When they are refused together, they are set one by one in order, as
    rclpy does.

    :param specs: {name: Spec} of the parameters the node checks.
    :param refuse: callable(reason) -> ``SetParametersResult`` of a refusal.
    """
    triage = [_triage(node, p, specs) for p in parameters]
    unchanged = SetParametersResult(successful=True, reason='unchanged (read-only)')
    if atomic:
        for kind, reason in triage:
            if reason is not None:
                return refuse(reason)
        rest = [p for p, (kind, _) in zip(parameters, triage) if kind != 'unchanged']
        return _set_together(node, rest) if rest else unchanged
    results = [unchanged if kind == 'unchanged' else refuse(reason) if reason else None
               for kind, reason in triage]
    together = [i for i, (kind, _) in enumerate(triage) if kind == 'ok']
    if len(together) > 1:
        result = _set_together(node, [parameters[i] for i in together])
        if result.successful:
            for i in together:
                results[i] = SetParametersResult(successful=True, reason=result.reason)
    for i, p in enumerate(parameters):
        if results[i] is None:
            results[i] = _set_together(node, [p])
    return results


def serve_set_request(node, parameters, atomic, specs, refuse, on_error=None):
    """
    Return :func:`set_request`, or a failure for every parameter if it raises.

    The ``~/set_parameters`` services must answer, never crash: an unexpected
    exception is handed to ``on_error(exception)`` (if given) and answered
    ``internal error: ...``.
    """
    try:
        return set_request(node, parameters, atomic, specs, refuse)
    except Exception as e:
        if on_error is not None:
            on_error(e)
        failed = SetParametersResult(successful=False, reason='internal error: %s' % e)
        return failed if atomic else [failed] * len(parameters)


def _set_together(node, parameters):
    try:
        return node.set_parameters_atomically(parameters)
    except ParameterNotDeclaredException as e:
        return SetParametersResult(successful=False, reason=str(e))
