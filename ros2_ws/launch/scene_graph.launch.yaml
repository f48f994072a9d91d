# The whole scene-understanding graph, in ROS 2's YAML launch format.
#   Full Jazzy install:  ros2 launch ros2_ws/launch/scene_graph.launch.yaml
#   Here:                python ros2_ws/tools/launch_runner.py ros2_ws/launch/scene_graph.launch.yaml
# Topics are relative in each node and resolve to the root namespace here.
launch:
  - arg:
      name: rate_hz
      default: "2.0"
      description: "Rate of the simulated camera, Hz."
  - arg:
      name: log_level
      default: "info"

  - node:
      pkg: sim_bridge
      exec: sim_bridge
      name: sim_bridge
      output: screen
      param:
        - from: "$(find-pkg-share sim_bridge)/config/sim_bridge.yaml"
        - name: rate_hz
          value: "$(var rate_hz)"
      ros_args: "--log-level $(var log_level)"

  - node:
      pkg: perception_node
      exec: perception_node
      name: perception_node
      output: screen
      param:
        - from: "$(find-pkg-share perception_node)/config/perception_node.yaml"
      remap:
        - from: camera/depth/points
          to: /camera/depth/points
      ros_args: "--log-level $(var log_level)"

  - node:
      pkg: ilcrf_node
      exec: ilcrf_node
      name: ilcrf_node
      output: screen
      param:
        - from: "$(find-pkg-share ilcrf_node)/config/ilcrf_node.yaml"
      ros_args: "--log-level $(var log_level)"

  - node:
      pkg: anticipation_node
      exec: anticipation_node
      name: anticipation_node
      output: screen
      param:
        - from: "$(find-pkg-share anticipation_node)/config/anticipation_node.yaml"
      ros_args: "--log-level $(var log_level)"

  - node:
      pkg: placing_node
      exec: placing_node
      name: placing_node
      output: screen
      param:
        - from: "$(find-pkg-share placing_node)/config/placing_node.yaml"
      ros_args: "--log-level $(var log_level)"
