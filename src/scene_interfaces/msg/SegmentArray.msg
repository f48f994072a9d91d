# The segments of one point cloud, with their node and edge features.

# Stamp and frame of the source cloud; all geometry below is in this frame.
std_msgs/Header header

# Size of the source cloud (height 1 for an unorganised cloud), so that
# Segment.point_indices can be mapped back to pixels.
uint32 cloud_height
uint32 cloud_width

# The segments.
Segment[] segments

# Names of the entries of every Segment.features, in order (travel with the vectors).
string[] feature_names

# Pairs of neighbouring segments and their features.
SegmentEdge[] edges

# Names of the entries of every SegmentEdge.features, in order.
string[] edge_feature_names

# Name of the segmentation method that produced this array (e.g.
# "plane_removal_euclidean_clustering", "smoothness_region_growing").
string method
