"""
Evaluate a launch file without ``launch``/``launch_ros`` (they are not on PyPI).

:func:`evaluate` replaces the launch modules by recording stand-ins, runs the
file's ``generate_launch_description`` and the ``OpaqueFunction`` in it with
the given launch arguments (their declared defaults where not given), the
way ``ros2 launch`` evaluates them.
"""

import sys
import types


def _recorder(kind):
    def record(*args, **kwargs):
        return (kind, args, kwargs)
    return record


def evaluate(launch_file, monkeypatch, **arguments):
    """Return (declared arguments {name: default}, set_env action, Node kwargs)."""
    stubs = {name: types.ModuleType(name) for name in (
        'launch', 'launch.actions', 'launch.substitutions', 'launch_ros',
        'launch_ros.actions')}
    stubs['launch'].LaunchDescription = _recorder('LaunchDescription')
    for name in ('DeclareLaunchArgument', 'OpaqueFunction', 'SetEnvironmentVariable'):
        setattr(stubs['launch.actions'], name, _recorder(name))
    stubs['launch.substitutions'].EnvironmentVariable = _recorder('EnvironmentVariable')
    stubs['launch_ros.actions'].Node = _recorder('Node')
    for name, module in stubs.items():
        monkeypatch.setitem(sys.modules, name, module)
    namespace = {'__file__': str(launch_file), '__name__': 'launch_file'}
    with open(launch_file) as f:
        exec(compile(f.read(), str(launch_file), 'exec'), namespace)
    kind, (actions,), _ = namespace['generate_launch_description']()
    assert kind == 'LaunchDescription'
    declared = {}
    for action in actions:
        if action[0] == 'DeclareLaunchArgument':
            assert action[2]['description'], action
            declared[action[1][0]] = action[2]['default_value']
    unknown = set(arguments) - set(declared)
    assert not unknown, 'not launch arguments: %s' % sorted(unknown)
    (set_env,) = [a for a in actions if a[0] == 'SetEnvironmentVariable']
    (opaque,) = [a for a in actions if a[0] == 'OpaqueFunction']
    context = types.SimpleNamespace(launch_configurations=dict(declared, **arguments))
    (node,) = opaque[2]['function'](context)
    assert node[0] == 'Node'
    return declared, set_env, node[2]
