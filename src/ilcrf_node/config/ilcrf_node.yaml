# Parameters of ilcrf_node (see README, "The graph").
/**:
  ros__parameters:
    model_path: ''    # Trained ILCRF model (.npz); empty: the model shipped with the package.
    alpha_h: 1.0    # Concentration of the Dirichlet process over latent humans (finite, > 0).
    gibbs_sweeps: 40    # Gibbs sweeps per inference (2 to 10000); the first quarter is burn-in.
    seed: 0    # Default seed of the sampler (>= 0; used when a request gives seed 0).
    frame_id: world    # Frame of the scene, the placements and the humans.
    heatmap_resolution: 0.1    # Cell edge of the placement heatmaps, metres (>= 0.01).
