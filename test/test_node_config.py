"""
The node's parameter declarations, its default params file and its README section agree.

No ROS graph here: these check :mod:`escooter_stability.ros_parameters`,
``config/escooter_params.yaml`` and the README's "ROS interface" section
against :func:`escooter_stability.parameters.parameter_specs`, so that a
parameter added to the model cannot be forgotten in any of them.
"""

import math
import os
import sys

from escooter_stability import ros_parameters as rp
from escooter_stability.parameters import parameter_specs
from escooter_stability.parameters import preset
from escooter_stability.parameters import PRESETS
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
import yaml

PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_config_file_holds_every_parameter_at_its_default():
    """config/escooter_params.yaml: every parameter, at the ES2 defaults."""
    with open(os.path.join(PACKAGE_ROOT, 'config', 'escooter_params.yaml')) as f:
        values = yaml.safe_load(f)['escooter_stability']['ros__parameters']
    expected = {name: default for name, default, *_ in parameter_specs()}
    expected.update({spec[0]: spec[1] for spec in rp.ANALYSIS_SPECS})
    expected['preset'] = rp.DEFAULT_PRESET
    assert set(values) == set(expected), (set(values) ^ set(expected))
    for name, default in expected.items():
        value = values[name]
        if isinstance(default, tuple):
            assert tuple(value) == pytest.approx(default, rel=1e-15, abs=0), name
        elif isinstance(default, float):
            assert isinstance(value, float), (name, value)
            assert value == pytest.approx(default, rel=1e-15, abs=0), name
        else:
            assert value == default, name


def _ros_section():
    with open(os.path.join(PACKAGE_ROOT, 'README.md')) as f:
        text = f.read()
    start = text.index('## ROS interface')
    return text[start:text.index('\n## ', start + 1)]


def test_readme_documents_every_parameter_topic_and_service():
    """The README's ROS interface section has a table row for every parameter."""
    section = _ros_section()
    rows = {line.split('|')[1].strip().strip('`'): line
            for line in section.splitlines() if line.startswith('| `')}
    for name, default, unit, *_ in parameter_specs():
        assert name in rows, name
        if unit not in ('-', ''):
            assert '| %s |' % unit in rows[name], (name, rows[name])
    for spec in rp.ANALYSIS_SPECS:
        assert spec[0] in rows, spec[0]
    assert 'preset' in rows
    for topic in ('~/eigenvalues', '~/is_stable', '~/stability_margin', '~/jacobian',
                  '~/stable_speed_ranges', '~/sweep/eigenvalues', '~/sweep/speeds',
                  '/diagnostics', '~/sweep', '~/reset_parameters'):
        assert '`%s`' % topic in section, topic
    for example in ('ros2 param set /escooter_stability handlebar.inertia_scale 0.5',
                    'ros2 topic echo /escooter_stability/stable_speed_ranges',
                    'ros2 service call /escooter_stability/sweep std_srvs/srv/Trigger'):
        assert example in section, example


def test_descriptors_have_units_types_and_ranges():
    """Every model parameter's descriptor: unit in the description, type, range."""
    declarations = {name: (default, d) for name, default, d in
                    rp.model_declarations(preset('seat-exs-es2'))}
    for name, default, unit, description, minimum, maximum in parameter_specs():
        value, d = declarations[name]
        assert d.name == name and not d.read_only
        if unit not in ('-', ''):
            assert d.description.endswith('[%s]' % unit), d.description
        if isinstance(default, bool):
            assert d.type == ParameterType.PARAMETER_BOOL
        elif isinstance(default, tuple):
            assert d.type == ParameterType.PARAMETER_DOUBLE_ARRAY
            assert value == list(default)
        elif isinstance(default, str):
            assert d.type == ParameterType.PARAMETER_STRING and value == default
            assert d.additional_constraints, name
        else:
            assert d.type == ParameterType.PARAMETER_DOUBLE
            if minimum is None and maximum is None:
                assert not d.floating_point_range, name
            else:
                (r,) = d.floating_point_range
                assert r.from_value == (minimum if minimum is not None else -sys.float_info.max)
                assert r.to_value == (maximum if maximum is not None else sys.float_info.max)
                assert r.step == 0.0
    name, default, d = rp.preset_declaration()
    assert default in PRESETS and all(p in d.additional_constraints for p in PRESETS)


def test_bicycle_preset_declares_its_own_defaults():
    """The defaults come from the selected preset (arrays as float lists)."""
    declarations = {name: value for name, value, _ in
                    rp.model_declarations(preset('meijaard2007-bicycle'))}
    assert declarations['rear_body.mass'] == 85.0
    assert declarations['rear_wheel.inertia'] == [0.0603, 0.12]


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
    assert math.isnan(rp.coerce_parameter(Parameter('m', value=float('nan')),
                                          ParameterType.PARAMETER_DOUBLE).value)
