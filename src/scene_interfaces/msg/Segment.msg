# One surface segment x_i of a point cloud (thesis Sec. 2.1): the unit that
# scene labelling assigns a class to. Geometry is in the frame of the
# enclosing SegmentArray's header (a z-up world frame for the simulated Kinect).

# Identifier, unique within its SegmentArray; LabeledScene and the services refer to it.
uint32 id

# Indices of the segment's points in the source cloud (row-major for an
# organised cloud: index = row * width + column). Empty if not known.
uint32[] point_indices

# The segment's own points (fields x, y, z and, where known, rgb). May be
# empty when point_indices refer to a cloud the receiver already holds.
sensor_msgs/PointCloud2 points

# Number of points in the segment (valid even when points is empty).
uint32 point_count

# Centroid of the points, metres.
geometry_msgs/Point centroid

# Mean unit surface normal (for planar segments: the plane normal).
geometry_msgs/Vector3 normal

# Oriented bounding box: centre and orientation (its axes are the principal
# axes, largest first), and full edge lengths in metres along those axes.
geometry_msgs/Pose bbox_pose
geometry_msgs/Vector3 bbox_size

# Node feature vector, in the order of SegmentArray.feature_names
# (the 52 Cornell features of Koppula et al. 2011 once computed; empty if none).
float32[] features
