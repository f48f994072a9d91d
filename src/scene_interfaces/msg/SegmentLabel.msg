# The class of one segment and the distribution it was chosen from.

# The segment (Segment.id) this label belongs to.
uint32 segment_id

# The most probable class, one of LabeledScene.class_names.
string label

# Posterior marginal probability of each class, in the order of
# LabeledScene.class_names; sums to 1.
float32[] probabilities
