# Parameters of placing_node (see README, "The graph").
/**:
  ros__parameters:
    model_path: ''    # Trained placing model (.npz); empty: the model shipped with the package.
    top_k: 5    # Default number of ranked placements per object (>= 1).
    seed: 0    # Seed of candidate sampling.
    n_candidates: 300    # Candidate placements sampled per request (>= 1).
