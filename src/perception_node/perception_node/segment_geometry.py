"""Geometric summary of a segment: centroid, normal, oriented bounding box."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SegmentGeometry:
    """Geometry of one segment.

    Attributes
    ----------
    indices : (m,) int64
        Indices of the segment's points in the flattened input cloud.
    centroid : (3,) float64, metres
    normal : (3,) float64
        Unit normal of the best-fit plane (direction of least variance),
        oriented towards +z (or +x for vertical planes) for a stable sign.
    bbox_center : (3,) float64, metres
    bbox_axes : (3, 3) float64
        Columns are the principal axes, largest extent first (a rotation).
    bbox_size : (3,) float64, metres
        Full edge lengths along ``bbox_axes``.
    """

    indices: np.ndarray
    centroid: np.ndarray
    normal: np.ndarray
    bbox_center: np.ndarray
    bbox_axes: np.ndarray
    bbox_size: np.ndarray


def segment_geometry(points: np.ndarray, indices: np.ndarray) -> SegmentGeometry:
    """Summarise the points of one segment by PCA.

    Parameters
    ----------
    points : (m, 3) float, metres
        The segment's points (finite).
    indices : (m,) int
        Their indices in the flattened source cloud.

    Returns
    -------
    SegmentGeometry
    """
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise ValueError(f'points: expected (m, 3) float metres with m >= 1, got {points.shape}')
    centroid = points.mean(axis=0)
    centred = points - centroid
    cov = centred.T @ centred / max(len(points), 1)
    eigval, eigvec = np.linalg.eigh(cov)          # ascending
    axes = eigvec[:, ::-1].copy()                 # largest first
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    normal = eigvec[:, 0].copy()
    reference = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) > 0.1 else np.array([1.0, 0.0, 0.0])
    if normal @ reference < 0:
        normal = -normal
    local = centred @ axes
    lo, hi = local.min(axis=0), local.max(axis=0)
    center = centroid + axes @ ((lo + hi) / 2.0)
    return SegmentGeometry(np.asarray(indices, dtype=np.int64), centroid, normal, center, axes,
                           hi - lo)
