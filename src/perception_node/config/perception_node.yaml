# Parameters of perception_node (see README, "The graph", and the node's docstring).
/**:
  ros__parameters:
    method: region_growing        # region_growing (Sec. 2.1 + Cornell features) | plane_clustering
    max_points: 2000000           # largest accepted cloud, points
    sensor_position: [0.0, 0.0, 1.6]   # metres, cloud frame; camera/pose overrides it
    marker_stride: 8              # every n-th point of a segment in segment_markers
    region_growing:
      angle_threshold_deg: 10.0
      curvature_threshold: 0.05
      distance_threshold_m: 0.03
      distance_threshold_quadratic: 0.006
      min_segment_size: 200
      max_segment_size: 10000000
      stride: 3
      window: 5
      adaptive_range_m: 1.2
      max_window_scale: 3.0
      relaxed_curvature_threshold: 0.1
      relaxed_angle_threshold_deg: 15.0
      absorb_rounds: 1
      cluster_remainder: false
      voxel_size_m: 0.02
      radius_m: 0.06
      max_nn: 16
      feature_stride: 2
      edge_features: true
      edge_max_points: 100
    # plane_clustering only:
    voxel_size: 0.02              # metres
    plane_distance: 0.03          # RANSAC inlier distance, metres
    max_planes: 8
    min_plane_points: 3000
    cluster_eps: 0.05             # DBSCAN radius, metres
    min_cluster_points: 10
    min_segment_points: 200
    seed: 0
