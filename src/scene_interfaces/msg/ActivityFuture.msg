# One anticipated future of a human activity (thesis Sec. 6.2.4): the next
# sub-activity, the affordance of each object, and where the hand goes.

# Next sub-activity (CAD-120 vocabulary: reaching, moving, pouring, eating,
# drinking, opening, placing, closing, scrubbing, null, cleaning).
string sub_activity

# Affordance of each tracked object in this future (CAD-120 vocabulary:
# reachable, movable, pourable, ...), aligned with object_ids.
string[] object_ids
string[] object_affordances

# Anticipated trajectory of the active hand, metres, in the header frame of
# the enclosing ActivityAnticipation, one point every trajectory_dt seconds
# after the anticipation's stamp.
geometry_msgs/Point[] hand_trajectory
float32 trajectory_dt

# Probability of this future; the futures of one anticipation sum to 1.
float32 probability
