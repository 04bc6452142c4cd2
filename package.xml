<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>escooter_stability</name>
  <version>0.1.0</version>
  <description>
    Linear stability analysis of an e-scooter multibody model (a Whipple-like
    bicycle model with the geometry of a stand-up e-scooter), exposed as a
    ROS 2 node and a command line tool.
  </description>
  <maintainer email="maintainers@users.noreply.escooterstability.example">escooter_stability maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- The symbolic derivation: make generate and test/test_codegen.py only. -->
  <test_depend>python3-sympy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
