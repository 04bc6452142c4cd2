"""
The real ROS 2 build path: ``colcon build`` of this package in a fresh workspace.

The package's source tree is copied to ``<tmp>/src/escooter_stability`` and
built with colcon (from the virtualenv, so the scripts it installs get the
virtualenv's Python), once plainly and once with ``--symlink-install``. The
tests check that the files are where ``ros2 run`` and ``ros2 launch`` look for
them and that the installed ``stability_node`` starts the node after
``source install/setup.bash``.
"""

import os
import shutil
import signal
import subprocess
import sys

import pytest
from support.launch_stubs import evaluate
import yaml

PACKAGE = 'escooter_stability'
PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NODE = '/escooter_stability'
# Not copied into the workspace: virtualenv, VCS data and build leftovers.
IGNORED = ('.venv', '.git', 'build', 'install', 'log', '.pytest_cache',
           '__pycache__', '*.egg-info', '*.pyc')
# What `ros2 run` / `ros2 launch` need, relative to install/escooter_stability.
INSTALLED_FILES = [
    'lib/escooter_stability/stability_node',
    'share/ament_index/resource_index/packages/escooter_stability',
    'share/escooter_stability/package.xml',
    'share/escooter_stability/config/escooter_params.yaml',
    'share/escooter_stability/config/presets/seat-exs-es2.yaml',
    'share/escooter_stability/config/presets/seat-exs-es2-full.yaml',
    'share/escooter_stability/config/presets/meijaard2007-bicycle.yaml',
    'share/escooter_stability/launch/escooter_stability.launch.py',
    'share/escooter_stability/launch/sim_and_monitor.launch.py',
    'share/escooter_stability/riders/yeadon_male3.txt',
    'share/escooter_stability/riders/LICENSE-yeadon.txt',
]


def colcon_environment(tmp_dir):
    """Return the environment for colcon: the venv first on PATH, no underlay, no defaults."""
    env = dict(os.environ)
    env['PATH'] = os.path.dirname(sys.executable) + os.pathsep + env.get('PATH', '')
    for name in ('AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'CMAKE_PREFIX_PATH',
                 'PYTHONPATH', 'COLCON_DEFAULTS_FILE'):
        env.pop(name, None)
    env['COLCON_HOME'] = str(tmp_dir / 'colcon_home')
    return env


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Return a colcon workspace with a copy of this package in src/."""
    ws = tmp_path_factory.mktemp('colcon_ws')
    shutil.copytree(PACKAGE_ROOT, ws / 'src' / PACKAGE,
                    ignore=shutil.ignore_patterns(*IGNORED), symlinks=True)
    return ws


def colcon_build(ws, name, *extra):
    """Build into build_<name>/ and install_<name>/; return the package's install prefix."""
    colcon = shutil.which('colcon', path=os.path.dirname(sys.executable))
    assert colcon, 'colcon is not installed in the virtualenv (make install)'
    command = [colcon, 'build', '--packages-select', PACKAGE,
               '--build-base', 'build_' + name, '--install-base', 'install_' + name,
               '--event-handlers', 'console_direct+', 'desktop_notification-', *extra]
    result = subprocess.run(command, cwd=ws, env=colcon_environment(ws),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, 'colcon build failed:\n%s\n%s' % (
        result.stdout, result.stderr)
    return ws / ('install_' + name)


@pytest.fixture(scope='module')
def plain_install(workspace):
    """Return the workspace install dir of a plain ``colcon build``."""
    return colcon_build(workspace, 'plain')


@pytest.fixture(scope='module')
def symlink_install(workspace):
    """Return the workspace install dir of ``colcon build --symlink-install``."""
    return colcon_build(workspace, 'symlink', '--symlink-install')


@pytest.fixture(params=['plain', 'symlink'])
def install(request):
    """Each of the two installs in turn."""
    return request.getfixturevalue(request.param + '_install')


@pytest.mark.slow
def test_installed_where_ros2_run_and_launch_look(install):
    """The script, ament index marker, package.xml, config and launch file are installed."""
    prefix = install / PACKAGE
    missing = [f for f in INSTALLED_FILES if not (prefix / f).exists()]
    assert missing == [], 'missing under %s: %s' % (prefix, missing)
    if install.name == 'install_plain':  # (--symlink-install uses the sources)
        # The bundled rider inside the installed package too (rider.measurements '').
        assert list(prefix.glob('lib/python3*/site-packages/escooter_stability/rider/'
                                'data/yeadon_male3.txt')), 'bundled rider not installed'
    script = prefix / 'lib' / PACKAGE / 'stability_node'
    assert os.access(script, os.X_OK)
    assert not (prefix / 'bin' / 'stability_node').exists()
    shebang = script.read_text().splitlines()[0]
    assert shebang == '#!' + sys.executable, shebang
    assert os.access(prefix / 'lib' / PACKAGE / 'simulator_node', os.X_OK)


@pytest.mark.slow
def test_symlink_install_links_to_the_sources(symlink_install):
    """With --symlink-install the data files are symlinks (edits show without rebuild)."""
    prefix = symlink_install / PACKAGE
    for f in INSTALLED_FILES[1:]:
        assert (prefix / f).is_symlink(), f


@pytest.mark.slow
def test_installed_node_starts_after_sourcing_setup_bash(
        install, tmp_path, ros_probe, start_process):
    """``source install/setup.bash`` then the installed stability_node brings the node up."""
    prefix = install / PACKAGE
    params = prefix / 'share' / PACKAGE / 'config' / 'escooter_params.yaml'
    script = (
        'source "$1/setup.bash" && '
        'python -c "import escooter_stability; print(escooter_stability.__file__)" && '
        'exec "$2/lib/escooter_stability/stability_node" --ros-args --params-file "$3"')
    log_path = tmp_path / 'stability_node.log'
    with open(log_path, 'w') as log:
        process = start_process(
            ['bash', '-c', script, 'bash', str(install), str(prefix), str(params)],
            cwd=tmp_path, env=colcon_environment(tmp_path), stdout=log,
            stderr=subprocess.STDOUT)
        visible = ros_probe.wait_for_node(NODE, process=process)
        assert visible, 'node not seen; output:\n%s' % log_path.read_text()
        assert process.poll() is None
        process.send_signal(signal.SIGINT)
        returncode = process.wait(timeout=30)
    output = log_path.read_text()
    assert returncode == 0, output
    module_file = output.splitlines()[0]
    # The package was imported from the workspace, not from the virtualenv's
    # editable install of the checkout.
    assert module_file.startswith(str(install.parent) + os.sep), module_file


@pytest.mark.slow
def test_installed_launch_file_starts_stability_node(plain_install, monkeypatch):
    """
    The installed launch file describes the node the way ``ros2 launch`` needs.

    ``launch`` and ``launch_ros`` are not on PyPI, so they are replaced by
    recording stand-ins (:mod:`launch_stubs`); the arguments are tested on the
    source file by ``test_launch.py``.
    """
    prefix = plain_install / PACKAGE
    launch_file = prefix / 'share' / PACKAGE / 'launch' / 'escooter_stability.launch.py'
    preset_file = prefix / 'share' / PACKAGE / 'config' / 'presets' / 'seat-exs-es2-full.yaml'
    _, _, node = evaluate(launch_file, monkeypatch, params_file=str(preset_file))
    assert node['package'] == PACKAGE and node['name'] == 'escooter_stability'
    assert (prefix / 'lib' / PACKAGE / node['executable']).exists()
    # the file goes to the node as --params-file (a dict of its values would pass
    # rear_wheel.inertia: [] through launch_ros's normalisation, which refuses it)
    assert node['parameters'] == [str(preset_file), {'preset': 'seat-exs-es2'}]
    values = yaml.safe_load(preset_file.read_text())['escooter_stability']['ros__parameters']
    assert values['suspension.enabled'] is True
