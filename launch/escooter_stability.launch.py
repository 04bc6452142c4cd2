"""
Launch the escooter_stability node with the package's default parameters.

Usage (on a ROS 2 Jazzy install, after ``source install/setup.bash``)::

    ros2 launch escooter_stability escooter_stability.launch.py

DDS discovery is kept on this host: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set
to ``LOCALHOST`` for the launched node unless it is already set in the
environment (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ros2 launch ...`` makes
the node visible on the local network).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import SetEnvironmentVariable
from launch.substitutions import EnvironmentVariable
from launch_ros.actions import Node

PACKAGE = 'escooter_stability'


def generate_launch_description():
    """Return the launch description: the discovery range and the node."""
    params_file = os.path.join(
        get_package_share_directory(PACKAGE), 'config', 'escooter_params.yaml')
    return LaunchDescription([
        # Keep the user's value if there is one, else LOCALHOST.
        SetEnvironmentVariable(
            'ROS_AUTOMATIC_DISCOVERY_RANGE',
            EnvironmentVariable(
                'ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST')),
        Node(
            package=PACKAGE,
            executable='stability_node',
            name='escooter_stability',
            parameters=[params_file],
            output='screen',
            emulate_tty=True,
        ),
    ])
