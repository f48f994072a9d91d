# A hallucinated (or observed) human configuration h = (pose type, location,
# orientation) of thesis Sec. 3.1, with its 15-joint skeleton placed in the scene.

# The six pose types, clustered from real Kinect skeletons (thesis Fig. 3.1).
# The order is fixed by the shipped pose model; names describe each cluster.
uint8 POSE_TYPE_COUNT=6
uint8 pose_type
string pose_type_name

# Position of the pose's root (the torso joint projected to the floor, z = its
# height above the floor reference) and its heading (a rotation about z),
# in the frame of the enclosing message's header.
geometry_msgs/Pose pose

# The 15 joints in the order of SkeletonFrame's JOINT_* constants, metres,
# in the same frame.
geometry_msgs/Point[15] joints

# Weight of this human in the posterior: for the ILCRF the fraction of
# Gibbs samples that chose it (sums to 1 over a message's humans).
float32 weight
