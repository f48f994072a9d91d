# The sensing half of the graph: the simulated Kinect and segmentation.
#   ros2 launch ros2_ws/launch/perception.launch.yaml          (full Jazzy install)
#   python ros2_ws/tools/launch_runner.py ros2_ws/launch/perception.launch.yaml
launch:
  - arg:
      name: rate_hz
      default: "2.0"
  - node:
      pkg: sim_bridge
      exec: sim_bridge
      name: sim_bridge
      output: screen
      param:
        - from: "$(find-pkg-share sim_bridge)/config/sim_bridge.yaml"
        - name: rate_hz
          value: "$(var rate_hz)"
  - node:
      pkg: perception_node
      exec: perception_node
      name: perception_node
      output: screen
      param:
        - from: "$(find-pkg-share perception_node)/config/perception_node.yaml"
