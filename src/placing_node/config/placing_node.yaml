# Parameters of placing_node (see README, "The graph").
/**:
  ros__parameters:
    model_path: ''    # Trained placing model (.npz); empty: the model shipped with the package.
    known_pair_model: true    # Rank a request whose object and area item_class name a task of the model ('<object>|<area>', e.g. plate|rack1) with that task's own weights (SESO); otherwise, or when false, with the vote of all tasks (NENO).
    top_k: 5    # Default number of ranked placements per object (>= 1).
    seed: 0    # Seed of candidate sampling (>= 0); the same request gives the same answer.
    n_candidates: 300    # Candidate placements sampled per request [1, 2000].
    reject_colliding: true    # Drop the sampled candidates that start inside the area's collision model (built from its cloud, a penetration query each) before ranking.
    max_stability_checks: 30    # With check_stability: most ranked placements simulated per request (>= 1).
    object_model: hull    # For reject_colliding and check_stability: the object's collision model built from its cloud, 'hull' (one convex hull) or 'parts' (convex parts of an octree, keeps hollows).
    area_model: parts    # For reject_colliding and check_stability: the area's collision model built from its cloud, 'parts' (convex parts of an octree) or 'cubes' (one 7.5 mm cube per 5 mm voxel).
