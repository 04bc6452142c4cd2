"""launch/sim_and_monitor.launch.py starts the simulator and the monitor reading odom."""

import os

import pytest
from support.launch_stubs import launch
from support.paths import PACKAGE_ROOT  # noqa: I100
import yaml

LAUNCH_FILE = os.path.join(PACKAGE_ROOT, 'launch', 'sim_and_monitor.launch.py')


def nodes(monkeypatch, environment=None, **arguments):
    """Return {executable: node} of the launch, executed through the faithful stubs."""
    result = launch(LAUNCH_FILE, monkeypatch, environment=environment, **arguments)
    return {n.kwargs['executable']: n for n in result.nodes}


def parameters(node):
    """Return the parameters of the node's --params-file files, merged in order."""
    merged = {}
    cmd = node.cmd
    for path in [cmd[i + 1] for i, arg in enumerate(cmd) if arg == '--params-file']:
        with open(path) as f:
            for section in yaml.safe_load(f).values():
                merged.update(section['ros__parameters'])
    return merged


def test_the_launch_file_pairs_the_simulator_with_the_monitor(monkeypatch):
    found = nodes(monkeypatch, environment={})
    assert set(found) == {'simulator_node', 'stability_node'}
    sim, monitor = found['simulator_node'], found['stability_node']
    for node in (sim, monitor):
        assert node.env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert sim.kwargs['name'] == 'escooter_sim'
    assert monitor.kwargs['name'] == 'escooter_stability'
    assert '__node:=escooter_sim' in sim.cmd and '__node:=escooter_stability' in monitor.cmd
    # The same vehicle for both, typed as the nodes declare them.
    vehicle = {'preset': 'seat-exs-es2', 'handlebar.inertia_scale': 0.1}
    assert parameters(sim) == dict(vehicle, initial_speed=6.0)
    assert parameters(monitor) == dict(vehicle, **{'speed.topic': 'odom',
                                                   'speed.message_type': 'Odometry'})
    with open(os.path.join(PACKAGE_ROOT, 'setup.py')) as f:
        setup = f.read()
    for script in found:
        assert "'%s = escooter_stability." % script in setup


def test_the_users_discovery_range_is_kept(monkeypatch):
    found = nodes(monkeypatch, environment={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert {n.env['ROS_AUTOMATIC_DISCOVERY_RANGE'] for n in found.values()} == {'SUBNET'}


def test_arguments_reach_both_nodes_with_their_types(monkeypatch):
    found = nodes(monkeypatch, preset='seat-exs-es2-full', inertia_scale='1',
                  initial_speed='7')
    sim = parameters(found['simulator_node'])
    assert sim == {'preset': 'seat-exs-es2-full', 'handlebar.inertia_scale': 1.0,
                   'initial_speed': 7.0}
    assert type(sim['initial_speed']) is float and type(sim['handlebar.inertia_scale']) is float
    assert parameters(found['stability_node'])['handlebar.inertia_scale'] == 1.0


def test_a_non_number_inertia_scale_is_refused(monkeypatch):
    with pytest.raises(ValueError):
        nodes(monkeypatch, inertia_scale='light')


def test_every_argument_has_a_description_with_its_default(monkeypatch):
    """Issue 25, defect 28: the arguments had no descriptions."""
    declared = launch(LAUNCH_FILE, monkeypatch).declared
    assert {n: a.default_value for n, a in declared.items()} == {
        'preset': 'seat-exs-es2', 'inertia_scale': '0.1', 'initial_speed': '6.0'}
    for name, argument in declared.items():
        assert argument.description and 'efault' in argument.description, name
    # The default that differs from the parameter's says why.
    assert '1.0' in declared['inertia_scale'].description
