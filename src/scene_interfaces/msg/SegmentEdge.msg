# Pairwise features of two neighbouring segments (thesis Eq. 2.1, the edge
# features of the object-object CRF potential): colour (HSV) difference,
# displacement, co-planarity, relative position.

# Segment ids (Segment.id) of the two ends; features are those of source relative to target.
uint32 source
uint32 target

# Values in the order of SegmentArray.edge_feature_names.
float32[] features
