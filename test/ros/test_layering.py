"""The nodes' ROS-free modules import no ROS (the layering of the node split)."""

import pytest
from support.fresh_interpreter import imported

ROS_FREE = ('escooter_stability.ros.core.status', 'escooter_stability.ros.core.speed_input',
            'escooter_stability.ros.core.answer', 'escooter_stability.ros.core.services',
            'escooter_stability.ros.callback_guards')


def ros_modules(names):
    """Return the ROS packages among the top-level module ``names``."""
    return {n for n in names if n.startswith(('rclpy', 'rcl_interfaces', 'std_msgs',
                                              'geometry_msgs', 'nav_msgs', 'diagnostic_msgs',
                                              'rosidl', 'rpyutils'))}


@pytest.mark.parametrize('module', ROS_FREE)
def test_module_imports_no_ros(module):
    names = imported([module])
    assert not ros_modules(names), (module, ros_modules(names))


def test_the_check_sees_the_ros_of_the_ros_modules():
    node = imported(['escooter_stability.ros.stability_node'])
    assert {'rclpy', 'std_msgs'} <= ros_modules(node)
    assert 'diagnostic_msgs' in ros_modules(imported(['escooter_stability.ros.diagnostics']))
