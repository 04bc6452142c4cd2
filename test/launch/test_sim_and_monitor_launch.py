"""launch/sim_and_monitor.launch.py starts the simulator and the monitor reading odom."""

import os
import sys
import types

from support.paths import PACKAGE_ROOT  # noqa: I100


def recorder(kind):
    """Return a stand-in for a launch class that records its arguments."""
    return lambda *args, **kwargs: (kind, args, kwargs)


def test_the_launch_file_pairs_the_simulator_with_the_monitor(monkeypatch):
    names = ('launch', 'launch.actions', 'launch.substitutions', 'launch_ros',
             'launch_ros.actions', 'launch_ros.parameter_descriptions')
    stubs = {name: types.ModuleType(name) for name in names}
    stubs['launch'].LaunchDescription = recorder('LaunchDescription')
    stubs['launch.actions'].SetEnvironmentVariable = recorder('SetEnvironmentVariable')
    stubs['launch.actions'].DeclareLaunchArgument = recorder('DeclareLaunchArgument')
    stubs['launch.substitutions'].EnvironmentVariable = recorder('EnvironmentVariable')
    stubs['launch.substitutions'].LaunchConfiguration = recorder('LaunchConfiguration')
    stubs['launch_ros.actions'].Node = recorder('Node')
    stubs['launch_ros.parameter_descriptions'].ParameterValue = recorder('ParameterValue')
    for name, module in stubs.items():
        monkeypatch.setitem(sys.modules, name, module)
    path = os.path.join(PACKAGE_ROOT, 'launch', 'sim_and_monitor.launch.py')
    namespace = {'__file__': path, '__name__': 'launch_file'}
    with open(path) as f:
        exec(compile(f.read(), path, 'exec'), namespace)
    kind, (actions,), _ = namespace['generate_launch_description']()
    assert kind == 'LaunchDescription'
    assert actions[0][1][0] == 'ROS_AUTOMATIC_DISCOVERY_RANGE'
    assert actions[0][1][1][2] == {'default_value': 'LOCALHOST'}
    nodes = {a[2]['executable']: a[2] for a in actions if a[0] == 'Node'}
    assert set(nodes) == {'simulator_node', 'stability_node'}
    sim, monitor = nodes['simulator_node'], nodes['stability_node']
    assert sim['name'] == 'escooter_sim' and monitor['name'] == 'escooter_stability'
    assert {'speed.topic': 'odom', 'speed.message_type': 'Odometry'} in monitor['parameters']
    # The same vehicle for both.
    assert sim['parameters'][0] == monitor['parameters'][0]
    assert set(sim['parameters'][0]) == {'preset', 'handlebar.inertia_scale'}
    with open(os.path.join(PACKAGE_ROOT, 'setup.py')) as f:
        setup = f.read()
    for script in nodes:
        assert "'%s = escooter_stability." % script in setup
