"""One frame in, segments with their features out: segmentation (Sec. 2.1) + Eq. 2.1 features.

The node, the benchmark and the evaluation all call :func:`segment_scene`
with a frozen :class:`PerceptionParams`, so that they measure the same thing.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Optional

import numpy as np

from .edge_features import EdgeFeatures, edge_features
from .features import SegmentFeatures, node_features
from .region_growing import RegionGrowing
from .segment_geometry import SegmentGeometry


@dataclass(frozen=True)
class PerceptionParams:
    """Hyperparameters of :func:`segment_scene`.

    The first group is that of :class:`~.region_growing.RegionGrowing`
    (``adaptive_range_m = 0`` turns the depth-dependent smoothing off). Its
    defaults here, unlike the estimator's plain Rabbani defaults, add the
    relaxed second pass and one ring of border absorption: they were chosen
    on the development rooms of :mod:`.evaluation.segmentation` (layout
    seeds 100-101) and the tabletop world, never on the test rooms. Then:

    feature_stride : int
        Organised clouds: per-point feature statistics from every
        ``feature_stride``-th row and column (see
        :func:`~.features.node_features`); edge features likewise.
    edge_features : bool
        Compute the pairwise features of Eq. 2.1.
    edge_max_points : int
        Points per segment in the closest-point search of the edges.
    """

    angle_threshold_deg: float = 10.0
    curvature_threshold: float = 0.05
    distance_threshold_m: float = 0.03
    distance_threshold_quadratic: float = 0.006
    min_segment_size: int = 200
    max_segment_size: int = 10_000_000
    stride: int = 3
    window: int = 5
    adaptive_range_m: float = 1.2
    max_window_scale: float = 3.0
    relaxed_curvature_threshold: float = 0.1
    relaxed_angle_threshold_deg: float = 15.0
    absorb_rounds: int = 1
    cluster_remainder: bool = False
    voxel_size_m: float = 0.02
    radius_m: float = 0.06
    max_nn: int = 16
    feature_stride: int = 2
    edge_features: bool = True
    edge_max_points: int = 100

    def __post_init__(self):
        # here 0 turns it off (None below); the estimator's own message spoke of None
        if not 0 <= self.adaptive_range_m < np.inf:
            raise ValueError(f'adaptive_range_m: expected finite >= 0 metres (0: off), got '
                             f'{self.adaptive_range_m!r}')
        # Let the estimator check its own hyperparameters, once, here.
        self.region_growing()._check_params()
        for name in ('feature_stride', 'edge_max_points'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f'{name}: expected an int >= 1, got {value!r}')

    def region_growing(self) -> RegionGrowing:
        """A :class:`RegionGrowing` with these hyperparameters."""
        kwargs = {f.name: getattr(self, f.name) for f in fields(self)
                  if f.name not in ('feature_stride', 'edge_features', 'edge_max_points')}
        if not kwargs['adaptive_range_m']:
            kwargs['adaptive_range_m'] = None
        return RegionGrowing(**kwargs)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class SceneSegmentation:
    """The segments of one frame.

    Attributes
    ----------
    labels : (h, w) or (n,) int64
        Segment id per input point, -1 for none.
    nodes : SegmentFeatures
        The 52 Cornell features, centroids and orientations; row k is
        segment ``nodes.segment_ids[k]`` (= k: ids are consecutive).
    edges : EdgeFeatures or None
        Pairwise features, if asked for.
    """

    labels: np.ndarray
    nodes: SegmentFeatures
    edges: Optional[EdgeFeatures]

    @property
    def n_segments(self) -> int:
        return len(self.nodes)


def segment_scene(points, rgb, viewpoint, params: PerceptionParams = PerceptionParams()
                  ) -> SceneSegmentation:
    """Segment one cloud and compute its node (and edge) features.

    Parameters
    ----------
    points : (h, w, 3) or (n, 3) float, metres
        Organised or unorganised cloud in a z-up frame with the floor at
        z = 0 (the features are defined in such a frame). NaN points are
        ignored.
    rgb : same shape, uint8
        Colours.
    viewpoint : (3,) float, metres
        Sensor position in the same frame.
    params : PerceptionParams

    Returns
    -------
    SceneSegmentation
    """
    if not isinstance(params, PerceptionParams):
        raise TypeError(f'params: expected PerceptionParams, got {type(params).__name__}')
    points = np.asarray(points)
    labels = params.region_growing().fit_predict(points, viewpoint)
    nodes = node_features(points, labels, rgb, viewpoint, stride=params.feature_stride)
    edges = None
    if params.edge_features:
        s = params.feature_stride
        if points.ndim == 3:
            sub_p, sub_l = points[::s, ::s], labels[::s, ::s]
        else:
            sub_p, sub_l = points, labels
        edges = edge_features(nodes, sub_p, sub_l, viewpoint, max_points=params.edge_max_points)
    return SceneSegmentation(labels, nodes, edges)


def segment_indices(labels) -> list:
    """Flattened point indices of each segment 0 .. max(labels).

    Parameters
    ----------
    labels : (h, w) or (n,) int
        Segment ids, -1 for none.

    Returns
    -------
    list of (m_k,) int64 arrays, ascending indices
    """
    flat = np.asarray(labels).ravel()
    n = int(flat.max(initial=-1)) + 1
    idx = np.flatnonzero(flat >= 0)
    seg = flat[idx]
    order = np.argsort(seg, kind='stable')
    bounds = np.searchsorted(seg[order], np.arange(n + 1))
    return [idx[order[bounds[k]:bounds[k + 1]]] for k in range(n)]


def segment_geometries(points, scene: SceneSegmentation, stride=1) -> list:
    """One :class:`SegmentGeometry` per segment, from the features already computed.

    The oriented bounding box is taken along the principal axes of
    ``scene.nodes.axes``; the normal is the one that faces the sensor.

    Parameters
    ----------
    points : (h, w, 3) or (n, 3) float, metres
        The cloud that was segmented.
    scene : SceneSegmentation
    stride : int
        Organised clouds: bounding boxes from every ``stride``-th row and
        column (they may then be up to one stride's spacing too small); the
        point indices are always complete.

    Returns
    -------
    list of SegmentGeometry
    """
    points = np.asarray(points)
    labels = scene.labels
    nodes = scene.nodes
    m = len(nodes)
    sub_p, sub_l = (points[::stride, ::stride], labels[::stride, ::stride]) \
        if points.ndim == 3 else (points, labels)
    flat = sub_p.reshape(-1, 3)
    lab = sub_l.ravel()
    use = (lab >= 0) & np.isfinite(flat).all(axis=1)
    seg = lab[use]
    local = np.einsum('ni,nij->nj', flat[use].astype(np.float64) - nodes.centroids[seg],
                      nodes.axes[seg])
    lo = np.full((m, 3), np.inf)
    hi = np.full((m, 3), -np.inf)
    for a in range(3):
        np.minimum.at(lo[:, a], seg, local[:, a])
        np.maximum.at(hi[:, a], seg, local[:, a])
    out = []
    for k, idx in enumerate(segment_indices(labels)):
        axes, centroid = nodes.axes[k], nodes.centroids[k]
        l, h = (lo[k], hi[k]) if np.isfinite(lo[k]).all() else (np.zeros(3), np.zeros(3))
        out.append(SegmentGeometry(idx, centroid.copy(), nodes.normals[k].copy(),
                                   centroid + axes @ ((l + h) / 2.0), axes.copy(), h - l))
    return out
