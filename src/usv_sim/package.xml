<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>usv_sim</name>
  <version>0.1.0</version>
  <description>Unicycle multi-USV simulator with an erratic moving obstacle, scenarios, the usv-batch runner, sim_node, recorder_node (rosbag2 MCAP) and usv-analyze.</description>
  <maintainer email="maintainers@usv-ngc.invalid">USV NGC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>usv_msgs_py</exec_depend>
  <exec_depend>usv_planner</exec_depend>
  <exec_depend>usv_guidance</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags, mcap and mcap-ros2-support have no rosdep keys: requirements.txt pins them. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
