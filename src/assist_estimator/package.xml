<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>assist_estimator</name>
  <version>0.1.0</version>
  <description>Kalman hand tracker with dropout handling, and box co-transport by imitation.</description>
  <maintainer email="assist@example.org">assist team</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_python</buildtool_depend>

  <exec_depend>assist_common</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>human_sim</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-filterpy-pip</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-pydantic</exec_depend>
  <exec_depend>rclpy</exec_depend>

  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
