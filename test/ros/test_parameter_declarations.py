"""
ROS descriptors and value conversion from the specs (no ROS graph).

Checks :mod:`escooter_stability.ros.parameter_declarations` against the specs
(:func:`escooter_stability.ros.core.stability_config.node_specs`).
"""

import sys

from escooter_stability.parameters import MODEL_SPECS
from escooter_stability.parameters import preset
from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros.core.stability_config import node_specs
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter


@pytest.mark.parametrize('spec', node_specs(), ids=lambda s: s.name)
def test_descriptor_states_the_specs_facts(spec):
    """Type, unit, range (exact bounds), exclusive note, constraints, read-only."""
    d = rp.descriptor(spec)
    assert d.name == spec.name and d.read_only == spec.read_only
    assert d.type == rp.ROS_TYPES[spec.kind]
    assert d.description.startswith(spec.meaning)
    if spec.unit not in ('', '-'):
        assert d.description.endswith('[%s]' % spec.unit), d.description
    exclusive = spec.minimum_exclusive or spec.maximum_exclusive
    assert ('Exclusive: the value must be' in d.description) == exclusive, d.description
    assert d.additional_constraints == spec.allowed()
    bounded = spec.minimum is not None or spec.maximum is not None
    if spec.kind == 'double' and bounded:
        (r,) = d.floating_point_range
        assert r.from_value == (spec.minimum if spec.minimum is not None
                                else -sys.float_info.max)
        assert r.to_value == (spec.maximum if spec.maximum is not None
                              else sys.float_info.max)
        assert r.step == 0.0
    else:
        assert not d.floating_point_range
    if spec.kind == 'integer' and bounded:
        (r,) = d.integer_range
        assert (r.from_value, r.to_value, r.step) == (spec.minimum, spec.maximum, 1)
    else:
        assert not d.integer_range


def test_preset_values_are_the_declared_defaults():
    """The defaults come from the selected preset (arrays as float lists)."""
    declared = {name: value for name, value, _ in
                rp.model_declarations(preset('meijaard2007-bicycle'))}
    assert declared['rear_body.mass'] == 85.0
    assert declared['rear_wheel.inertia'] == [0.0603, 0.12]
    assert list(declared) == [s.name for s in MODEL_SPECS]


def test_integers_are_coerced_to_doubles_and_nothing_else_is():
    """``ros2 param set x 80`` (an integer) is taken for 80.0; strings stay strings."""
    p = rp.coerce_parameter(Parameter('m', value=80), ParameterType.PARAMETER_DOUBLE)
    assert p.type_ == Parameter.Type.DOUBLE and p.value == 80.0
    p = rp.coerce_parameter(Parameter('i', value=[1, 2, 3, 0]),
                            ParameterType.PARAMETER_DOUBLE_ARRAY)
    assert p.type_ == Parameter.Type.DOUBLE_ARRAY and p.value == [1.0, 2.0, 3.0, 0.0]
    p = rp.coerce_parameter(Parameter('m', value='80'), ParameterType.PARAMETER_DOUBLE)
    assert p.type_ == Parameter.Type.STRING
    p = rp.coerce_parameter(Parameter('b', value=1), ParameterType.PARAMETER_BOOL)
    assert p.type_ == Parameter.Type.INTEGER


@pytest.mark.parametrize('kind', [Parameter.Type.BOOL_ARRAY, Parameter.Type.INTEGER_ARRAY,
                                  Parameter.Type.STRING_ARRAY, Parameter.Type.BYTE_ARRAY,
                                  Parameter.Type.DOUBLE_ARRAY])
def test_empty_arrays_of_any_element_type_become_double_arrays(kind):
    """``[]`` from YAML or the command line is a bool array: it is taken for double[]."""
    p = rp.coerce_parameter(Parameter('rear_wheel.inertia', kind, []),
                            ParameterType.PARAMETER_DOUBLE_ARRAY)
    assert p.type_ == Parameter.Type.DOUBLE_ARRAY and list(p.value) == []
    # ... but not for a parameter of another type, nor a non-empty bool array.
    p = rp.coerce_parameter(Parameter('x', kind, []), ParameterType.PARAMETER_STRING)
    assert p.type_ == kind
    p = rp.coerce_parameter(Parameter('x', Parameter.Type.BOOL_ARRAY, [True]),
                            ParameterType.PARAMETER_DOUBLE_ARRAY)
    assert p.type_ == Parameter.Type.BOOL_ARRAY


def test_a_request_is_coerced_for_the_nodes_parameters_only():
    types = {'m': ParameterType.PARAMETER_DOUBLE}
    request = [Parameter('m', value=80), Parameter('other', value=3)]
    m, other = rp.coerce_request(request, types)
    assert m.type_ == Parameter.Type.DOUBLE and m.value == 80.0
    assert other is request[1]


def test_a_refusal_is_unsuccessful_with_its_reason_on_one_line():
    result = rp.refusal('mass  -1 is refused:\n  it must be positive')
    assert result.successful is False
    assert result.reason == 'mass -1 is refused: it must be positive'
    assert rp.refusal(ValueError('bad')).reason == 'bad'


def test_request_keys_tell_requests_apart():
    a = [Parameter('m', value=80.0), Parameter('i', Parameter.Type.DOUBLE_ARRAY, [1.0, 2.0])]
    same = [Parameter('m', value=80.0), Parameter('i', Parameter.Type.DOUBLE_ARRAY, [1.0, 2.0])]
    assert rp.request_key(a) == rp.request_key(same)
    hash(rp.request_key(a))
    for other in ([Parameter('m', value=81.0), a[1]], [a[1], a[0]], a[:1],
                  [Parameter('m', value=80), a[1]]):  # an integer is another request
        assert rp.request_key(other) != rp.request_key(a)


class _FailingNode:
    def has_parameter(self, name):
        raise RuntimeError('graph gone')


@pytest.mark.parametrize('atomic', [True, False])
def test_a_failing_request_is_answered_with_the_error(atomic):
    seen = []
    request = [Parameter('m', value=1.0), Parameter('n', value=2.0)]
    result = rp.serve_set_request(_FailingNode(), request, atomic, {}, rp.refusal,
                                  seen.append)
    results = [result] if atomic else result
    assert len(results) == (1 if atomic else 2)
    assert all(not r.successful and r.reason == 'internal error: graph gone'
               for r in results)
    assert [str(e) for e in seen] == ['graph gone']
