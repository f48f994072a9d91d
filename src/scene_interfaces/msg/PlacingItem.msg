# An object to place or an area to place into, as the robot sees it (thesis
# Sec. 7.3: both are given as point clouds).

# Name used in ObjectPlacement.object_id / target_id.
string id

# Class, if known (e.g. "plate", "dish-rack"); empty if unknown.
string item_class

# Its point cloud (fields x, y, z), metres, in the frame of the request.
sensor_msgs/PointCloud2 cloud
