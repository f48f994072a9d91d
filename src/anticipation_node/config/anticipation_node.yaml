# Parameters of anticipation_node (see README, "The graph").
# The skeleton model is learned on UTKinect: the futures' sub_activity is a UTKinect action
# (walk, sitDown, standUp, pickUp, carry, throw, push, pull, waveHands, clapHands), not a
# CAD-120 sub-activity, and object affordances are left empty (see node.py).
/**:
  ros__parameters:
    model_path: 'default'    # Trained GP-LCRF hand model (.npz); 'default': the model shipped with the package (data/default_model.npz); empty: learn one at start-up from the UTKinect skeletons under data_dir (about half a minute).
    horizon_s: 3.0    # Default anticipation horizon, seconds [1/15, 10] (one trajectory step at least).
    top_k: 3    # Default number of futures returned (>= 1).
    seed: 0    # Seed of the future sampler for the topic anticipations (>= 0).
    data_dir: ''    # Shared data folder for start-up learning (model_path ''); empty: $SHARED_DATA_DIR or <repo>/../shared/data.
    rate_hz: 2.0    # Rate of published anticipations per person, Hz (0, 30].
    history_s: 3.0    # Seconds of skeleton history kept per person [1, 100].
    min_history_s: 0.6    # Shortest history anticipated from, seconds (>= 0.6, < history_s).
    max_objects: 64    # Most object tracks an anticipate request may carry (more: refused) and objects remembered from object_tracks (more: the one heard of longest ago is forgotten), >= 1.
