# A labelled scene: every segment's class, with the hallucinated humans that
# the ILCRF used as context (thesis Ch. 5.1, scene labelling).

# Stamp and frame of the labelled SegmentArray.
std_msgs/Header header

# Class vocabulary: the order of every SegmentLabel.probabilities.
string[] class_names

# One label per labelled segment.
SegmentLabel[] labels

# Hallucinated humans sampled during inference, with their weights.
HumanPose[] humans
