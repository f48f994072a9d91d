# One frame of a tracked 15-joint human skeleton (the Kinect / OpenNI joint
# set used by CAD-60, CAD-120 and the thesis), e.g. from a skeleton tracker.

uint8 JOINT_HEAD=0
uint8 JOINT_NECK=1
uint8 JOINT_TORSO=2
uint8 JOINT_LEFT_SHOULDER=3
uint8 JOINT_LEFT_ELBOW=4
uint8 JOINT_RIGHT_SHOULDER=5
uint8 JOINT_RIGHT_ELBOW=6
uint8 JOINT_LEFT_HIP=7
uint8 JOINT_LEFT_KNEE=8
uint8 JOINT_RIGHT_HIP=9
uint8 JOINT_RIGHT_KNEE=10
uint8 JOINT_LEFT_HAND=11
uint8 JOINT_RIGHT_HAND=12
uint8 JOINT_LEFT_FOOT=13
uint8 JOINT_RIGHT_FOOT=14
uint8 JOINT_COUNT=15

# Capture time (header.stamp) and frame of the joints.
std_msgs/Header header

# Identifier of the tracked person (stable across frames).
string person_id

# Joint positions, metres, in the order of the JOINT_* constants. A joint
# the tracker lost is NaN.
geometry_msgs/Point[15] joints

# Tracker confidence of each joint in [0, 1]; 0 for a lost joint.
float32[15] confidence
