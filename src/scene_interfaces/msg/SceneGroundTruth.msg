# Ground truth of the simulated world for the cloud with the same header
# stamp on the sensor topic: never used by the perception or learning nodes at
# run time, only by evaluation.

std_msgs/Header header

# Scene identifier (e.g. "office_seed3_arr1") and its full description as
# JSON (the sim_bridge scene format).
string scene_id
string scene_json

# Part vocabulary (wall, floor, tableTop, ...): point_labels index into it.
string[] label_names

# Per point of the matching cloud (row-major, same width*height): part label
# index (65535 where there is no return) and object instance index into
# instance_names (-1 where there is no return).
uint16[] point_labels
int32[] point_instances
string[] instance_names
