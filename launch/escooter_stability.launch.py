r"""
Launch the escooter_stability node.

Usage (on a ROS 2 Jazzy install, after ``source install/setup.bash``)::

    ros2 launch escooter_stability escooter_stability.launch.py
    ros2 launch escooter_stability escooter_stability.launch.py \
        preset:=meijaard2007-bicycle namespace:=bike node_name:=stability \
        params_file:=my_params.yaml log_level:=debug

Arguments (``ros2 launch ... --show-args`` lists them):

* ``preset``: the preset the model parameters start from (default
  ``seat-exs-es2``);
* ``params_file``: a parameter file whose values override the preset's
  (default: none; a ``preset`` in it is ignored for the argument's). Its
  first node section is used whatever node name it is written for, so the
  package's files (``config/escooter_params.yaml``,
  ``config/presets/*.yaml``) work with any ``node_name`` and ``namespace``;
* ``namespace`` and ``node_name`` (default ``escooter_stability``);
* ``log_level``: ``debug``, ``info`` (default), ``warn``, ``error`` or ``fatal``.

DDS discovery is kept on this host: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set
to ``LOCALHOST`` for the launched node unless it is already set in the
environment (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ros2 launch ...`` makes
the node visible on the local network).
"""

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
    ('preset', 'seat-exs-es2', 'Preset the model parameters start from: seat-exs-es2, '
     'seat-exs-es2-full or meijaard2007-bicycle.'),
    ('params_file', '', 'Parameter file applied on top of the preset (its first node '
     'section, whatever node name it names); empty for none.'),
    ('namespace', '', 'Namespace of the node.'),
    ('node_name', 'escooter_stability', 'Name of the node.'),
    ('log_level', 'info', 'Log level: debug, info, warn, error or fatal.'),
)


def file_parameters(path):
    """Return the ``ros__parameters`` of the first node section of a parameter file."""
    with open(path) as f:
        content = yaml.safe_load(f) or {}
    for section in content.values():
        if isinstance(section, dict) and 'ros__parameters' in section:
            return section['ros__parameters']
    raise RuntimeError('%s is not a ROS parameter file (no ros__parameters)' % path)


def node_action(context):
    """Return the node, from the launch arguments as given (an OpaqueFunction)."""
    args = context.launch_configurations
    parameters = [file_parameters(args['params_file'])] if args['params_file'] else []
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
