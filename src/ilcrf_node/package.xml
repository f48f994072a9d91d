<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ilcrf_node</name>
  <version>0.1.0</version>
  <description>Infinite Latent CRF: hallucinated humans, object affordances, scene labelling and arrangement (thesis Ch. 3-5).</description>
  <maintainer email="maintainers@hallucinated-humans.org">Hallucinated Humans maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>scene_interfaces</exec_depend>
  <exec_depend>perception_node</exec_depend>
  <!-- the 20 -> 15 joint mapping of UTKinect and the shared data paths (skeleton.py) -->
  <exec_depend>anticipation_node</exec_depend>
  <!-- scene_adapter generates the arrangement rooms with sim_bridge's room generator -->
  <exec_depend>sim_bridge</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>

  <!-- evaluation figures only -->
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>action_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
