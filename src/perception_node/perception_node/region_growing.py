"""Smoothness-based region growing: the over-segmentation of thesis Sec. 2.1.

The thesis segments each RGB-D cloud "based on smoothness and continuity of
surfaces" (Sec. 2.1, its ref. [73], which uses the region growing of
Rabbani, van den Heuvel and Vosselman, "Segmentation of point clouds using
smoothness constraint", ISPRS 2006). In that algorithm a region starts at
the unassigned point of lowest curvature; a neighbour joins the region when
its normal is within an angle threshold of the current point's normal, and
joins the seed queue (so that growth continues through it) only when its
own curvature is below a curvature threshold.

Because the angle test is between two neighbours and is symmetric, the
regions that sequential growth builds over the low-curvature ("seedable")
points are exactly the connected components of the graph whose edges join
neighbouring seedable points that pass the angle and continuity tests. This
module computes them that way, in vectorised form with
``scipy.sparse.csgraph``, and then attaches every high-curvature point to
the region of its most parallel smooth seedable neighbour (sequential
growth attaches it to whichever region reaches it first; we pick the best
one, so that the result does not depend on visiting order). High-curvature
points that no region reaches, and regions outside the size limits, are left
unlabelled (-1), as PCL's ``RegionGrowing`` discards them.

Euclidean continuity: neighbours are image neighbours (organised clouds) or
KD-tree neighbours within a radius (unorganised clouds), and an edge also
needs the two points closer than ``distance_threshold_m +
distance_threshold_quadratic * r**2`` (r, range from the sensor), the
second term following the growth of the Kinect's depth step with range.

Additions to the plain algorithm, each a parameter (see
:class:`RegionGrowing`): organised clouds are grown on every ``stride``-th
row and column and each pixel takes its node's region if continuous with it;
normals come from depth-adaptive, edge-aware integral-image windows
(:mod:`.normals`); an optional relaxed second pass over what the first left
unlabelled picks up small curved objects; regions may absorb a few rings of
their unlabelled border; what remains may be grouped by continuity alone.
The graph-level steps live in :mod:`.region_graph`.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .normals import finite_rows, organised_normals, unorganised_normals
from .region_graph import (UNLABELLED, _grid_continuous_pairs, _norm3, continuous_pairs,
                           grow_regions, relabel_by_size)

__all__ = ['UNLABELLED', 'RegionGrowing', 'grow_regions', 'relabel_by_size']



class RegionGrowing:
    """Smoothness-constraint region growing of organised or unorganised clouds.

    Thesis Sec. 2.1: segments are built "based on smoothness and continuity
    of surfaces" (ref. [73], after Rabbani et al. 2006); see the module
    docstring for the algorithm and its vectorised form.

    Parameters
    ----------
    angle_threshold_deg : float
        Largest angle between the normals of two neighbours of one region,
        degrees, in (0, 90).
    curvature_threshold : float
        Largest surface variation ``lambda_min / trace`` of a point that
        propagates growth, in (0, 1/3].
    distance_threshold_m : float
        Euclidean continuity: neighbours farther apart than this (plus the
        quadratic term) are not connected, metres.
    distance_threshold_quadratic : float
        Range-dependent part of the continuity threshold, 1/metres (the
        Kinect's depth step grows about as 2.85e-3 r**2).
    min_segment_size, max_segment_size : int
        Regions with fewer or more input points are left unlabelled.
    stride : int
        Organised clouds: grow on every ``stride``-th row and column, then
        give each input point the region of its grid node (if it is
        continuous with it). 1 uses every pixel.
    window : int
        Organised clouds: odd side of the normal-estimation window on the
        strided grid, pixels.
    adaptive_range_m : float or None
        Organised clouds: depth-dependent smoothing; beyond this range the
        window grows in proportion to the range (see
        :func:`~.normals.organised_normals`), metres. None: one window.
    max_window_scale : float
        Organised clouds: the window grows at most this many times.
    relaxed_curvature_threshold : float
        If > 0, a second pass over what the first left unlabelled seeds
        regions at curvature up to this (see :func:`grow_regions`); 0 skips it.
    relaxed_angle_threshold_deg : float
        Normal-angle threshold of that second pass, degrees, in (0, 90).
    absorb_rounds : int
        After growing, regions take this many rings of continuous
        unlabelled neighbours (see :func:`grow_regions`), in grid nodes.
    cluster_remainder : bool
        After growing, group the points that no region reached by
        continuity alone (see :func:`grow_regions`).
    voxel_size_m : float
        Unorganised clouds: grow on the centroids of voxels of this size,
        metres; 0 uses every point.
    radius_m : float
        Unorganised clouds: neighbourhood radius for normals and for
        continuity, metres.
    max_nn : int
        Unorganised clouds: at most this many neighbours per point.

    Attributes
    ----------
    labels_ : (n,) or (h, w) int64
        Segment id per input point, consecutive from 0; -1 for NaN input,
        high-curvature points that no region reached, and dropped regions.
    normals_ : same shape + (3,) float64
        Normal at each input point (its grid node's or voxel's), NaN where
        undefined.
    curvature_ : same shape as ``labels_``, float64
    n_segments_ : int
    """

    def __init__(self, *, angle_threshold_deg=10.0, curvature_threshold=0.05,
                 distance_threshold_m=0.03, distance_threshold_quadratic=0.006,
                 min_segment_size=200, max_segment_size=10_000_000, stride=3, window=5,
                 adaptive_range_m=1.2, max_window_scale=3.0, relaxed_curvature_threshold=0.0,
                 relaxed_angle_threshold_deg=25.0, absorb_rounds=0, cluster_remainder=False,
                 voxel_size_m=0.02, radius_m=0.06, max_nn=16):
        self.angle_threshold_deg = angle_threshold_deg
        self.curvature_threshold = curvature_threshold
        self.distance_threshold_m = distance_threshold_m
        self.distance_threshold_quadratic = distance_threshold_quadratic
        self.min_segment_size = min_segment_size
        self.max_segment_size = max_segment_size
        self.stride = stride
        self.window = window
        self.adaptive_range_m = adaptive_range_m
        self.max_window_scale = max_window_scale
        self.relaxed_curvature_threshold = relaxed_curvature_threshold
        self.relaxed_angle_threshold_deg = relaxed_angle_threshold_deg
        self.absorb_rounds = absorb_rounds
        self.cluster_remainder = cluster_remainder
        self.voxel_size_m = voxel_size_m
        self.radius_m = radius_m
        self.max_nn = max_nn

    def _check_params(self):
        def is_int(v):
            return isinstance(v, (int, np.integer)) and not isinstance(v, bool)

        if not 0.0 < self.angle_threshold_deg < 90.0:
            raise ValueError(f'angle_threshold_deg: expected (0, 90) degrees, '
                             f'got {self.angle_threshold_deg!r}')
        if not 0.0 < self.curvature_threshold <= 1.0 / 3.0:
            raise ValueError(f'curvature_threshold: expected (0, 1/3], '
                             f'got {self.curvature_threshold!r}')
        # the bounds below are finite: an inf continuity threshold was accepted and turned
        # the continuity test off (two parallel surfaces at different depths became one)
        if not 0.0 < self.distance_threshold_m < np.inf:
            raise ValueError(f'distance_threshold_m: expected finite > 0 metres, '
                             f'got {self.distance_threshold_m!r}')
        if not 0.0 <= self.distance_threshold_quadratic < np.inf:
            raise ValueError(f'distance_threshold_quadratic: expected finite >= 0 per metre, '
                             f'got {self.distance_threshold_quadratic!r}')
        if not (is_int(self.min_segment_size) and is_int(self.max_segment_size)
                and 1 <= self.min_segment_size <= self.max_segment_size):
            raise ValueError(f'min_segment_size, max_segment_size: expected ints with '
                             f'1 <= min <= max points, got {self.min_segment_size!r}, '
                             f'{self.max_segment_size!r}')
        if not (is_int(self.stride) and self.stride >= 1):
            raise ValueError(f'stride: expected an int >= 1 pixels, got {self.stride!r}')
        if not (is_int(self.window) and self.window >= 3 and self.window % 2 == 1):
            raise ValueError(f'window: expected an odd int >= 3 pixels, got {self.window!r}')
        if self.adaptive_range_m is not None and not 0.0 < self.adaptive_range_m < np.inf:
            raise ValueError(f'adaptive_range_m: expected None or finite > 0 metres, '
                             f'got {self.adaptive_range_m!r}')
        if not 1.0 <= self.max_window_scale < np.inf:
            raise ValueError(f'max_window_scale: expected finite >= 1, '
                             f'got {self.max_window_scale!r}')
        if not 0.0 <= self.relaxed_curvature_threshold <= 1.0 / 3.0:
            raise ValueError(f'relaxed_curvature_threshold: expected [0, 1/3] (0: off), '
                             f'got {self.relaxed_curvature_threshold!r}')
        if not 0.0 < self.relaxed_angle_threshold_deg < 90.0:
            raise ValueError(f'relaxed_angle_threshold_deg: expected (0, 90) degrees, '
                             f'got {self.relaxed_angle_threshold_deg!r}')
        if not (is_int(self.absorb_rounds) and self.absorb_rounds >= 0):
            raise ValueError(f'absorb_rounds: expected an int >= 0, got {self.absorb_rounds!r}')
        if not 0.0 <= self.voxel_size_m < np.inf:
            raise ValueError(f'voxel_size_m: expected finite >= 0 metres, '
                             f'got {self.voxel_size_m!r}')
        if not 0.0 < self.radius_m < np.inf:
            raise ValueError(f'radius_m: expected finite > 0 metres, got {self.radius_m!r}')
        if not (is_int(self.max_nn) and self.max_nn >= 3):
            raise ValueError(f'max_nn: expected an int >= 3, got {self.max_nn!r}')

    def fit(self, points, viewpoint=(0.0, 0.0, 0.0)):
        """Segment one cloud.

        Parameters
        ----------
        points : (h, w, 3) or (n, 3) float, metres
            Organised (image-shaped) or unorganised cloud; non-finite points
            are ignored.
        viewpoint : (3,) float, metres
            Sensor position in the frame of ``points`` (normals face it; the
            continuity threshold grows with the range from it).

        Returns
        -------
        self
        """
        self._check_params()
        points = np.asarray(points)
        if not np.issubdtype(points.dtype, np.floating):
            raise TypeError(f'points: expected float metres, got dtype {points.dtype}')
        if points.ndim not in (2, 3) or points.shape[-1] != 3:
            raise ValueError(f'points: expected (h, w, 3) or (n, 3) float metres, '
                             f'got shape {points.shape}')
        viewpoint = np.asarray(viewpoint, dtype=np.float64)
        if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
            raise ValueError(f'viewpoint: expected (3,) finite float metres, got {viewpoint!r}')
        if points.ndim == 3:
            self._fit_organised(points, viewpoint)
        else:
            self._fit_unorganised(points, viewpoint)
        return self

    def fit_predict(self, points, viewpoint=(0.0, 0.0, 0.0)):
        """Segment one cloud and return ``labels_``."""
        return self.fit(points, viewpoint).labels_

    def _test_kwargs(self, viewpoint):
        return dict(distance_threshold_m=self.distance_threshold_m,
                    distance_threshold_quadratic=self.distance_threshold_quadratic,
                    viewpoint=viewpoint)

    @property
    def normals_(self):
        """(h, w, 3) or (n, 3) float64: each input point's normal (its grid node's or voxel's)."""
        if getattr(self, '_normals', None) is None and getattr(self, '_node_field', None):
            self._expand_node_field()
        return self._normals

    @property
    def curvature_(self):
        """(h, w) or (n,) float64: each input point's curvature."""
        if getattr(self, '_curvature', None) is None and getattr(self, '_node_field', None):
            self._expand_node_field()
        return self._curvature

    def _expand_node_field(self):
        # Built on first use only: the full-resolution copies cost several
        # milliseconds a frame that the pipeline never needs.
        field, s, (h, w) = self._node_field
        gh, gw = field.curvature.shape
        rows = np.minimum(np.arange(h) // s, gh - 1)
        cols = np.minimum(np.arange(w) // s, gw - 1)
        self._normals = field.normals[rows[:, None], cols[None, :]]
        self._curvature = field.curvature[rows[:, None], cols[None, :]]

    def _finish(self, labels, shape):
        """Apply the size limits (counted in input points) and renumber."""
        out, n = relabel_by_size(labels.ravel(), self.min_segment_size, self.max_segment_size)
        self.labels_ = out.reshape(shape)
        self.n_segments_ = n

    def _grow(self, curvature, i, j, dot, min_region_nodes=0):
        relaxed = self.relaxed_curvature_threshold > 0.0
        with np.errstate(invalid='ignore'):  # NaN compares False
            seedable = curvature <= self.curvature_threshold
            smooth = dot >= np.cos(np.radians(self.angle_threshold_deg))
            if relaxed:
                relaxed_seedable = curvature <= self.relaxed_curvature_threshold
                relaxed_smooth = dot >= np.cos(np.radians(self.relaxed_angle_threshold_deg))
        return grow_regions(seedable, i, j, dot, smooth,
                            relaxed_seedable=relaxed_seedable if relaxed else None,
                            relaxed_smooth=relaxed_smooth if relaxed else None,
                            min_region_nodes=min_region_nodes, absorb_rounds=self.absorb_rounds,
                            cluster_remainder=self.cluster_remainder)

    def _fit_organised(self, points, viewpoint):
        h, w, _ = points.shape
        s = self.stride
        grid = points[::s, ::s].astype(np.float64)
        gh, gw = grid.shape[:2]
        field = organised_normals(grid, window=self.window, viewpoint=viewpoint,
                                  adaptive_range_m=self.adaptive_range_m,
                                  max_window_scale=self.max_window_scale,
                                  edge_threshold_m=self.distance_threshold_m,
                                  edge_threshold_quadratic=self.distance_threshold_quadratic)
        i, j, dot = _grid_continuous_pairs(grid, field.normals, **self._test_kwargs(viewpoint))
        node_labels = self._grow(field.curvature.ravel(), i, j, dot,
                                 min_region_nodes=self.min_segment_size // (s * s))
        # Compact the region ids to 0 .. k-1 on the grid (34 k nodes, not
        # 307 k pixels), numbered by first node; sizes are then counted in
        # pixels below.
        node_labels, _ = relabel_by_size(node_labels, 1, np.iinfo(np.int64).max)
        node_labels = node_labels.reshape(gh, gw)
        labels = np.full((h, w), UNLABELLED, dtype=np.int64)
        # Each pixel inherits its grid node's region if it lies on the same
        # surface: within the continuity threshold, grown with the stride.
        # Done per offset inside the stride block, by slicing, not gathering.
        r_node = _norm3(*(grid[..., a] - viewpoint[a] for a in range(3)))
        limit = s * (self.distance_threshold_m + self.distance_threshold_quadratic * r_node ** 2)
        # Squared distances in float32 (a Kinect's own precision) halve the
        # cost of this full-resolution step.
        limit2 = (limit * limit).astype(np.float32)
        grid32 = [np.ascontiguousarray(grid[..., a], dtype=np.float32) for a in range(3)]
        pts32 = points.astype(np.float32, copy=False)
        for dr in range(s):
            for dc in range(s):
                sub = pts32[dr::s, dc::s]
                sh, sw = sub.shape[:2]
                dx = sub[..., 0] - grid32[0][:sh, :sw]
                dy = sub[..., 1] - grid32[1][:sh, :sw]
                dz = sub[..., 2] - grid32[2][:sh, :sw]
                with np.errstate(invalid='ignore'):
                    near = dx * dx + dy * dy + dz * dz <= limit2[:sh, :sw]  # NaN: False
                labels[dr::s, dc::s] = np.where(near, node_labels[:sh, :sw], UNLABELLED)
        self._node_field = (field, s, (h, w))
        self._normals = self._curvature = None
        # Size limits in pixels; ids are already in first-node order.
        ok = labels >= 0
        sizes = np.bincount(labels[ok], minlength=int(node_labels.max(initial=-1)) + 1)
        keep = (sizes >= self.min_segment_size) & (sizes <= self.max_segment_size)
        new_id = np.full(len(sizes) + 1, UNLABELLED, dtype=np.int64)
        new_id[:-1][keep] = np.arange(int(keep.sum()))
        self.labels_ = new_id[labels]          # labels == -1 picks the last entry, -1
        self.n_segments_ = int(keep.sum())

    def _fit_unorganised(self, points, viewpoint):
        # Voxel centroids by a linear voxel key and np.unique, not Open3D's
        # voxel_down_sample: the point -> voxel map is needed to hand the
        # regions back, and Open3D's trace variant returns it as Python lists.
        # Normals come from Open3D's KD-tree covariances; the neighbour graph
        # from one vectorised SciPy KD-tree query.
        n = len(points)
        flat = points.astype(np.float64, copy=False)
        valid = finite_rows(flat)
        vidx = np.flatnonzero(valid)
        labels = np.full(n, UNLABELLED, dtype=np.int64)
        self._node_field = None
        self._normals = np.full((n, 3), np.nan)
        self._curvature = np.full(n, np.nan)
        if len(vidx) < 3:
            self._finish(labels, (n,))
            return
        pv = flat[vidx]
        if self.voxel_size_m > 0.0:
            key = np.floor((pv - pv.min(axis=0)) / self.voxel_size_m).astype(np.int64)
            dims = key.max(axis=0) + 1
            lin = (key[:, 0] * dims[1] + key[:, 1]) * dims[2] + key[:, 2]
            _, voxel_of, voxel_count = np.unique(lin, return_inverse=True, return_counts=True)
            nodes = np.stack([np.bincount(voxel_of, weights=pv[:, a]) / voxel_count
                              for a in range(3)], axis=1)
        else:
            voxel_of = np.arange(len(pv))
            nodes = pv
        field = unorganised_normals(nodes, radius=self.radius_m, max_nn=self.max_nn,
                                    viewpoint=viewpoint)
        k = min(self.max_nn, len(nodes))
        dist, nbr = cKDTree(nodes).query(nodes, k=k, distance_upper_bound=self.radius_m)
        dist, nbr = dist.reshape(len(nodes), k), nbr.reshape(len(nodes), k)
        src = np.broadcast_to(np.arange(len(nodes))[:, None], nbr.shape)
        ok = np.isfinite(dist) & (nbr > src)  # each pair once; misses have nbr == len(nodes)
        ok &= nbr < len(nodes)
        i, j, dot = continuous_pairs(nodes, field.normals, src[ok], nbr[ok],
                                     **self._test_kwargs(viewpoint))
        node_labels = self._grow(field.curvature, i, j, dot)
        labels[vidx] = node_labels[voxel_of]
        self._normals[vidx] = field.normals[voxel_of]
        self._curvature[vidx] = field.curvature[voxel_of]
        self._finish(labels, (n,))
