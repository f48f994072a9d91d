# The top-k anticipated futures of one person, most probable first.

# Stamp of the last observed frame; frame of the trajectories.
std_msgs/Header header
string person_id

# The sub-activity (or action) the model believes is going on now, in the
# vocabulary of ActivityFuture.sub_activity.
string current_sub_activity

# How far ahead the futures reach, seconds.
float32 horizon_s

ActivityFuture[] futures
