# Parameters of ilcrf_node (see README, "The graph").
/**:
  ros__parameters:
    model_path: ''    # Trained ILCRF model (.npz); empty: the model shipped with the package.
    alpha_h: 1.0    # Concentration of the Dirichlet process over latent humans (> 0).
    gibbs_sweeps: 100    # Gibbs sweeps per inference (> 0).
    seed: 0    # Default seed of the sampler.
