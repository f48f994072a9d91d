# One anticipated future of a human activity (thesis Sec. 6.2.4): the next
# sub-activity, the affordance of each object, and where the hand goes.

# Next sub-activity or action, in the vocabulary of the model that made it:
# anticipation_node's skeleton model (the shipped one) names UTKinect actions
# (walk, sitDown, standUp, pickUp, carry, throw, push, pull, waveHands,
# clapHands); the CAD-120 label model of the evaluations names CAD-120
# sub-activities (reaching, moving, pouring, eating, drinking, opening,
# placing, closing, scrubbing, null, cleaning). Empty if the model has no
# label for it.
string sub_activity

# Affordance of each tracked object in this future (CAD-120 vocabulary:
# reachable, movable, pourable, ...), aligned with object_ids; an empty string
# where the model anticipates none (the skeleton model anticipates no
# affordances and leaves every entry empty).
string[] object_ids
string[] object_affordances

# Anticipated trajectory of the active hand, metres, in the header frame of
# the enclosing ActivityAnticipation, one point every trajectory_dt seconds
# after the anticipation's stamp.
geometry_msgs/Point[] hand_trajectory
float32 trajectory_dt

# Probability of this future; the futures of one anticipation sum to 1.
float32 probability
