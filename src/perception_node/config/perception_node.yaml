# Parameters of perception_node (see README, "The graph").
/**:
  ros__parameters:
    max_points: 2000000       # largest accepted cloud, points
    voxel_size: 0.02          # metres
    plane_distance: 0.03      # RANSAC inlier distance, metres
    max_planes: 8
    min_plane_points: 3000
    cluster_eps: 0.05         # DBSCAN radius, metres
    min_cluster_points: 10
    min_segment_points: 200
    seed: 0
