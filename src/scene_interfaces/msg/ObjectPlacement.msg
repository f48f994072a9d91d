# Where one object goes: the answer of arrangement (thesis Sec. 5.2) and of
# placing (Ch. 7) for one object.

# The object, as named in the request, and its class (e.g. "monitor", "plate").
string object_id
string object_class

# The placing area or supporting object it goes on or into (a segment id as
# a string, a PlacingItem.id, or a scene object id).
string target_id

# Pose of the object's frame, in the frame of the request's header.
geometry_msgs/Pose pose

# Stability score (placing: SVM margin or the probability that the object
# stays put; higher is more stable). NaN where not computed.
float32 stability_score

# Semantic score (arrangement: the placement's posterior probability under the
# ILCRF; placing: the preferred-orientation / semantic term). NaN where not computed.
float32 semantic_score

# The combined score the placements were ranked by.
float32 score
