# Parameters of anticipation_node (see README, "The graph").
/**:
  ros__parameters:
    model_path: ''    # Trained GP-LCRF model (.npz); empty: the model shipped with the package.
    horizon_s: 3.0    # Default anticipation horizon, seconds (> 0).
    top_k: 3    # Default number of futures returned (>= 1).
    seed: 0    # Default seed of the future sampler.
