"""Pairwise segment features, the edge features ``phi_oo`` of thesis Eq. 2.1.

Thesis Sec. 2.2: the edge potentials use "features such as difference of HSV
colors, displacement or co-planarity of the two segments" (its ref. [1], the
Cornell scene-labelling work). The eleven features below are those of the
feature code published with the Cornell data set, for an ordered pair
``(i, j)`` of segments whose closest points are nearer than 0.6 m (the
Cornell neighbourhood); both orders are emitted, as there:

===================== ========================================================
horizontal_distance   ``|c_i - c_j|`` in the horizontal plane, metres
vertical_displacement ``z(c_i) - z(c_j)``, metres
closest_distance      distance between the segments' closest points, metres
angle_difference      ``acos(n_i.z) - acos(n_j.z)``, radians
normal_dot            ``|n_i . n_j|``
innerness             ``rho(c_i) - rho(c_j)``, rho the horizontal range from
                      the sensor, metres
h_difference          ``|HAvg_i - HAvg_j|``, degrees
s_difference          ``SAvg_i - SAvg_j``
v_difference          ``VAvg_i - VAvg_j``
coplanarity           ``min(1 / |(c_i - c_j) . n_i|, 1000)`` if ``|n_i . n_j|
                      > 0.9`` else -1, 1/metres
convexity             1 if ``n_i . (c_i - c_j) <= 0`` and ``n_j . (c_j - c_i)
                      <= 0`` (the local convexity criterion) or ``|n_i . n_j|
                      > 0.95``, else 0
===================== ========================================================

(c: centroid, n: normal facing the sensor, z up.) The original caps the
coplanarity at 1000 only for a zero distance: its ``fabs(d) < (1/1000)`` is
an integer division, so the cap never applies otherwise. We cap at 1000, the
evident intent.

The closest distance is computed between at most ``max_points`` evenly spaced
points of each segment (KD-trees), after ruling out pairs whose bounding
boxes are already farther apart than the neighbourhood.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .features import NamedColumns, SegmentFeatures
from .normals import finite_rows

EDGE_FEATURE_NAMES = ('horizontal_distance', 'vertical_displacement', 'closest_distance',
                      'angle_difference', 'normal_dot', 'innerness', 'h_difference',
                      's_difference', 'v_difference', 'coplanarity', 'convexity')
#: Segments whose closest points are nearer than this are neighbours, metres.
NEIGHBOUR_DISTANCE_M = 0.6


@dataclass(frozen=True)
class EdgeFeatures(NamedColumns):
    """Features of the ordered neighbour pairs of one cloud.

    Attributes
    ----------
    pairs : (e, 2) int64
        Segment ids ``(i, j)`` of each row (both orders of each neighbour pair).
    names : tuple of str
        :data:`EDGE_FEATURE_NAMES`.
    values : (e, 11) float64
    """

    pairs: np.ndarray
    names: tuple
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.pairs)


def closest_distances(points, labels, segment_ids, max_distance=NEIGHBOUR_DISTANCE_M,
                      max_points=200):
    """Closest-point distance of every pair of segments nearer than ``max_distance``.

    Parameters
    ----------
    points : (n, 3) float, metres
    labels : (n,) int
        Segment id per point, -1 for none.
    segment_ids : (m,) int
        The segments to pair.
    max_distance : float, metres
    max_points : int
        Each segment is represented by at most this many of its points,
        evenly spaced in index order.

    Returns
    -------
    pairs : (p, 2) int64
        Unordered pairs ``i < j`` (as positions into ``segment_ids``).
    distances : (p,) float64, metres
    """
    points = np.asarray(points)
    labels = np.asarray(labels)
    segment_ids = np.asarray(segment_ids, dtype=np.int64)
    m = len(segment_ids)
    empty = (np.zeros((0, 2), dtype=np.int64), np.zeros(0))
    if m < 2:
        return empty
    use = finite_rows(points) & (labels >= 0)
    top = int(max(labels.max(initial=0), segment_ids.max())) + 1
    pos = np.full(top, -1, dtype=np.int64)
    pos[segment_ids] = np.arange(m)
    idx = np.flatnonzero(use)
    seg = pos[labels[idx]]
    keep = seg >= 0
    idx, seg = idx[keep], seg[keep]
    order = np.argsort(seg, kind='stable')
    idx, seg = idx[order], seg[order]
    count = np.bincount(seg, minlength=m)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    # At most max_points evenly spaced representatives per segment, vectorised.
    n_rep = np.minimum(count, max_points)
    rep_seg = np.repeat(np.arange(m), n_rep)
    rank = np.arange(len(rep_seg)) - np.repeat(np.cumsum(n_rep) - n_rep, n_rep)
    pick = start[rep_seg] + (rank * count[rep_seg]) // np.maximum(n_rep[rep_seg], 1)
    reps = points[idx[pick]].astype(np.float64)
    bounds = np.concatenate([[0], np.cumsum(n_rep)])
    present = n_rep > 0
    lo = np.full((m, 3), np.inf)
    hi = np.full((m, 3), -np.inf)
    if len(reps):
        lo[present] = np.minimum.reduceat(reps, bounds[:-1][present], axis=0)
        hi[present] = np.maximum.reduceat(reps, bounds[:-1][present], axis=0)
    # Box-to-box distance is a lower bound of the point-to-point distance.
    with np.errstate(invalid='ignore'):
        gap = np.maximum(0.0, np.maximum(lo[:, None] - hi[None], lo[None] - hi[:, None]))
        near = np.sqrt((gap ** 2).sum(axis=-1)) < max_distance
    near &= present[:, None] & present[None, :]
    best = np.full((m, m), np.inf)
    # One KD-tree per segment, queried once with the representatives of all
    # the segments after it whose boxes are near: m queries, not m^2 / 2.
    for i in range(m):
        partners = np.flatnonzero(near[i, i + 1:]) + i + 1
        if len(partners) == 0:
            continue
        tree = cKDTree(reps[bounds[i]:bounds[i + 1]])
        sel = np.concatenate([np.arange(bounds[j], bounds[j + 1]) for j in partners])
        d, _ = tree.query(reps[sel], k=1, distance_upper_bound=max_distance)
        np.minimum.at(best[i], rep_seg[sel], d)
    ii, jj = np.nonzero(np.triu(best < max_distance, k=1))
    return np.stack([ii, jj], axis=1).astype(np.int64), best[ii, jj]


def edge_features(features: SegmentFeatures, points, labels, viewpoint=(0.0, 0.0, 0.0),
                  max_distance=NEIGHBOUR_DISTANCE_M, max_points=200) -> EdgeFeatures:
    """Pairwise features of neighbouring segments (thesis Eq. 2.1, ``phi_oo``).

    Parameters
    ----------
    features : SegmentFeatures
        Node features of the same segmentation (:func:`~.features.node_features`).
    points : (h, w, 3) or (n, 3) float, metres
        The cloud the features came from (z up).
    labels : (h, w) or (n,) int
        Its segment ids.
    viewpoint : (3,) float, metres
        Sensor position (innerness is measured from its vertical axis).
    max_distance : float, metres
        Neighbourhood of the closest points.
    max_points : int
        Points per segment for the closest-point search.

    Returns
    -------
    EdgeFeatures
    """
    if not isinstance(features, SegmentFeatures):
        raise TypeError(f'features: expected SegmentFeatures, got {type(features).__name__}')
    points = np.asarray(points)
    labels = np.asarray(labels)
    if points.shape[-1:] != (3,) or labels.shape != points.shape[:-1]:
        raise ValueError(f'points, labels: expected (..., 3) metres and one label per point, '
                         f'got {points.shape} and {labels.shape}')
    if not max_distance > 0.0:
        raise ValueError(f'max_distance: expected > 0 metres, got {max_distance!r}')
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) \
            or max_points < 1:
        raise ValueError(f'max_points: expected an int >= 1, got {max_points!r}')
    viewpoint = np.asarray(viewpoint, dtype=np.float64)
    if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
        raise ValueError(f'viewpoint: expected (3,) finite float metres, got {viewpoint!r}')
    pairs, dist = closest_distances(points.reshape(-1, 3), labels.ravel(), features.segment_ids,
                                    max_distance=max_distance, max_points=max_points)
    # Both orders, as the original writes them.
    a = np.concatenate([pairs[:, 0], pairs[:, 1]])
    b = np.concatenate([pairs[:, 1], pairs[:, 0]])
    dist = np.concatenate([dist, dist])
    order = np.lexsort((b, a))
    a, b, dist = a[order], b[order], dist[order]
    c, n = features.centroids, features.normals
    hsv = np.stack([features.column('HAvg'), features.column('SAvg'), features.column('VAvg')], 1)
    dc = c[a] - c[b]
    dot = np.einsum('ij,ij->i', n[a], n[b])
    rho = np.hypot(c[:, 0] - viewpoint[0], c[:, 1] - viewpoint[1])
    along = np.einsum('ij,ij->i', dc, n[a])
    with np.errstate(divide='ignore'):
        coplanar = np.where(np.abs(dot) > 0.9, np.minimum(1.0 / np.abs(along), 1000.0), -1.0)
    convex = (((np.einsum('ij,ij->i', n[a], dc) <= 0.0) & (np.einsum('ij,ij->i', n[b], -dc) <= 0.0))
              | (np.abs(dot) > 0.95)).astype(np.float64)
    angle = np.arccos(np.clip(n[:, 2], -1.0, 1.0))
    values = np.stack([np.hypot(dc[:, 0], dc[:, 1]), dc[:, 2], dist, angle[a] - angle[b],
                       np.abs(dot), rho[a] - rho[b], np.abs(hsv[a, 0] - hsv[b, 0]),
                       hsv[a, 1] - hsv[b, 1], hsv[a, 2] - hsv[b, 2], coplanar, convex], axis=1)
    ids = features.segment_ids
    return EdgeFeatures(np.stack([ids[a], ids[b]], axis=1).reshape(-1, 2), EDGE_FEATURE_NAMES,
                        values.reshape(-1, len(EDGE_FEATURE_NAMES)))
