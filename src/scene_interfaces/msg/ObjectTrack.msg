# An object's observed positions over the skeleton history of an
# Anticipate request.

string object_id
# Object class (e.g. "cup", "microwave"); used for the affordance vocabulary.
string object_class

# Stamps of the observations and the object's centroid at each, metres.
builtin_interfaces/Time[] stamps
geometry_msgs/Point[] positions
