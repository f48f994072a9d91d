"""Validation of point clouds and placements where they enter the placing code."""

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


def check_poses(rotations, translations, min_poses=0, tolerance=1e-5):
    """Return placements as float64 arrays (n, 3, 3) and (n, 3), or raise :class:`PlacingInputError`.

    A placement takes an object-frame point ``o`` to ``R o + t``.  Rejects
    wrong shapes, fewer than ``min_poses`` placements, non-finite values and
    matrices that are not proper rotations (``R^T R = I`` and ``det R = +1``
    within ``tolerance``): a scaled or reflected matrix would silently
    stretch or mirror the object.  The default leaves room for rotations that
    went through float32 (an axis-angle turned into a matrix in float32 arithmetic
    is off by up to 1.3e-6, a product of 20 such rotations by 2.3e-6); 1e-5 of
    stretch moves a point of a 0.3 m object by 3 micrometres.

    Parameters
    ----------
    rotations : (n, 3, 3) float, object-to-area rotations
    translations : (n, 3) float, metres
    min_poses : int, fewest placements accepted
    tolerance : float, largest deviation of ``R^T R`` from ``I`` (and of ``det R`` from 1)

    Returns
    -------
    rotations : (n, 3, 3) float64
    translations : (n, 3) float64, metres
    """
    rotations = np.asarray(rotations, dtype=np.float64)
    translations = np.asarray(translations, dtype=np.float64)
    if rotations.ndim != 3 or rotations.shape[1:] != (3, 3):
        raise PlacingInputError(f'rotations: expected (n, 3, 3) float rotation matrices, got shape '
                                f'{rotations.shape}')
    if translations.shape != (len(rotations), 3):
        raise PlacingInputError(f'translations: expected ({len(rotations)}, 3) float metres, got shape '
                                f'{translations.shape}')
    if len(rotations) < min_poses:
        raise PlacingInputError(f'rotations: expected {min_poses} or more placements, got {len(rotations)}')
    if not (np.all(np.isfinite(rotations)) and np.all(np.isfinite(translations))):
        raise PlacingInputError('rotations, translations: contain NaN or infinite values')
    if len(rotations):
        gram = np.abs(np.einsum('nji,njk->nik', rotations, rotations) - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(rotations)
        bad = np.flatnonzero((gram > tolerance) | (np.abs(det - 1.0) > tolerance))
        if len(bad):
            i = bad[0]
            raise PlacingInputError(
                f'rotations: expected proper rotation matrices (R^T R = I, det R = +1 within '
                f'{tolerance:g}), got {len(bad)} of {len(rotations)} scaled, sheared or reflected '
                f'(first: placement {i}, |R^T R - I| {gram[i]:.2g}, det R {det[i]:.6g})')
    return rotations, translations
