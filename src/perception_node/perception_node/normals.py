"""Surface normals and curvature, the local smoothness measures of region growing.

Region growing after Rabbani et al. (2006), the segmentation the thesis uses
(Sec. 2.1, its ref. [73]), needs at every point a normal ``n`` and a
"residual" or surface variation ``sigma = lambda_2 / (lambda_0 + lambda_1 +
lambda_2)`` of the covariance of its neighbourhood (Pauly et al. 2002): 0 on
a plane, up to 1/3 for isotropic scatter.

Two neighbourhoods are provided:

* organised clouds (an (h, w) image of points, as a Kinect gives): square
  windows in the image, summed with integral images so that the cost is
  independent of the window size and every pixel can have its own window
  (the covariance variant of Holzer et al. 2012, PCL's
  ``IntegralImageNormalEstimation``, with its depth-dependent smoothing and
  its windows that stop at depth discontinuities);
* unorganised clouds: k nearest neighbours within a radius, through
  Open3D's KD-tree covariance estimation.

Non-finite points are ignored: they contribute to no neighbourhood and get
NaN normals and curvature.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import open3d as o3d
from scipy import ndimage

from .eigen3 import eigenvalue_components, eigenvector_components


class NormalField(NamedTuple):
    """Normals and curvature of a cloud.

    Attributes
    ----------
    normals : (..., 3) float64
        Unit normals oriented towards the viewpoint; NaN where undefined.
    curvature : (...) float64
        Surface variation ``lambda_min / trace`` in [0, 1/3], NaN where
        undefined.
    """

    normals: np.ndarray
    curvature: np.ndarray


def _check_viewpoint(viewpoint) -> np.ndarray:
    viewpoint = np.asarray(viewpoint, dtype=np.float64)
    if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
        raise ValueError(f'viewpoint: expected (3,) finite float metres, got {viewpoint!r}')
    return viewpoint


def finite_rows(points) -> np.ndarray:
    """(...) bool: rows of a (..., 3) array whose three coordinates are finite.

    Faster than ``np.all(np.isfinite(points), axis=-1)``: any NaN or inf
    makes the sum non-finite.
    """
    with np.errstate(invalid='ignore', over='ignore'):
        return np.isfinite(points[..., 0] + points[..., 1] + points[..., 2])


def normals_from_moments(count, mean, second, points, viewpoint) -> NormalField:
    """Normals and curvature from neighbourhood moments.

    Parameters
    ----------
    count : (...) float
        Number of points in each neighbourhood; fewer than 3 gives NaN.
    mean : (..., 3) float, metres
        Neighbourhood centroid (unused by the eigen-analysis; kept so that
        callers pass complete moments).
    second : sequence of 6 (...) float arrays, square metres
        Central second moments ``(xx, xy, xz, yy, yz, zz)`` divided by count.
    points : (..., 3) float, metres
        The points themselves, to orient the normals.
    viewpoint : (3,) float, metres
        Normals are flipped to face this point (the sensor).

    Returns
    -------
    NormalField
    """
    shape = np.shape(second[0])
    trace_all = second[0] + second[3] + second[5]
    with np.errstate(invalid='ignore'):
        good = (np.asarray(count) >= 3) & (trace_all > 0.0) & finite_rows(points)
    normals = np.full(shape + (3,), np.nan)
    curvature = np.full(shape, np.nan)
    if not np.any(good):
        return NormalField(normals, curvature)
    # Only the defined neighbourhoods: NaN entries would all take the slow
    # degenerate branch of the eigenvector solver.
    a00, a01, a02, a11, a12, a22 = (np.asarray(c)[good] for c in second)
    # Smith's closed form needs only the six entries; build no (n, 3, 3) stack.
    lam_min = eigenvalue_components(a00, a01, a02, a11, a12, a22)[2]
    trace = a00 + a11 + a22
    curv = np.maximum(lam_min, 0.0) / trace
    nx, ny, nz = eigenvector_components(a00, a01, a02, a11, a12, a22, lam_min)
    p = points[good]
    facing = nx * (viewpoint[0] - p[:, 0]) + ny * (viewpoint[1] - p[:, 1]) \
        + nz * (viewpoint[2] - p[:, 2])
    flip = np.where(facing < 0.0, -1.0, 1.0)
    normals[good] = np.stack([nx * flip, ny * flip, nz * flip], axis=-1)
    curvature[good] = curv
    bad = ~np.isfinite(curvature)
    normals[bad] = np.nan
    return NormalField(normals, curvature)


def depth_discontinuities(points, viewpoint, threshold_m, threshold_quadratic):
    """Pixels of an organised cloud next to a jump in depth.

    Parameters
    ----------
    points : (h, w, 3) float64, metres
    viewpoint : (3,) float64, metres
    threshold_m, threshold_quadratic : float
        A 4-neighbour pair farther apart than ``threshold_m +
        threshold_quadratic * r**2`` (r the range) is a discontinuity.

    Returns
    -------
    (h, w) bool
        True at both pixels of every discontinuous valid pair.
    """
    rng = np.sqrt(sum((points[..., i] - viewpoint[i]) ** 2 for i in range(3)))
    edge = np.zeros(points.shape[:2], dtype=bool)
    for a_sl, b_sl in (((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
                       ((slice(None, -1), slice(None)), (slice(1, None), slice(None)))):
        gap = np.sqrt(sum((points[a_sl][..., i] - points[b_sl][..., i]) ** 2 for i in range(3)))
        r = 0.5 * (rng[a_sl] + rng[b_sl])
        with np.errstate(invalid='ignore'):
            jump = gap > threshold_m + threshold_quadratic * r * r  # NaN: no pair, no jump
        edge[a_sl] |= jump
        edge[b_sl] |= jump
    return edge


def _box_sums(channels, half, shape):
    """Sums of each channel over per-pixel windows ``[r-k, r+k] x [c-k, c+k]``.

    Integral images (summed-area tables) make the cost independent of the
    window size and let every pixel have its own ``k`` (Holzer et al. 2012).
    Windows are clipped at the image border.
    """
    h, w = shape
    rows = np.arange(h)[:, None]
    cols = np.arange(w)[None, :]
    r0 = np.clip(rows - half, 0, h)
    r1 = np.clip(rows + half + 1, 0, h)
    c0 = np.clip(cols - half, 0, w)
    c1 = np.clip(cols + half + 1, 0, w)
    stride = w + 1
    i11, i01, i10, i00 = (np.ravel(v) for v in (r1 * stride + c1, r0 * stride + c1,
                                                r1 * stride + c0, r0 * stride + c0))
    area = (r1 - r0) * (c1 - c0)
    out = []
    table = np.zeros((h + 1, w + 1))
    inner = table[1:, 1:]
    for ch in channels:
        inner[...] = ch
        inner.cumsum(axis=0, out=inner)
        table.cumsum(axis=1, out=table)
        flat = table.ravel()
        out.append((np.take(flat, i11) - np.take(flat, i01) - np.take(flat, i10)
                    + np.take(flat, i00)).reshape(h, w))
    return out, area


def organised_normals(points, window=5, viewpoint=(0.0, 0.0, 0.0), min_valid_fraction=0.5,
                      adaptive_range_m=None, max_window_scale=3.0, edge_threshold_m=None,
                      edge_threshold_quadratic=0.0):
    """Normals of an organised cloud from windows of the image.

    Parameters
    ----------
    points : (h, w, 3) float, metres
        Organised cloud; rows and columns are image rows and columns.
        Non-finite points are invalid.
    window : int
        Odd side of the square window, pixels (>= 3).
    viewpoint : (3,) float, metres
        Sensor position in the frame of ``points``; normals face it.
    min_valid_fraction : float
        A window with fewer valid points than this fraction of its pixels
        gives NaN (0 < f <= 1).
    adaptive_range_m : float, optional
        Depth-dependent smoothing (as PCL's integral-image normals offer):
        beyond this range from ``viewpoint`` the window's half-size grows in
        proportion to the range, metres. The Kinect's depth noise grows with
        the square of the range and its pixel footprint with the range, so
        a window of fixed pixel size sees ever more noise relative to its
        extent; growing it with the range keeps that ratio about constant.
        None keeps one window everywhere.
    max_window_scale : float
        Largest growth factor of the half-size (>= 1).
    edge_threshold_m : float, optional
        If set, a window never reaches across a depth discontinuity (a
        4-neighbour jump larger than ``edge_threshold_m +
        edge_threshold_quadratic * r**2``): its half-size is cut to the
        chessboard distance to the nearest discontinuity (at least 1), as in
        PCL's border-aware integral-image normals. Metres.
    edge_threshold_quadratic : float
        Range-dependent part of that threshold, 1/metres.

    Returns
    -------
    NormalField
        ``normals`` (h, w, 3) and ``curvature`` (h, w).
    """
    points = np.asarray(points)
    if points.ndim != 3 or points.shape[2] != 3:
        raise ValueError(f'points: expected (h, w, 3) float metres, got shape {points.shape}')
    if not np.issubdtype(points.dtype, np.floating):
        raise TypeError(f'points: expected float metres, got dtype {points.dtype}')
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 3 \
            or window % 2 == 0:
        raise ValueError(f'window: expected an odd int >= 3 pixels, got {window!r}')
    if not 0.0 < min_valid_fraction <= 1.0:
        raise ValueError(f'min_valid_fraction: expected (0, 1], got {min_valid_fraction!r}')
    if adaptive_range_m is not None and not adaptive_range_m > 0.0:
        raise ValueError(f'adaptive_range_m: expected None or > 0 metres, got {adaptive_range_m!r}')
    if not max_window_scale >= 1.0:
        raise ValueError(f'max_window_scale: expected >= 1, got {max_window_scale!r}')
    if edge_threshold_m is not None and not edge_threshold_m > 0.0:
        raise ValueError(f'edge_threshold_m: expected None or > 0 metres, got {edge_threshold_m!r}')
    if not edge_threshold_quadratic >= 0.0:
        raise ValueError(f'edge_threshold_quadratic: expected >= 0 per metre, '
                         f'got {edge_threshold_quadratic!r}')
    viewpoint = _check_viewpoint(viewpoint)
    points = points.astype(np.float64, copy=False)
    shape = points.shape[:2]
    valid = finite_rows(points)
    half = np.full(shape, window // 2, dtype=np.intp)
    if adaptive_range_m is not None:
        rx, ry, rz = (points[..., i] - viewpoint[i] for i in range(3))
        grow = np.sqrt(rx * rx + ry * ry + rz * rz) / adaptive_range_m
        grow = np.clip(np.nan_to_num(grow, nan=1.0), 1.0, max_window_scale)
        half = np.rint(half * grow).astype(np.intp)
    if edge_threshold_m is not None:
        edge = depth_discontinuities(points, viewpoint, edge_threshold_m, edge_threshold_quadratic)
        if np.any(edge):
            dist = ndimage.distance_transform_cdt(~edge, metric='chessboard')
            half = np.minimum(half, np.maximum(dist, 1))
    # Centre the coordinates so that E[xx] - E[x]^2 loses no precision.
    origin = points[valid].mean(axis=0) if np.any(valid) else np.zeros(3)
    px, py, pz = (np.where(valid, points[..., i] - origin[i], 0.0) for i in range(3))
    sums, area = _box_sums((valid.astype(np.float64), px, py, pz, px * px, px * py, px * pz,
                            py * py, py * pz, pz * pz), half, shape)
    count = sums[0]
    with np.errstate(invalid='ignore', divide='ignore'):
        inv = np.where(count > 0.0, 1.0 / count, 0.0)
    mx, my, mz = sums[1] * inv, sums[2] * inv, sums[3] * inv
    second = (sums[4] * inv - mx * mx, sums[5] * inv - mx * my, sums[6] * inv - mx * mz,
              sums[7] * inv - my * my, sums[8] * inv - my * mz, sums[9] * inv - mz * mz)
    count = np.where(count >= min_valid_fraction * area, count, 0.0)
    mean = np.stack([mx, my, mz], axis=-1) + origin
    return normals_from_moments(count, mean, second, points, viewpoint)


def unorganised_normals(points, radius=0.05, max_nn=30, viewpoint=(0.0, 0.0, 0.0)):
    """Normals of an unorganised cloud from KD-tree neighbourhoods (Open3D).

    Parameters
    ----------
    points : (n, 3) float, metres
        Non-finite rows are invalid.
    radius : float, metres
        Neighbourhood radius.
    max_nn : int
        At most this many nearest neighbours within ``radius``.
    viewpoint : (3,) float, metres
        Sensor position; normals face it.

    Returns
    -------
    NormalField
        ``normals`` (n, 3) and ``curvature`` (n,).
    """
    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f'points: expected (n, 3) float metres, got shape {points.shape}')
    if not np.issubdtype(points.dtype, np.floating):
        raise TypeError(f'points: expected float metres, got dtype {points.dtype}')
    if not radius > 0.0:
        raise ValueError(f'radius: expected > 0 metres, got {radius!r}')
    if isinstance(max_nn, bool) or not isinstance(max_nn, (int, np.integer)) or max_nn < 3:
        raise ValueError(f'max_nn: expected an int >= 3, got {max_nn!r}')
    viewpoint = _check_viewpoint(viewpoint)
    n = len(points)
    valid = finite_rows(points)
    normals = np.full((n, 3), np.nan)
    curvature = np.full(n, np.nan)
    if valid.sum() < 3:
        return NormalField(normals, curvature)
    pv = points[valid].astype(np.float64)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pv))
    search = o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=int(max_nn))
    pcd.estimate_covariances(search)
    cov = np.asarray(pcd.covariances)
    second = (cov[:, 0, 0], cov[:, 0, 1], cov[:, 0, 2], cov[:, 1, 1], cov[:, 1, 2], cov[:, 2, 2])
    # Open3D leaves a neighbourhood of fewer than 3 points as the zero (or
    # identity) matrix; both give curvature 1/3 or NaN and never seed a region.
    field = normals_from_moments(np.full(len(pv), 3.0), pv, second, pv, viewpoint)
    normals[valid] = field.normals
    curvature[valid] = field.curvature
    return NormalField(normals, curvature)
