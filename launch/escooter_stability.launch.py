r"""
Launch the escooter_stability node.

Usage (on a ROS 2 Jazzy install, after ``source install/setup.bash``)::

    ros2 launch escooter_stability escooter_stability.launch.py
    ros2 launch escooter_stability escooter_stability.launch.py \
        preset:=meijaard2007-bicycle namespace:=bike node_name:=stability \
        params_file:=my_params.yaml log_level:=debug

Arguments (``ros2 launch ... --show-args`` lists them, with these texts):

* ``preset``: the preset the model parameters start from (default
  ``seat-exs-es2``);
* ``params_file``: a parameter file whose values override the preset's
  (default: empty, none). It is handed to the node as a file
  (``--ros-args --params-file PATH``), as ``ros2 run`` would get it, so any
  file the node reads works here: the package's (``config/escooter_params.yaml``,
  ``config/presets/*.yaml``) and a ``ros2 param dump``. Its sections apply by
  the ROS rules (the node's full name, or wildcards such as ``/**``); if none
  of them names the launched node (the package's files name
  ``escooter_stability``, so with another ``node_name`` or a ``namespace``),
  its first section is used: a copy of it, keyed by the node's full name, is
  handed over instead. A ``preset`` in the file is overridden by the argument;
* ``namespace`` (default empty: the root namespace) and ``node_name``
  (default ``escooter_stability``);
* ``log_level``: ``debug``, ``info`` (default), ``warn``, ``error`` or ``fatal``.

DDS discovery is kept on this host: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set
to ``LOCALHOST`` for the launched node unless it is already set in the
environment (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ros2 launch ...`` makes
the node visible on the local network).
"""

import os
import re
import tempfile

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.actions import OpaqueFunction
from launch.actions import SetEnvironmentVariable
from launch.substitutions import EnvironmentVariable
from launch_ros.actions import Node
import yaml

PACKAGE = 'escooter_stability'

#: (name, default, description) of each launch argument.
ARGUMENTS = (
    ('preset', 'seat-exs-es2', 'Preset the model parameters start from: seat-exs-es2 '
     '(default), seat-exs-es2-full or meijaard2007-bicycle. It overrides a preset in '
     'params_file.'),
    ('params_file', '', "Parameter file whose values override the preset's, passed to "
     'the node as --params-file (a package config file or a ros2 param dump). If no '
     'section of it names the node, its first section is used. Default: empty, none.'),
    ('namespace', '', 'Namespace of the node. Default: empty, the root namespace.'),
    ('node_name', 'escooter_stability', 'Name of the node. Default: escooter_stability.'),
    ('log_level', 'info', 'Log level of the node: debug, info (default), warn, error or '
     'fatal.'),
)


def full_name(namespace, name):
    """Return the fully qualified name of node ``name`` in ``namespace``."""
    namespace = namespace.strip('/')
    return '/' + (namespace + '/' if namespace else '') + name


def _sections(content, keys=()):
    """Yield (name, ros__parameters) of every node section, nested namespaces joined."""
    for key, value in content.items():
        if not isinstance(value, dict):
            continue
        path = keys + (str(key).strip('/'),)
        if 'ros__parameters' in value:
            yield '/' + '/'.join(path), value['ros__parameters']
        else:
            yield from _sections(value, path)


def _names(section, node):
    """Return whether a section name applies to ``node`` (rcl: ``*`` one token, ``**`` any)."""
    pattern = ''
    for token in section.strip('/').split('/'):
        pattern += {'**': '(/[^/]+)*', '*': '/[^/]+'}.get(token, '/' + re.escape(token))
    return re.fullmatch(pattern, node) is not None


def params_file_for(path, node):
    """
    Return the path of the parameter file to hand to ``node`` for the file ``path``.

    That is ``path`` itself if one of its sections applies to the node, else a
    copy of its first section keyed by the node's full name. A missing file
    or one without node sections is refused (launch_ros would only warn).
    """
    if not os.path.isfile(path):
        raise RuntimeError('params_file %s: no such file' % path)
    with open(path) as f:
        content = yaml.safe_load(f)
    sections = list(_sections(content)) if isinstance(content, dict) else []
    if not sections:
        raise RuntimeError('%s is not a ROS parameter file (no ros__parameters)' % path)
    if any(_names(name, node) for name, _ in sections):
        return os.path.abspath(path)
    with tempfile.NamedTemporaryFile('w', prefix='escooter_params_', suffix='.yaml',
                                     delete=False) as f:
        yaml.safe_dump({node: {'ros__parameters': sections[0][1]}}, f)
    return f.name


def node_action(context):
    """Return the node, from the launch arguments as given (an OpaqueFunction)."""
    args = context.launch_configurations
    node = full_name(args['namespace'], args['node_name'])
    # Files, not dicts: launch_ros refuses the empty lists of the package's
    # files (rear_wheel.inertia: []) in a dict, and the node reads them.
    parameters = [params_file_for(args['params_file'], node)] if args['params_file'] else []
    # Last, so that the argument decides the preset; the file's values still
    # override the preset's (they are the node's start-up overrides).
    parameters.append({'preset': args['preset']})
    return [Node(
        package=PACKAGE,
        executable='stability_node',
        name=args['node_name'],
        namespace=args['namespace'],
        parameters=parameters,
        arguments=['--ros-args', '--log-level', args['log_level']],
        output='screen',
        emulate_tty=True,
    )]


def generate_launch_description():
    """Return the launch description: arguments, the discovery range and the node."""
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=description)
         for name, default, description in ARGUMENTS]
        + [
            # Keep the user's value if there is one, else LOCALHOST.
            SetEnvironmentVariable(
                'ROS_AUTOMATIC_DISCOVERY_RANGE',
                EnvironmentVariable(
                    'ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST')),
            OpaqueFunction(function=node_action),
        ])
