"""First segmentation: RANSAC plane removal, then Euclidean clustering.

Large planes (floor, walls, table tops) are peeled off one by one with
RANSAC; what remains is split into Euclidean clusters with DBSCAN. This is
the foundation's segmenter and the plain Open3D baseline that the
smoothness-based region growing of thesis Sec. 2.1 is measured against.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from .segment_geometry import SegmentGeometry, segment_geometry


@dataclass(frozen=True)
class PlaneClusteringParams:
    """Hyperparameters of :func:`segment_planes_and_clusters` (metres, counts)."""

    voxel_size: float = 0.02
    plane_distance: float = 0.03
    max_planes: int = 8
    min_plane_points: int = 3000
    cluster_eps: float = 0.05
    min_cluster_points: int = 10
    min_segment_points: int = 200
    ransac_iterations: int = 300
    seed: int = 0

    def __post_init__(self):
        for name in ('voxel_size', 'plane_distance', 'cluster_eps'):
            # inf was accepted: one voxel, plane or cluster of the whole cloud
            if not 0 < getattr(self, name) < np.inf:
                raise ValueError(f'{name}: expected finite > 0 metres, got {getattr(self, name)}')
        for name in ('max_planes', 'min_plane_points', 'min_cluster_points',
                     'min_segment_points', 'ransac_iterations'):
            if getattr(self, name) < 0:
                raise ValueError(f'{name}: expected >= 0, got {getattr(self, name)}')
        # numpy's Generator takes no negative seed; refused here, not at the first cloud
        if self.seed < 0:
            raise ValueError(f'seed: expected an int >= 0, got {self.seed}')


def fit_plane_ransac(points: np.ndarray, distance_threshold: float, iterations: int,
                     rng: np.random.Generator, max_scored_points: int = 20000):
    """Find the plane with the most inliers by RANSAC, all hypotheses at once.

    Parameters
    ----------
    points : (n, 3) float, metres
    distance_threshold : float, metres
        Inlier distance to the plane.
    iterations : int
        Number of 3-point hypotheses.
    rng : numpy.random.Generator
        Source of the samples (the result is deterministic for a seed).
    max_scored_points : int
        Hypotheses are scored on a random subset of at most this many points.

    Returns
    -------
    normal : (3,) float64
        Unit normal of the best plane.
    offset : float
        Plane offset d in ``normal @ x + d = 0``, metres.
    inliers : (m,) int64
        Indices of all points within ``distance_threshold`` of the plane.
    """
    n = len(points)
    samples = points[rng.integers(0, n, size=(iterations, 3))]
    normals = np.cross(samples[:, 1] - samples[:, 0], samples[:, 2] - samples[:, 0])
    norms = np.linalg.norm(normals, axis=1)
    valid = norms > 1e-12
    normals[valid] /= norms[valid, None]
    offsets = -np.einsum('ij,ij->i', normals, samples[:, 0])
    scored = points if n <= max_scored_points else points[rng.choice(n, max_scored_points,
                                                                     replace=False)]
    counts = (np.abs(scored.astype(np.float32) @ normals.T.astype(np.float32)
                     + offsets.astype(np.float32)) < distance_threshold).sum(axis=0)
    counts[~valid] = -1
    best = int(np.argmax(counts))
    inliers = np.flatnonzero(np.abs(points @ normals[best] + offsets[best]) < distance_threshold)
    return normals[best], float(offsets[best]), inliers


@dataclass(frozen=True)
class SegmentationResult:
    """Segments of one cloud.

    Attributes
    ----------
    labels : (n,) int64
        Segment index of every input point, -1 for unsegmented or NaN points.
    segments : list of SegmentGeometry
        One per segment; ``segments[k]`` holds the points with label k.
    is_plane : (k,) bool
        Whether segment k came from RANSAC plane removal.
    """

    labels: np.ndarray
    segments: list
    is_plane: np.ndarray


def segment_planes_and_clusters(points: np.ndarray,
                                params: PlaneClusteringParams = PlaneClusteringParams()
                                ) -> SegmentationResult:
    """Segment a cloud into large planes and Euclidean clusters.

    Parameters
    ----------
    points : (n, 3) or (h, w, 3) float, metres
        The cloud; NaN or infinite points are ignored (label -1).
    params : PlaneClusteringParams

    Returns
    -------
    SegmentationResult
        Labels refer to the flattened cloud (row-major for organised input).

    Raises
    ------
    ValueError
        If ``points`` is not (n, 3) / (h, w, 3) or has no finite point.
    """
    points = np.asarray(points)
    if points.ndim == 3 and points.shape[2] == 3:
        points = points.reshape(-1, 3)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f'points: expected (n, 3) or (h, w, 3) float metres, got {points.shape}')
    labels = np.full(len(points), -1, dtype=np.int64)
    finite = np.flatnonzero(np.isfinite(points).all(axis=1))
    if len(finite) == 0:
        raise ValueError('points: the cloud has no finite point')
    valid = points[finite].astype(np.float64)

    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(valid))
    down = cloud.voxel_down_sample(params.voxel_size)
    down_pts = np.asarray(down.points)
    down_labels = np.full(len(down_pts), -1, dtype=np.int64)
    is_plane = []
    remaining = np.arange(len(down_pts))
    rng = np.random.default_rng(params.seed)
    # A plane of min_plane_points at ~2 m (5 mm pixel footprint) covers this many voxels.
    voxel_min_plane = max(3, int(params.min_plane_points * (0.005 / params.voxel_size) ** 2))
    for _ in range(params.max_planes):
        if len(remaining) < max(voxel_min_plane, 3):
            break
        _, _, inliers = fit_plane_ransac(down_pts[remaining], params.plane_distance,
                                         params.ransac_iterations, rng)
        if len(inliers) < voxel_min_plane:
            break
        inliers = remaining[inliers]
        # A RANSAC plane can span several disjoint patches (two tables at one
        # height); keep only its largest connected part as one segment.
        plane = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(down_pts[inliers]))
        parts = np.asarray(plane.cluster_dbscan(eps=4 * params.voxel_size, min_points=3))
        if parts.max(initial=-1) < 0:
            break
        largest = np.bincount(parts[parts >= 0]).argmax()
        keep = inliers[parts == largest]
        if len(keep) < voxel_min_plane:
            break
        down_labels[keep] = len(is_plane)
        is_plane.append(True)
        remaining = np.setdiff1d(remaining, keep, assume_unique=True)

    if len(remaining) > 0:
        rest = down.select_by_index(remaining.tolist())
        clusters = np.asarray(rest.cluster_dbscan(eps=params.cluster_eps,
                                                  min_points=params.min_cluster_points))
        for c in range(clusters.max(initial=-1) + 1):
            down_labels[remaining[clusters == c]] = len(is_plane)
            is_plane.append(False)

    # Every original point takes the label of its voxel representative.
    dist, nearest = cKDTree(down_pts).query(valid, k=1, distance_upper_bound=2 * params.voxel_size)
    hit = np.isfinite(dist)
    labels[finite[hit]] = down_labels[nearest[hit]]

    segments, flags = [], []
    relabel = np.full(len(is_plane) + 1, -1, dtype=np.int64)
    counts = np.bincount(labels[labels >= 0], minlength=len(is_plane))
    order = np.argsort(labels, kind='stable')
    sorted_labels = labels[order]
    starts = np.searchsorted(sorted_labels, np.arange(len(is_plane)))
    for k in range(len(is_plane)):
        if counts[k] < params.min_segment_points:
            continue
        idx = order[starts[k]:starts[k] + counts[k]]
        relabel[k] = len(segments)
        segments.append(segment_geometry(points[idx], idx))
        flags.append(is_plane[k])
    labels = np.where(labels >= 0, relabel[labels], -1)
    return SegmentationResult(labels, segments, np.asarray(flags, dtype=bool))
