# A set of human poses (e.g. the hallucinated humans of the latest inference).
std_msgs/Header header
HumanPose[] humans
