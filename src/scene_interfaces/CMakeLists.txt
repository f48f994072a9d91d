cmake_minimum_required(VERSION 3.8)
project(scene_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Segment.msg"
  "msg/SegmentEdge.msg"
  "msg/SegmentArray.msg"
  "msg/SegmentLabel.msg"
  "msg/LabeledScene.msg"
  "msg/HumanPose.msg"
  "msg/HumanPoseArray.msg"
  "msg/ObjectPlacement.msg"
  "msg/PlacementHeatmap.msg"
  "msg/PlacingItem.msg"
  "msg/SkeletonFrame.msg"
  "msg/ObjectTrack.msg"
  "msg/ActivityFuture.msg"
  "msg/ActivityAnticipation.msg"
  "msg/SceneGroundTruth.msg"
  "srv/SegmentCloud.srv"
  "srv/LabelScene.srv"
  "srv/ArrangeObjects.srv"
  "srv/PlanPlacements.srv"
  "srv/Anticipate.srv"
  "srv/LoadScene.srv"
  "srv/GenerateScene.srv"
  "srv/CheckPlacementStability.srv"
  "srv/AddObject.srv"
  "srv/RemoveObject.srv"
  "srv/SetCameraPose.srv"
  "action/ExecutePlacements.action"
  "action/ArrangeObjects.action"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs sensor_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
