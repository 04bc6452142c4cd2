"""
The launch file and its arguments, evaluated as ``ros2 launch`` does (no ROS graph).

``launch/escooter_stability.launch.py`` is run with recording stand-ins for
``launch`` and ``launch_ros`` (:mod:`launch_stubs`); the installed copy is
checked the same way by ``test_colcon_build.py``.
"""

import os

from escooter_stability.parameters import PRESETS
import pytest
from support.launch_stubs import evaluate
from support.paths import PACKAGE_ROOT  # noqa: I100
import yaml
LAUNCH_FILE = os.path.join(PACKAGE_ROOT, 'launch', 'escooter_stability.launch.py')
CONFIG = os.path.join(PACKAGE_ROOT, 'config')


def test_defaults(monkeypatch):
    declared, set_env, node = evaluate(LAUNCH_FILE, monkeypatch)
    assert declared == {'preset': 'seat-exs-es2', 'params_file': '', 'namespace': '',
                        'node_name': 'escooter_stability', 'log_level': 'info'}
    assert set_env == ('SetEnvironmentVariable', (
        'ROS_AUTOMATIC_DISCOVERY_RANGE',
        ('EnvironmentVariable', ('ROS_AUTOMATIC_DISCOVERY_RANGE',),
         {'default_value': 'LOCALHOST'})), {})
    assert node['package'] == 'escooter_stability'
    assert node['executable'] == 'stability_node'
    assert node['name'] == 'escooter_stability' and node['namespace'] == ''
    assert node['parameters'] == [{'preset': 'seat-exs-es2'}]
    assert node['arguments'] == ['--ros-args', '--log-level', 'info']


@pytest.mark.parametrize('name', sorted(PRESETS))
def test_preset(monkeypatch, name):
    node = evaluate(LAUNCH_FILE, monkeypatch, preset=name)[2]
    assert node['parameters'] == [{'preset': name}]


def test_params_file_overrides_the_preset_whatever_node_name_it_names(monkeypatch, tmp_path):
    """Its values come after nothing but the preset choice, which the argument decides."""
    path = tmp_path / 'mine.yaml'
    path.write_text('some_other_name:\n  ros__parameters:\n    preset: seat-exs-es2\n'
                    '    handlebar.inertia_scale: 0.1\n    sweep.v_max: 12.0\n')
    node = evaluate(LAUNCH_FILE, monkeypatch, params_file=str(path),
                    preset='meijaard2007-bicycle')[2]
    assert node['parameters'] == [
        {'preset': 'seat-exs-es2', 'handlebar.inertia_scale': 0.1, 'sweep.v_max': 12.0},
        {'preset': 'meijaard2007-bicycle'}]
    shipped = os.path.join(CONFIG, 'presets', 'seat-exs-es2-full.yaml')
    node = evaluate(LAUNCH_FILE, monkeypatch, params_file=shipped)[2]
    with open(shipped) as f:
        expected = yaml.safe_load(f)['escooter_stability']['ros__parameters']
    assert node['parameters'][0] == expected and expected['suspension.enabled'] is True


def test_params_file_that_is_not_a_parameter_file_is_refused(monkeypatch, tmp_path):
    path = tmp_path / 'not.yaml'
    path.write_text('just: a mapping\n')
    with pytest.raises(RuntimeError, match='not a ROS parameter file'):
        evaluate(LAUNCH_FILE, monkeypatch, params_file=str(path))


@pytest.mark.parametrize('argument, value, key, expected', [
    ('namespace', 'bike', 'namespace', 'bike'),
    ('node_name', 'stability', 'name', 'stability'),
    ('log_level', 'debug', 'arguments', ['--ros-args', '--log-level', 'debug']),
])
def test_namespace_node_name_log_level(monkeypatch, argument, value, key, expected):
    node = evaluate(LAUNCH_FILE, monkeypatch, **{argument: value})[2]
    assert node[key] == expected


def test_readme_documents_every_argument(monkeypatch):
    declared = evaluate(LAUNCH_FILE, monkeypatch)[0]
    with open(os.path.join(PACKAGE_ROOT, 'README.md')) as f:
        text = f.read()
    for name in declared:
        assert '`%s`' % name in text[text.index('### Launch'):], name
