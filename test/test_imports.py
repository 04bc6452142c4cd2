"""The layering holds at import time: runtime without sympy or matplotlib, science without ROS."""

import pytest
from support.fresh_interpreter import imported, loaded_modules

RUNTIME = ('escooter_stability.model', 'escooter_stability.analysis',
           'escooter_stability.ros.stability_node')
SCIENCE = ('escooter_stability.specs', 'escooter_stability.parameters',
           'escooter_stability.model', 'escooter_stability.analysis',
           'escooter_stability.ros.core.stability_config', 'escooter_stability.generate_params')


def test_runtime_imports_neither_sympy_nor_matplotlib():
    names = imported(RUNTIME)
    assert 'rclpy' in names and 'numpy' in names  # the check sees what is imported
    assert not names & {'sympy', 'matplotlib'}, names & {'sympy', 'matplotlib'}


@pytest.mark.parametrize('module', SCIENCE)
def test_science_imports_no_ros(module):
    names = imported([module])
    ros = {n for n in names if n.startswith(('rclpy', 'rcl_interfaces', 'std_msgs',
                                             'geometry_msgs', 'rosidl', 'rpyutils'))}
    assert not ros, (module, ros)
    assert 'sympy' not in names and 'matplotlib' not in names, module


LAZY = {'rosbags', 'mcap', 'mcap_ros2', 'bokeh', 'selenium'}


def test_node_simulator_and_cli_load_no_bag_or_dashboard_library():
    """rosbags, mcap, bokeh and selenium are loaded only by the subcommands that need them."""
    names = imported(['escooter_stability.ros.stability_node',
                      'escooter_stability.ros.simulator_node', 'escooter_stability.cli',
                      'escooter_stability.ros.core.replay', 'escooter_stability.ros.core.bags',
                      'escooter_stability.ros.dashboard'])
    assert 'rclpy' in names  # the check sees what is imported
    assert not names & LAZY, names & LAZY


def test_the_bag_and_dashboard_code_really_loads_them():
    code = ('from escooter_stability.ros.core import bags\nbags.typestore()\n'
            'from escooter_stability.commands import dashboard\n'
            'import bokeh.server.server\n')
    assert loaded_modules(code) & LAZY == {'rosbags', 'bokeh'}
