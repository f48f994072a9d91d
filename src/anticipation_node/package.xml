<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>anticipation_node</name>
  <version>0.1.0</version>
  <description>GP-LCRF human activity anticipation (thesis Ch. 6).</description>
  <maintainer email="maintainers@hallucinated-humans.org">Hallucinated Humans maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>scene_interfaces</exec_depend>
  <exec_depend>perception_node</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- bag_export writes bags with rosbags, which has no rosdep key: pip install rosbags
       (README, "On a full ROS 2 Jazzy install") -->

  <!-- evaluation figures only -->
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
