"""
The launch stand-ins refuse what launch_ros refuses (issue 25, defect 4).

One test per rule of :mod:`support.launch_stubs`; each names the function of
launch_ros (Jazzy) whose behaviour it models. The stubs are there so that the
launch files' tests fail where ``ros2 launch`` fails.
"""

import os
import types

import pytest
from support import launch_stubs as stubs
import yaml


def context(**configurations):
    return types.SimpleNamespace(launch_configurations=configurations, environment={})


def evaluated(parameters, **configurations):
    """normalize_parameters then evaluate_parameter_dict of one dict."""
    (normalized,) = stubs.normalize_parameters([parameters])
    return stubs.evaluate_dict(context(**configurations), normalized)


def test_an_empty_list_is_refused():
    """evaluate_parameter_dict: ``[]`` normalises to ``()``, not an allowed value type."""
    with pytest.raises(TypeError, match=r"Expected 'value' to be one of \[float, int, str, "
                                        r"bool, bytes\], but got '\(\)' of type tuple"):
        evaluated({'rear_wheel.inertia': []})


@pytest.mark.parametrize('value', [[1, 'a'], ['a', 2.5], [True, 1], [False, 'x']])
def test_a_mixed_list_is_refused(value):
    """_normalize_parameter_array_value reads it as YAML texts; then not uniform."""
    with pytest.raises(TypeError, match='uniform type'):
        evaluated({'mixed': value})


@pytest.mark.parametrize('value, expected', [
    ([1, 2], (1, 2)), ([1, 2.5], (1.0, 2.5)), ([0.5, 1.5], (0.5, 1.5)),
    ([True, False], (True, False)), (['a', 'b'], ('a', 'b')), (['1', 'a'], ('1', 'a'))])
def test_a_uniform_list_is_kept_ints_with_floats_become_floats(value, expected):
    result = evaluated({'list': value})['list']
    assert result == expected and [type(x) for x in result] == [type(x) for x in expected]


def test_nested_dicts_are_flattened_with_dots():
    """normalize_parameter_dict: {'a': {'b': 1}} is the parameter a.b."""
    assert evaluated({'rear_wheel': {'radius': 0.1, 'inertia': [0.1, 0.2]}, 'gravity': 9.81}) \
        == {'rear_wheel.radius': 0.1, 'rear_wheel.inertia': (0.1, 0.2), 'gravity': 9.81}


@pytest.mark.parametrize('value', [None, {1, 2}, object()])
def test_a_value_of_another_type_is_refused(value):
    """normalize_parameter_dict: scalars are float, int, str, bool, bytes."""
    with pytest.raises(TypeError, match='Unexpected type for parameter value'):
        evaluated({'x': value})


@pytest.mark.parametrize('value', [[None], [1, None], [object()]])
def test_a_list_item_of_another_type_is_refused(value):
    with pytest.raises(TypeError, match="Expected 'subvalue'"):
        evaluated({'x': value})


@pytest.mark.parametrize('value, expected', [
    (1.5, 1.5), (2, 2), (True, True), (b'\x01', b'\x01'), ('text', 'text'), ('', ''),
    ('1.5', '1.5'), ('true', 'true')])
def test_scalars_keep_their_type_strings_stay_strings(value, expected):
    """A str value is YAML-dumped then loaded: '1.5' stays a string."""
    result = evaluated({'x': value})['x']
    assert result == expected and type(result) is type(expected)


@pytest.mark.parametrize('text, expected', [('0.1', 0.1), ('true', True), ('abc', 'abc'),
                                            ('', ''), ('[1, 2]', (1, 2))])
def test_a_substitution_is_read_as_yaml(text, expected):
    """evaluate_parameter_dict: the text of a substitution goes through yaml.safe_load."""
    assert evaluated({'x': stubs.LaunchConfiguration('a')}, a=text)['x'] == expected


@pytest.mark.parametrize('text', ['[]', '[1, a]', '{a: 1}', '~'])
def test_a_substitution_of_no_allowed_type_is_refused(text):
    with pytest.raises(TypeError):
        evaluated({'x': stubs.LaunchConfiguration('a')}, a=text)


def test_parameter_value_coerces_to_its_type():
    """type_utils.coerce_to_type: float('6') is 6.0; str is the text as is; bad text fails."""
    value = stubs.ParameterValue(stubs.LaunchConfiguration('a'), value_type=float)
    assert evaluated({'x': value}, a='6')['x'] == 6.0
    value = stubs.ParameterValue(stubs.LaunchConfiguration('a'), value_type=str)
    assert evaluated({'x': value}, a='true')['x'] == 'true'
    with pytest.raises(ValueError):
        evaluated({'x': stubs.ParameterValue(stubs.LaunchConfiguration('a'),
                                             value_type=float)}, a='fast')
    with pytest.raises(TypeError):
        stubs.ParameterValue(0.5, value_type=int)


def test_parameters_must_be_a_list_of_dicts_or_paths():
    """Node.__init__ wants a list; normalize_parameters takes a non-dict entry as a path."""
    with pytest.raises(TypeError):
        stubs.Node(executable='x', parameters=({'a': 1},))
    with pytest.raises(TypeError):
        stubs.Node(executable='x', parameters='file.yaml')
    with pytest.raises(TypeError, match="'param_file'"):
        stubs.Node(executable='x', parameters=[1.5])
    (entry,) = stubs.normalize_parameters(['/some/file.yaml'])
    assert isinstance(entry, stubs.ParameterFile)


def test_a_path_becomes_params_file_a_dict_a_file_for_the_node(tmp_path):
    """node.py: a path as it is, a dict as a temporary file keyed by the node's full name."""
    path = tmp_path / 'p.yaml'
    path.write_text('/**:\n  ros__parameters:\n    a: 1\n')
    node = stubs.Node(package='pkg', executable='exe', name='n', namespace='ns',
                      parameters=[str(path), stubs.ParameterFile(path), {'b': 'x'}],
                      arguments=['--flag'])
    node.execute(context())
    generated = node.parameter_files[2]
    assert node.cmd == [os.path.join('lib', 'pkg', 'exe'), '--flag', '--ros-args',
                        '-r', '__node:=n', '-r', '__ns:=/ns', '--params-file', str(path),
                        '--params-file', str(path), '--params-file', generated]
    with open(generated) as f:
        assert yaml.safe_load(f) == {'/ns/n': {'ros__parameters': {'b': 'x'}}}
    os.unlink(generated)


def test_a_missing_params_file_is_skipped_with_a_warning(tmp_path):
    """node.py: 'Parameter file path is not a file' and no --params-file for it."""
    node = stubs.Node(executable='exe', parameters=[str(tmp_path / 'missing.yaml')])
    node.execute(context())
    assert '--params-file' not in node.cmd
    assert node.warnings == ['Parameter file path is not a file: %s'
                             % (tmp_path / 'missing.yaml')]


def test_an_unset_launch_configuration_fails():
    """LaunchConfiguration.perform: no value and no default is a SubstitutionFailure."""
    with pytest.raises(stubs.SubstitutionFailure):
        stubs.LaunchConfiguration('nope').perform(context())
    assert stubs.LaunchConfiguration('nope', default='d').perform(context()) == 'd'


def test_bad_node_names_and_namespaces_are_refused():
    """Node._perform_substitutions validates both (rclpy's validators)."""
    for kwargs in ({'name': 'bad name'}, {'namespace': 'bad ns'}):
        node = stubs.Node(executable='exe', **kwargs)
        with pytest.raises(Exception):
            node.execute(context())


def test_a_declared_argument_without_default_is_required():
    argument = stubs.DeclareLaunchArgument('a', description='d')
    with pytest.raises(RuntimeError, match='was not provided'):
        argument.execute(context())
    argument = stubs.DeclareLaunchArgument('a', default_value='x', choices=['y'])
    with pytest.raises(RuntimeError, match='not valid'):
        argument.execute(context())
