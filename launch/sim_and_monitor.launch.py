"""
Launch the simulator ``escooter_sim`` and the stability node reading its odometry.

Usage (on a ROS 2 Jazzy install, after ``source install/setup.bash``)::

    ros2 launch escooter_stability sim_and_monitor.launch.py
    ros2 launch escooter_stability sim_and_monitor.launch.py preset:=seat-exs-es2-full \
        inertia_scale:=0.1 initial_speed:=6.0

Both nodes get the same ``preset`` and ``handlebar.inertia_scale``, so the monitor
analyses the vehicle that is simulated; the stability node reads ``odom`` as
nav_msgs/Odometry (twist.twist.linear.x).  DDS discovery is kept on this host
(``ROS_AUTOMATIC_DISCOVERY_RANGE`` defaults to ``LOCALHOST``).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.actions import SetEnvironmentVariable
from launch.substitutions import EnvironmentVariable
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

PACKAGE = 'escooter_stability'


def generate_launch_description():
    """Return the launch description: the discovery range and the two nodes."""
    vehicle = {
        'preset': LaunchConfiguration('preset'),
        'handlebar.inertia_scale': ParameterValue(LaunchConfiguration('inertia_scale'),
                                                  value_type=float),
    }
    return LaunchDescription([
        SetEnvironmentVariable(
            'ROS_AUTOMATIC_DISCOVERY_RANGE',
            EnvironmentVariable(
                'ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST')),
        DeclareLaunchArgument('preset', default_value='seat-exs-es2'),
        DeclareLaunchArgument('inertia_scale', default_value='0.1'),
        DeclareLaunchArgument('initial_speed', default_value='6.0'),
        Node(package=PACKAGE, executable='simulator_node', name='escooter_sim',
             parameters=[vehicle, {'initial_speed': ParameterValue(
                 LaunchConfiguration('initial_speed'), value_type=float)}],
             output='screen', emulate_tty=True),
        Node(package=PACKAGE, executable='stability_node', name='escooter_stability',
             parameters=[vehicle, {'speed.topic': 'odom', 'speed.message_type': 'Odometry'}],
             output='screen', emulate_tty=True),
    ])
