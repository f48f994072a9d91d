<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>perception_node</name>
  <version>0.1.0</version>
  <description>Segments RGB-D point clouds into surface segments and computes the Cornell segment features (thesis Sec. 2.1).</description>
  <maintainer email="maintainers@hallucinated-humans.org">Hallucinated Humans maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>scene_interfaces</exec_depend>
  <!-- not sim_bridge, though evaluation/ imports it: sim_bridge exec_depends on this
       package, and colcon refuses the cycle (tests/test_manifests.py) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- rosdep knows open3d by its pip key only (no python3-open3d) -->
  <exec_depend>python3-open3d-pip</exec_depend>

  <!-- evaluation figures only -->
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
