"""
Launch the simulator ``escooter_sim`` and the stability node reading its odometry.

Usage (on a ROS 2 Jazzy install, after ``source install/setup.bash``)::

    ros2 launch escooter_stability sim_and_monitor.launch.py
    ros2 launch escooter_stability sim_and_monitor.launch.py preset:=seat-exs-es2-full \
        inertia_scale:=0.1 initial_speed:=6.0

Both nodes get the same ``preset`` and ``handlebar.inertia_scale``, so the monitor
analyses the vehicle that is simulated; the stability node reads ``odom`` as
nav_msgs/Odometry (twist.twist.linear.x).  DDS discovery is kept on this host
(``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set to ``LOCALHOST`` unless it is already
set in the environment).

Arguments (``ros2 launch ... --show-args`` lists them, with these texts):

* ``preset``: the preset of both nodes (default ``seat-exs-es2``);
* ``inertia_scale``: ``handlebar.inertia_scale`` of both nodes (default ``0.1``).
  Not the parameter's default of 1.0, on purpose: the ES2 as measured
  (``inertia_scale:=1.0``) is self-stable at no speed, while with a handlebar
  inertia scaled by 0.1 it is self-stable from 4.56 to 9.18 m/s, around the
  default ``initial_speed``; that is the vehicle of the simulator session in
  ``docs/ros.md``;
* ``initial_speed``: the simulator's ``initial_speed``, m/s, the speed it
  starts at and returns to on ``~/reset`` (default ``6.0``).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.actions import SetEnvironmentVariable
from launch.substitutions import EnvironmentVariable
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

PACKAGE = 'escooter_stability'

#: (name, default, description) of each launch argument.
ARGUMENTS = (
    ('preset', 'seat-exs-es2', 'Preset of both nodes: seat-exs-es2 (default), '
     'seat-exs-es2-full or meijaard2007-bicycle.'),
    ('inertia_scale', '0.1', 'handlebar.inertia_scale of both nodes. Default 0.1, not the '
     'parameter default 1.0: the ES2 as measured (1.0) is self-stable at no speed, at 0.1 '
     'from 4.56 to 9.18 m/s, around the default initial_speed.'),
    ('initial_speed', '6.0', 'Speed the simulator starts at and returns to on ~/reset, '
     'm/s. Default 6.0.'),
)


def generate_launch_description():
    """Return the launch description: arguments, the discovery range and the two nodes."""
    vehicle = {
        'preset': ParameterValue(LaunchConfiguration('preset'), value_type=str),
        'handlebar.inertia_scale': ParameterValue(LaunchConfiguration('inertia_scale'),
                                                  value_type=float),
    }
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=description)
         for name, default, description in ARGUMENTS]
        + [
            SetEnvironmentVariable(
                'ROS_AUTOMATIC_DISCOVERY_RANGE',
                EnvironmentVariable(
                    'ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST')),
            Node(package=PACKAGE, executable='simulator_node', name='escooter_sim',
                 parameters=[vehicle, {'initial_speed': ParameterValue(
                     LaunchConfiguration('initial_speed'), value_type=float)}],
                 output='screen', emulate_tty=True),
            Node(package=PACKAGE, executable='stability_node', name='escooter_stability',
                 parameters=[vehicle, {'speed.topic': 'odom', 'speed.message_type': 'Odometry'}],
                 output='screen', emulate_tty=True),
        ])
