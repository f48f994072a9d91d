# The placement probability of one object over the floor plan of a room
# (thesis Fig. 5.8): a regular grid in the xy-plane of the header frame.

std_msgs/Header header
string object_class

# Lower-left corner of cell (0, 0), metres, and the cell edge, metres.
float32 origin_x
float32 origin_y
float32 resolution

# Grid size; probabilities are row-major (index = iy * width + ix) and sum to 1.
uint32 width
uint32 height
float32[] probabilities
