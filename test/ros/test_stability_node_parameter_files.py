"""
Parameter files and presets on a running node, as ``ros2 param dump`` / ``load`` use them.

One node process (started with the package's params file and one ``-p``
override) serves the module. Files are loaded the way ``ros2 param load``
does it (:meth:`stability_client.StabilityClient.load`: one ``SetParameters``
request in file order, or one atomic request), dumps are written the way
``ros2 param dump`` does (alphabetical). Reference values come from the
preset definitions and from the dumps themselves.
"""

import os
import subprocess

from escooter_stability.parameters import PRESETS
from escooter_stability.ros.core.stability_config import node_specs
import pytest
from rclpy.parameter import get_parameter_value
from support.paths import PACKAGE_ROOT
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient
from support.stability_client import to_parameter_msg

pytestmark = pytest.mark.slow

PARAMS_FILE = os.path.join(PACKAGE_ROOT, 'config', 'escooter_params.yaml')
PRESET_DIR = os.path.join(PACKAGE_ROOT, 'config', 'presets')
START_OVERRIDE = ('speed.timeout', 2.5)
READ_ONLY = {s.name for s in node_specs() if s.read_only}

#: A state far from every preset: analysis, interface and model parameters changed.
CHANGES = {'handlebar.inertia_scale': 0.5, 'geometry.wheelbase': 0.95,
           'rear_wheel.inertia': [0.004, 0.006], 'sweep.v_max': 12.0, 'sweep.step': 0.02,
           'speed.topic': 'odom', 'speed.message_type': 'Odometry', 'speed.timeout': 0.5}


def preset_file(name):
    """Return the path of the shipped file of preset ``name``."""
    return os.path.join(PRESET_DIR, name + '.yaml')


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    """Start the node with the params file and one override; a client for it."""
    log_path = tmp_path_factory.mktemp('parameter_files') / 'stability_node.log'
    with open(log_path, 'w') as log:
        process = subprocess.Popen(
            [stability_node_executable(), '--ros-args', '--params-file', PARAMS_FILE,
             '-p', '%s:=%r' % START_OVERRIDE], stdout=log, stderr=subprocess.STDOUT)
    client = StabilityClient(name='parameter_files_client')
    try:
        try:
            client.wait_for_services()
        except AssertionError:
            raise AssertionError('node not reachable:\n' + log_path.read_text())
        yield client
    finally:
        client.close()
        process.kill()
        process.wait(timeout=10)


@pytest.fixture
def fresh(node):
    """Start each test from the values the node started with."""
    response = node.call('reset_parameters')
    assert response.success, response.message
    return node


def all_values(node):
    return node.get_parameters(sorted(node.list_parameters()))


def same(a, b):
    """Exact equality of parameter values (arrays as tuples)."""
    norm = {k: tuple(v) if isinstance(v, list) else v for k, v in a.items()}
    return norm == {k: tuple(v) if isinstance(v, list) else v for k, v in b.items()}


def assert_loaded(results, path):
    failed = [r.reason for r in results if not r.successful]
    assert not failed, (path, failed)


@pytest.mark.parametrize('atomic', [False, True], ids=['load', 'atomic'])
@pytest.mark.parametrize('start, target', [
    ('seat-exs-es2', 'seat-exs-es2-full'), ('seat-exs-es2-full', 'seat-exs-es2'),
    ('meijaard2007-bicycle', 'seat-exs-es2-full'), ('seat-exs-es2', 'meijaard2007-bicycle'),
    ('seat-exs-es2-full', 'meijaard2007-bicycle')])
def test_loading_a_preset_file_gives_exactly_its_values(fresh, start, target, atomic):
    """
    Switching presets is loading its file, in either mode.

    In file order the torus ratio comes before its ellipse ratio, which is
    invalid on its own from the ES2: the trap a one-by-one load falls into.
    """
    assert_loaded(fresh.load(preset_file(start)), start)
    results = fresh.load(preset_file(target), atomic=atomic)
    assert_loaded(results, target)
    expected = PRESETS[target]().as_dict()
    assert same(fresh.get_parameters(list(expected)), expected)


def _state(node, name, tmp_path):
    """Bring the node to the starting state ``name``."""
    if name == 'changed':
        assert node.set_atomically(CHANGES).successful
    elif name == 'bicycle':
        assert_loaded(node.load(preset_file('meijaard2007-bicycle')), name)
        assert node.set_parameter('sweep.v_min', 1.0).successful
    elif name == 'full-rigid':
        # The full preset with the suspensions locked again: valid only as a whole.
        assert_loaded(node.load(preset_file('seat-exs-es2-full')), name)
        assert node.set_atomically({'suspension.enabled': False,
                                    'handlebar.inertia_scale': 0.1}).successful


@pytest.mark.parametrize('atomic', [False, True], ids=['load', 'atomic'])
@pytest.mark.parametrize('state', ['start', 'changed', 'bicycle', 'full-rigid'])
def test_dump_change_load_is_exact(fresh, tmp_path, state, atomic):
    """Dump, change anything (another preset included), load the dump: every value back."""
    _state(fresh, state, tmp_path)
    dump = tmp_path / 'dump.yaml'
    dumped = fresh.dump(dump)
    assert 'rear_wheel' in dump.read_text()
    # Change everything: another preset's file, then analysis and interface values.
    other = 'seat-exs-es2-full' if state != 'full-rigid' else 'meijaard2007-bicycle'
    assert_loaded(fresh.load(preset_file(other)), other)
    assert fresh.set_atomically({'sweep.v_max': 15.0, 'speed.topic': '/elsewhere',
                                 'speed.reliability': 'reliable'}).successful
    assert not same(all_values(fresh), dumped)
    results = fresh.load(dump, atomic=atomic)
    # Nothing fails: read-only parameters given their current value change nothing.
    assert_loaded(results, dump)
    assert same(all_values(fresh), dumped), state


def test_a_read_only_parameter_with_another_value_is_refused_alone(fresh, tmp_path):
    """A dump from a node started with another preset: only that line fails."""
    dump = tmp_path / 'dump.yaml'
    dumped = fresh.dump(dump)
    dump.write_text(dump.read_text().replace('preset: seat-exs-es2',
                                             'preset: meijaard2007-bicycle'))
    assert fresh.set_parameter('handlebar.inertia_scale', 0.3).successful
    results = fresh.load(dump)
    names = sorted(dumped)
    failed = {name: r.reason for name, r in zip(names, results) if not r.successful}
    assert list(failed) == ['preset'] and 'read-only' in failed['preset'], failed
    values = all_values(fresh)
    assert values['preset'] == 'seat-exs-es2'
    assert values['handlebar.inertia_scale'] == 1.0
    result = fresh.set_parameter('preset', 'seat-exs-es2-full')
    assert not result.successful and 'read-only' in result.reason, result.reason
    assert fresh.set_parameter('preset', 'seat-exs-es2').successful  # unchanged
    assert READ_ONLY == {'preset', 'sweep.max_points'}


def test_reset_returns_to_the_start_values(fresh):
    """~/reset_parameters: the params file's values and the -p override, not defaults."""
    start = all_values(fresh)
    assert start[START_OVERRIDE[0]] == START_OVERRIDE[1]
    assert_loaded(fresh.load(preset_file('meijaard2007-bicycle')), 'bicycle')
    assert fresh.set_atomically(CHANGES).successful
    response = fresh.call('reset_parameters')
    assert response.success and 'start values' in response.message, response.message
    assert same(all_values(fresh), start)


@pytest.mark.parametrize('name', ['rear_wheel.inertia', 'front_wheel.inertia'])
def test_empty_array_from_the_command_line_is_accepted(fresh, name):
    """``ros2 param set NODE rear_wheel.inertia "[]"`` sends a bool array; it is []."""
    assert fresh.set_parameter(name, [0.004, 0.006]).successful
    request = fresh.clients['set_parameters'].srv_type.Request(
        parameters=[to_parameter_msg(name, get_parameter_value('[]'))])
    assert request.parameters[0].value.type == 6  # PARAMETER_BOOL_ARRAY
    result, = fresh.call('set_parameters', request).results
    assert result.successful, result.reason
    assert fresh.get_parameters([name]) == {name: ()}


def test_loading_a_file_with_a_bad_line_refuses_that_line_only(fresh, tmp_path):
    """A bad value in a file is refused with its reason; the valid lines still apply."""
    path = tmp_path / 'bad.yaml'
    path.write_text('escooter_stability:\n  ros__parameters:\n'
                    '    handlebar.inertia_scale: 0.1\n    rear_body.mass: -3.0\n'
                    '    gravity: 9.8\n')
    results = fresh.load(path)
    assert [r.successful for r in results] == [True, False, True], results
    assert results[1].reason.startswith('rear_body.mass = -3.0 kg is refused'), results[1]
    assert fresh.get_parameters(['handlebar.inertia_scale', 'rear_body.mass', 'gravity']) == {
        'handlebar.inertia_scale': 0.1, 'rear_body.mass': 77.0, 'gravity': 9.8}
