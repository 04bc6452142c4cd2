"""
The launch file and its arguments, evaluated as ``ros2 launch`` does (no ROS graph).

``launch/escooter_stability.launch.py`` is run through the stand-ins for
``launch`` and ``launch_ros`` (:mod:`launch_stubs`), which refuse what the
real ones refuse and build the node's command line as they do; the installed
copy is checked the same way by ``test_colcon_build.py``. The slow tests
start the node with that command line and read its parameters back.
"""

import glob
import os
import subprocess

from escooter_stability.parameters import PRESETS
import pytest
from support.launch_stubs import evaluate
from support.launch_stubs import launch
from support.paths import PACKAGE_ROOT  # noqa: I100
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient
import yaml

LAUNCH_FILE = os.path.join(PACKAGE_ROOT, 'launch', 'escooter_stability.launch.py')
CONFIG = os.path.join(PACKAGE_ROOT, 'config')
#: Every installed parameter file.
INSTALLED = sorted(glob.glob(os.path.join(CONFIG, '*.yaml'))
                   + glob.glob(os.path.join(CONFIG, 'presets', '*.yaml')))


def the_node(**arguments):
    """Return the one node the launch file starts, executed (its ``cmd`` built)."""
    (node,) = launch(LAUNCH_FILE, pytest.MonkeyPatch(), **arguments).nodes
    return node


def params_files(node):
    """Return the parameter files of the node's command line, in order."""
    cmd = node.cmd
    return [cmd[i + 1] for i, arg in enumerate(cmd) if arg == '--params-file']


def file_values(path):
    """Return the flat parameters of every section of a parameter file."""
    def flat(tree, prefix=''):
        for key, value in tree.items():
            if isinstance(value, dict):
                yield from flat(value, prefix + key + '.')
            else:
                yield prefix + key, value
    with open(path) as f:
        (section,) = yaml.safe_load(f).values()
    return dict(flat(section['ros__parameters']))


def test_defaults(monkeypatch):
    result = launch(LAUNCH_FILE, monkeypatch, environment={})
    assert {n: a.default_value for n, a in result.declared.items()} == {
        'preset': 'seat-exs-es2', 'params_file': '', 'namespace': '',
        'node_name': 'escooter_stability', 'log_level': 'info'}
    assert result.environment['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    (node,) = result.nodes
    assert node.env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert node.kwargs['package'] == 'escooter_stability'
    assert node.kwargs['executable'] == 'stability_node'
    (preset_file,) = params_files(node)
    assert node.cmd == [os.path.join('lib', 'escooter_stability', 'stability_node'),
                        '--ros-args', '--log-level', 'info', '--ros-args',
                        '-r', '__node:=escooter_stability', '-r', '__ns:=/',
                        '--params-file', preset_file]
    assert file_values(preset_file) == {'preset': 'seat-exs-es2'}


def test_the_users_discovery_range_is_kept(monkeypatch):
    result = launch(LAUNCH_FILE, monkeypatch,
                    environment={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert result.nodes[0].env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'


def test_every_argument_has_a_description_with_its_default(monkeypatch):
    for name, argument in launch(LAUNCH_FILE, monkeypatch).declared.items():
        assert argument.description, name
        assert 'efault' in argument.description, (name, argument.description)


@pytest.mark.parametrize('name', sorted(PRESETS))
def test_preset(name):
    assert file_values(params_files(the_node(preset=name))[-1]) == {'preset': name}


@pytest.mark.parametrize('path', INSTALLED, ids=os.path.basename)
def test_params_file_of_an_installed_file_crashed_the_launch(path):
    """
    Issue 25, defect 4: every installed file has ``rear_wheel.inertia: []`` or similar.

    The old launch file passed the file's values as a dict, which launch_ros
    refuses for an empty list (TypeError, "got '()' of type tuple"). Now the
    file itself is the node's first --params-file, and the preset argument's
    file comes after it.
    """
    node = the_node(params_file=path, preset='meijaard2007-bicycle')
    files = params_files(node)
    assert files[0] == path and len(files) == 2
    assert node.cmd[node.cmd.index('--ros-args', 1):].count('--params-file') == 2
    assert file_values(files[1]) == {'preset': 'meijaard2007-bicycle'}


def dump_style_file(path, values, key='/escooter_stability'):
    """Write ``values`` as ``ros2 param dump`` does (nested at the dots, sorted keys)."""
    tree = {}
    for name, value in sorted(values.items()):
        node = tree
        *groups, leaf = name.split('.')
        for group in groups:
            node = node.setdefault(group, {})
        node[leaf] = list(value) if isinstance(value, tuple) else value
    path.write_text(yaml.dump({key: {'ros__parameters': tree}}, default_flow_style=False))
    return str(path)


def test_params_file_of_a_dump_is_passed_as_it_is(tmp_path):
    values = dict(PRESETS['seat-exs-es2']().as_dict(), preset='seat-exs-es2')
    path = dump_style_file(tmp_path / 'dump.yaml', values)
    assert 'rear_wheel:\n' in open(path).read() and 'inertia: []' in open(path).read()
    assert params_files(the_node(params_file=path))[0] == path


def test_a_file_for_another_node_name_is_given_as_a_copy_keyed_by_this_one(tmp_path):
    """No section names /bike/stability: the first section, re-keyed, is what the node gets."""
    path = tmp_path / 'mine.yaml'
    path.write_text('some_other_name:\n  ros__parameters:\n    preset: seat-exs-es2\n'
                    '    handlebar.inertia_scale: 0.1\n    rear_wheel.inertia: []\n'
                    'second:\n  ros__parameters:\n    sweep.v_max: 12.0\n')
    node = the_node(params_file=str(path), namespace='bike', node_name='stability')
    first, preset = params_files(node)
    assert first != str(path)
    with open(first) as f:
        assert yaml.safe_load(f) == {'/bike/stability': {'ros__parameters': {
            'preset': 'seat-exs-es2', 'handlebar.inertia_scale': 0.1,
            'rear_wheel.inertia': []}}}
    with open(preset) as f:
        assert yaml.safe_load(f) == {
            '/bike/stability': {'ros__parameters': {'preset': 'seat-exs-es2'}}}


@pytest.mark.parametrize('key', ['/**', 'bike/stability', '/bike/*', '/**/stability'])
def test_a_section_that_applies_keeps_the_file(tmp_path, key):
    path = tmp_path / 'p.yaml'
    path.write_text('"%s":\n  ros__parameters:\n    gravity: 9.8\n' % key)
    node = the_node(params_file=str(path), namespace='bike', node_name='stability')
    assert params_files(node)[0] == str(path)


@pytest.mark.parametrize('content, match', [
    ('just: a mapping\n', 'not a ROS parameter file'), ('', 'not a ROS parameter file'),
    (None, 'no such file')])
def test_params_file_that_is_not_a_parameter_file_is_refused(tmp_path, content, match):
    path = tmp_path / 'not.yaml'
    if content is not None:
        path.write_text(content)
    with pytest.raises(RuntimeError, match=match):
        the_node(params_file=str(path))


@pytest.mark.parametrize('argument, value, expected', [
    ('namespace', 'bike', ['-r', '__ns:=/bike']),
    ('node_name', 'stability', ['-r', '__node:=stability']),
    ('log_level', 'debug', ['--log-level', 'debug']),
])
def test_namespace_node_name_log_level(argument, value, expected):
    cmd = the_node(**{argument: value}).cmd
    assert any(cmd[i:i + 2] == expected for i in range(len(cmd)))


def test_bad_node_name_is_refused():
    with pytest.raises(Exception):
        the_node(node_name='bad name')


def test_evaluate_gives_the_arguments_and_the_node(monkeypatch):
    declared, _, node = evaluate(LAUNCH_FILE, monkeypatch)
    assert declared['preset'] == 'seat-exs-es2' and node['name'] == 'escooter_stability'


def launch_docs():
    """Return the text of the launch section of the docs (README or docs/ros.md)."""
    places = (('README.md', '### Launch'), (os.path.join('docs', 'ros.md'), '## Launch'))
    for name, heading in places:
        path = os.path.join(PACKAGE_ROOT, name)
        if os.path.exists(path):
            with open(path) as f:
                text = f.read()
            if heading in text:
                return text[text.index(heading):]
    raise AssertionError('no launch section in README.md or docs/ros.md')


def test_the_docs_document_every_argument(monkeypatch):
    text = launch_docs()
    for name in launch(LAUNCH_FILE, monkeypatch).declared:
        assert '`%s`' % name in text, name


# -- the node started with the launch file's command line ----------------------------------
@pytest.fixture(scope='module')
def dump_file(tmp_path_factory):
    """Write a ``ros2 param dump`` of a node with non-default values, for /escooter_stability."""
    directory = tmp_path_factory.mktemp('launch_dump')
    log = open(directory / 'source.log', 'w')
    process = subprocess.Popen(
        [stability_node_executable(), '--ros-args', '-r', '__node:=dump_source',
         '-r', '__ns:=/launch_test', '-p', 'handlebar.inertia_scale:=0.3',
         '-p', 'sweep.v_max:=12.0'], stdout=log, stderr=subprocess.STDOUT)
    client = StabilityClient(name='launch_dump_client', node='/launch_test/dump_source')
    try:
        client.wait_for_services()
        values = client.get_parameters(sorted(client.list_parameters()))
    finally:
        client.close()
        process.kill()
        process.wait(timeout=10)
        log.close()
    return dump_style_file(directory / 'dump.yaml', values), values


def run_launched(node, target, tmp_path):
    """Start the command line of ``node`` (the real script); return its parameters."""
    command = [stability_node_executable()] + node.cmd[1:]
    log_path = tmp_path / 'launched.log'
    with open(log_path, 'w') as log:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                   env=node.env)
    client = StabilityClient(name='launched_client', node=target)
    try:
        try:
            client.wait_for_services()
        except AssertionError:
            raise AssertionError('launched node not reachable:\n' + log_path.read_text())
        return client.get_parameters(sorted(client.list_parameters()))
    finally:
        client.close()
        process.kill()
        process.wait(timeout=10)


def same(a, b):
    norm = {k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in a.items()}
    return norm == {k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in b.items()}


@pytest.mark.slow
def test_the_launched_node_comes_up_with_the_dumps_values(dump_file, tmp_path):
    """params_file:=DUMP under another name: the node has every value of the dump."""
    path, values = dump_file
    node = the_node(params_file=path, namespace='launch_test', node_name='from_dump')
    assert values['handlebar.inertia_scale'] == 0.3
    assert same(run_launched(node, '/launch_test/from_dump', tmp_path), values)


@pytest.mark.slow
def test_the_launched_node_comes_up_with_a_preset_files_values(tmp_path):
    """The full preset's file with preset:=seat-exs-es2-full: its values, suspension on."""
    path = os.path.join(CONFIG, 'presets', 'seat-exs-es2-full.yaml')
    node = the_node(params_file=path, preset='seat-exs-es2-full', namespace='launch_test',
                    node_name='from_preset')
    got = run_launched(node, '/launch_test/from_preset', tmp_path)
    expected = PRESETS['seat-exs-es2-full']().as_dict()
    assert got['suspension.enabled'] is True and got['preset'] == 'seat-exs-es2-full'
    assert same({k: got[k] for k in expected}, expected)
