"""Plain Open3D DBSCAN segmentation, the speed and quality baseline.

Voxel-downsample, cluster the voxel centres with Open3D's DBSCAN, give
every input point its voxel's cluster. No normals, no planes: Euclidean
clustering only. (The foundation's RANSAC-plane-removal + DBSCAN segmenter,
``perception_node.plane_clustering``, is the second baseline.)
"""
from __future__ import annotations

import numpy as np
import open3d as o3d

from ..normals import finite_rows
from ..region_growing import relabel_by_size


def dbscan_segmentation(points, voxel_size_m=0.02, eps_m=0.05, min_points=10,
                        min_segment_size=200) -> np.ndarray:
    """Segment a cloud by Euclidean DBSCAN on voxel centres.

    Parameters
    ----------
    points : (h, w, 3) or (n, 3) float, metres
    voxel_size_m : float
        Voxel edge, metres.
    eps_m : float
        DBSCAN neighbourhood radius, metres.
    min_points : int
        DBSCAN core-point neighbourhood size, voxels.
    min_segment_size : int
        Clusters of fewer input points are unlabelled.

    Returns
    -------
    labels : same leading shape as ``points``, int64, -1 for none
    """
    points = np.asarray(points)
    if points.shape[-1:] != (3,) or points.ndim not in (2, 3):
        raise ValueError(f'points: expected (h, w, 3) or (n, 3) float metres, got {points.shape}')
    flat = points.reshape(-1, 3)
    valid = finite_rows(flat)
    labels = np.full(len(flat), -1, dtype=np.int64)
    pv = flat[valid].astype(np.float64)
    if len(pv) == 0:
        return labels.reshape(points.shape[:-1])
    key = np.floor((pv - pv.min(axis=0)) / voxel_size_m).astype(np.int64)
    dims = key.max(axis=0) + 1
    lin = (key[:, 0] * dims[1] + key[:, 1]) * dims[2] + key[:, 2]
    _, voxel_of, count = np.unique(lin, return_inverse=True, return_counts=True)
    centres = np.stack([np.bincount(voxel_of, weights=pv[:, a]) / count for a in range(3)], 1)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(centres))
    clusters = np.asarray(cloud.cluster_dbscan(eps=eps_m, min_points=min_points))
    labels[valid] = clusters[voxel_of]
    labels, _ = relabel_by_size(labels, min_segment_size, np.iinfo(np.int64).max)
    return labels.reshape(points.shape[:-1])
