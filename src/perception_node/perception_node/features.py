"""The 52 Cornell node features of a segment, plus its centroid and orientation.

The node features ``phi_o(x_i)`` of thesis Eq. 2.1 are, in the thesis's
experiments, those of the Cornell RGB-D scenes (Koppula, Anand, Joachims and
Saxena, NIPS 2011; the data set in ``../shared/data/cornell_rgbd_scenes``).
This module computes the same 52 columns, in the same order and units, for
the segments of a cloud. Definitions (from the data set's column header and
the feature code published with it):

* ``H_hist0-5``, ``S_hist0-1``, ``V_hist0-1``: fraction of the segment's
  points in 6 equal hue bins over [0, 360] degrees and 2 equal bins of
  saturation and of value over [0, 1] (a value on the top edge goes to the
  last bin);
* ``HAvg``, ``SAvg``, ``VAvg``: arithmetic means of hue (degrees, not a
  circular mean), saturation and value;
* ``horizontalExtent``: ``sqrt(dx**2 + dy**2)`` of the axis-aligned
  bounding box, ``zExtent``: its height (metres; z is up);
* ``centroid_z``: height of the centroid above the floor (z = 0), metres;
* ``normal_z``: z of the unit eigenvector of the smallest eigenvalue of the
  points' covariance (divided by N), turned to face the sensor;
* ``linearness = l0 - l1``, ``planarness = l1 - l2``, ``scatter = l0``, with
  ``l0 >= l1 >= l2`` the covariance eigenvalues (square metres);
* ``HOG0-30``: the Felzenszwalb HOG of the image cell that holds most of the
  segment's pixels (see :mod:`.hog`);
* ``distance_from_wall``: the cloud's points are binned by azimuth (whole
  degrees) around the sensor's vertical axis; a point's distance is the
  largest horizontal range in its bin minus its own; the feature is the
  segment's mean (metres). The original assumes a sensor at the room's
  centre; with one frame, the farthest return in a direction stands for the
  wall.

Frame: the points must be in a z-up frame with the floor at z = 0, as in the
data set (the sim_bridge world frame is one).

Deviation from the original, on purpose: it divides the centroid by
``N - 1`` in one helper and skips each segment's first point in the wall
distance (off-by-one slips); we use all points and ``N``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .colour import rgb_to_hsv
from .eigen3 import principal_axes
from .hog import N_HOG, segment_hog
from .normals import finite_rows

#: The 52 columns of ``office_data_nodefeats.txt`` after scene, segment, label.
NODE_FEATURE_NAMES = (
    tuple(f'H_hist{i}' for i in range(6)) + ('S_hist0', 'S_hist1', 'V_hist0', 'V_hist1')
    + ('HAvg', 'SAvg', 'VAvg', 'horizontalExtent', 'zExtent', 'centroid_z', 'normal_z',
       'linearness', 'planarness', 'scatter')
    + tuple(f'HOG{i}' for i in range(N_HOG)) + ('distance_from_wall',))

_N_H, _N_S, _N_V = 6, 2, 2


class NamedColumns:
    """Mixin of feature tables that hold ``names`` and a ``values`` array, one column per name."""

    def column(self, name: str) -> np.ndarray:
        """Values of the feature called ``name``, one per row."""
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f'no feature named {name!r}; names are {self.names}') from None


@dataclass(frozen=True)
class SegmentFeatures(NamedColumns):
    """Features of the segments of one cloud; row k describes segment ``segment_ids[k]``.

    Attributes
    ----------
    segment_ids : (m,) int64
        Segment labels, ascending.
    names : tuple of str
        Column names of ``values`` (:data:`NODE_FEATURE_NAMES`).
    values : (m, 52) float64
        The Cornell node features; HOG columns are NaN where no image was
        given or the segment has no pixel in the HOG grid.
    point_counts : (m,) int64
    centroids : (m, 3) float64, metres
    normals : (m, 3) float64
        Unit normal of the best-fit plane, facing the sensor.
    eigenvalues : (m, 3) float64, square metres
        Covariance eigenvalues, descending.
    axes : (m, 3, 3) float64
        Orientation: a rotation whose columns are the principal axes
        (largest spread first; the third is the plane normal up to sign).
    """

    segment_ids: np.ndarray
    names: tuple
    values: np.ndarray
    point_counts: np.ndarray
    centroids: np.ndarray
    normals: np.ndarray
    eigenvalues: np.ndarray
    axes: np.ndarray


    def __len__(self) -> int:
        return len(self.segment_ids)


def _flatten(points, labels, rgb):
    points = np.asarray(points)
    labels = np.asarray(labels)
    if points.ndim not in (2, 3) or points.shape[-1] != 3:
        raise ValueError(f'points: expected (h, w, 3) or (n, 3) float metres, got {points.shape}')
    if not np.issubdtype(points.dtype, np.floating):
        raise TypeError(f'points: expected float metres, got dtype {points.dtype}')
    if labels.shape != points.shape[:-1]:
        raise ValueError(f'labels: expected shape {points.shape[:-1]} (one per point), '
                         f'got {labels.shape}')
    if not np.issubdtype(labels.dtype, np.integer):
        raise TypeError(f'labels: expected integer segment ids, got dtype {labels.dtype}')
    if rgb is not None:
        rgb = np.asarray(rgb)
        if rgb.shape != points.shape:
            raise ValueError(f'rgb: expected shape {points.shape} (one colour per point), '
                             f'got {rgb.shape}')
        if rgb.dtype != np.uint8:
            raise TypeError(f'rgb: expected uint8 colours, got dtype {rgb.dtype}')
    return points, labels, rgb


def node_features(points, labels, rgb, viewpoint=(0.0, 0.0, 0.0), stride=1) -> SegmentFeatures:
    """Cornell node features (thesis Eq. 2.1, ``phi_o``) of every segment.

    Parameters
    ----------
    points : (h, w, 3) or (n, 3) float, metres
        Organised or unorganised cloud in a z-up frame with the floor at
        z = 0. Non-finite points are ignored. An organised cloud's image
        gives the HOG columns; an unorganised one has NaN there.
    labels : (h, w) or (n,) int
        Segment id per point, -1 for none.
    rgb : (h, w, 3) or (n, 3) uint8, or None
        Colour per point. Without colour the 13 colour columns and the HOG
        columns are NaN.
    viewpoint : (3,) float, metres
        Sensor position: normals face it, and the wall distance is measured
        around its vertical axis.
    stride : int
        Organised clouds: estimate the per-point statistics (everything but
        the HOG itself, which always uses the full image) from every
        ``stride``-th row and column, a uniform subsample of each segment.
        1 uses every point, as the original does.

    Returns
    -------
    SegmentFeatures
        One row per segment id present (with at least one finite point).
    """
    points, labels, rgb = _flatten(points, labels, rgb)
    has_colour = rgb is not None
    if not has_colour:
        rgb = np.zeros(points.shape, dtype=np.uint8)  # placeholder; its columns become NaN
    viewpoint = np.asarray(viewpoint, dtype=np.float64)
    if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
        raise ValueError(f'viewpoint: expected (3,) finite float metres, got {viewpoint!r}')
    if isinstance(stride, bool) or not isinstance(stride, (int, np.integer)) or stride < 1:
        raise ValueError(f'stride: expected an int >= 1 pixels, got {stride!r}')
    organised = points.ndim == 3
    image = rgb if organised and has_colour else None
    if organised and stride > 1:
        points, labels, rgb = points[::stride, ::stride], labels[::stride, ::stride], \
            rgb[::stride, ::stride]
    image_labels = labels if organised else None
    p = points.reshape(-1, 3)
    lab = labels.ravel()
    col = rgb.reshape(-1, 3)
    finite = finite_rows(p)
    use = finite & (lab >= 0)
    ids, seg = _compact(lab[use])
    m = len(ids)
    # Sort the points by segment once; every per-segment sum, minimum and
    # maximum is then one reduceat over contiguous runs.
    order = np.argsort(seg, kind='stable')
    seg_sorted = seg[order]
    starts = np.searchsorted(seg_sorted, np.arange(m)) if m else np.zeros(0, np.intp)
    counts = np.bincount(seg, minlength=m).astype(np.float64)
    pts = p[use][order].astype(np.float64)
    hsv = rgb_to_hsv(col[use][order])
    wall = distance_from_wall(p[finite], viewpoint)
    wall_of_point = np.zeros(len(p))
    wall_of_point[finite] = wall
    wall_seg = wall_of_point[use][order]

    def seg_sum(columns):
        if m == 0:
            return np.zeros((0, columns.shape[1]))
        return np.add.reduceat(columns, starts, axis=0)

    # Colour: histograms and means (columns 0-12).
    h_bin = np.minimum((hsv[:, 0] / (360.0 / _N_H)).astype(np.intp), _N_H - 1)
    s_bin = np.minimum((hsv[:, 1] * _N_S).astype(np.intp), _N_S - 1)
    v_bin = np.minimum((hsv[:, 2] * _N_V).astype(np.intp), _N_V - 1)
    h_hist = np.bincount(seg_sorted * _N_H + h_bin, minlength=m * _N_H).reshape(m, _N_H)
    s_hist = np.bincount(seg_sorted * _N_S + s_bin, minlength=m * _N_S).reshape(m, _N_S)
    v_hist = np.bincount(seg_sorted * _N_V + v_bin, minlength=m * _N_V).reshape(m, _N_V)
    h_hist, s_hist, v_hist = (a / counts[:, None] for a in (h_hist, s_hist, v_hist))
    means = seg_sum(np.concatenate([pts, hsv, wall_seg[:, None]], axis=1)) / counts[:, None]
    centroid, hsv_mean, wall_mean = means[:, :3], means[:, 3:6], means[:, 6]

    # Shape: bounding box, covariance spectrum, normal (columns 13-19).
    if m:
        lo = np.minimum.reduceat(pts, starts, axis=0)
        hi = np.maximum.reduceat(pts, starts, axis=0)
    else:
        lo = hi = np.zeros((0, 3))
    d = pts - centroid[seg_sorted]
    second = seg_sum(np.stack([d[:, 0] * d[:, 0], d[:, 0] * d[:, 1], d[:, 0] * d[:, 2],
                               d[:, 1] * d[:, 1], d[:, 1] * d[:, 2], d[:, 2] * d[:, 2]],
                              axis=1)) / counts[:, None]
    cov = np.empty((m, 3, 3))
    for k, (a, b) in enumerate(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
        cov[:, a, b] = cov[:, b, a] = second[:, k]
    eigenvalues, axes = principal_axes(cov)
    normal = axes[:, :, 2].copy()
    facing = np.einsum('ij,ij->i', normal, viewpoint - centroid)
    normal[facing < 0.0] *= -1.0
    extent = hi - lo
    shape = np.stack([np.hypot(extent[:, 0], extent[:, 1]), extent[:, 2], centroid[:, 2],
                      normal[:, 2], eigenvalues[:, 0] - eigenvalues[:, 1],
                      eigenvalues[:, 1] - eigenvalues[:, 2], eigenvalues[:, 0]], axis=1)

    # Appearance: HOG of the cell holding most of the segment (columns 20-50).
    if image is not None:
        compact = np.full(image_labels.shape, -1, dtype=np.int64)
        compact.ravel()[use] = seg
        hog = segment_hog(image, compact, m, stride=stride if organised else 1)
    else:
        hog = np.full((m, N_HOG), np.nan)

    values = np.concatenate([h_hist, s_hist, v_hist, hsv_mean, shape, hog, wall_mean[:, None]],
                            axis=1)
    if not has_colour:
        values[:, :13] = np.nan
    return SegmentFeatures(ids.astype(np.int64), NODE_FEATURE_NAMES, values,
                           counts.astype(np.int64), centroid, normal, eigenvalues, axes)


def _compact(labels):
    """Distinct ids (ascending) and each label's position among them."""
    if len(labels) and labels.max() < 4 * len(labels) + 1024:
        present = np.bincount(labels) > 0
        ids = np.flatnonzero(present)
        lookup = np.cumsum(present) - 1
        return ids, lookup[labels]
    return np.unique(labels, return_inverse=True)


def distance_from_wall(points, viewpoint) -> np.ndarray:
    """Horizontal distance of each point from the farthest return in its direction.

    Parameters
    ----------
    points : (n, 3) float64, metres
        Finite points of the whole cloud.
    viewpoint : (3,) float64, metres
        Sensor position; azimuths and ranges are taken around its vertical
        axis, in whole-degree bins.

    Returns
    -------
    (n,) float64, metres, >= 0
    """
    dx = points[:, 0] - viewpoint[0]
    dy = points[:, 1] - viewpoint[1]
    r = np.hypot(dx, dy)
    azimuth = np.floor(np.degrees(np.arctan2(dy, dx)) % 360.0).astype(np.intp) % 360
    farthest = np.zeros(360)
    np.maximum.at(farthest, azimuth, r)
    return farthest[azimuth] - r
