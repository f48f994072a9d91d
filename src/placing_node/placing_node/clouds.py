"""Validation of point clouds where they enter the placing code."""

import numpy as np


class PlacingInputError(ValueError):
    """A cloud or request the placing algorithms cannot work with."""


def check_cloud(points, name, min_points=4):
    """Return ``points`` as a float64 (n, 3) array or raise :class:`PlacingInputError`.

    Rejects wrong shapes, non-finite values, fewer than ``min_points`` points and
    degenerate clouds whose points are all (nearly) collinear.
    """
    if not isinstance(points, np.ndarray):
        raise TypeError(f'{name}: expected a numpy array (n, 3) float metres, got {type(points).__name__}')
    if points.ndim != 2 or points.shape[1] != 3:
        raise PlacingInputError(f'{name}: expected (n, 3) float metres, got shape {points.shape}')
    if len(points) < min_points:
        raise PlacingInputError(f'{name}: expected at least {min_points} points, got {len(points)}')
    points = points.astype(np.float64, copy=False)
    if not np.all(np.isfinite(points)):
        raise PlacingInputError(f'{name}: contains NaN or infinite coordinates')
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[0] < 1e-6 or sv[1] < 1e-3 * sv[0]:
        raise PlacingInputError(f'{name}: degenerate cloud (a single point or collinear points)')
    return points
