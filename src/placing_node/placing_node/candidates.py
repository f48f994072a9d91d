"""Sampling collision-free candidate placements from point clouds (thesis Sec. 7.3.1).

A candidate is a rotation ``R`` and translation ``t`` taking object-frame
points ``o`` to ``R o + t``.  Orientations come from a mixture: uniform random
rotations, and the six axis-aligned "canonical" orientations (upright, upside
down, on each side) with a random yaw and a few degrees of tilt.  The location
is uniform over the area's footprint (or, for ``anchored_fraction`` of them,
puts a random object point over a random area point) and a random start height (the object's
lowest point between the area's lowest point and a radius above its top); it is
then lowered along -z until its first contact with the area cloud (a column
test on an x-y grid, so hooks and posts can be threaded from below), and
raised by a small clearance.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from placing_node.clouds import PlacingInputError, check_cloud, check_poses

_CANONICAL = Rotation.from_euler('xyz', [(0, 0, 0), (np.pi, 0, 0), (np.pi / 2, 0, 0),
                                         (-np.pi / 2, 0, 0), (0, np.pi / 2, 0), (0, -np.pi / 2, 0)])


@dataclass(frozen=True)
class CandidateSettings:
    """Sampler settings.

    Attributes
    ----------
    canonical_fraction : float in [0, 1], share of canonical (axis-aligned) orientations
    anchored_fraction : float in [0, 1], share of locations that put an object point over an area point
    tilt_deg : float, degrees, standard deviation of the canonical orientations' tilt and yaw noise
    column : float, metres, x-y column of the drop test (> 0)
    clearance : float, metres, height added back after the first contact (>= 0)
    """

    canonical_fraction: float = 0.5
    anchored_fraction: float = 0.5
    tilt_deg: float = 4.0
    column: float = 0.005
    clearance: float = 0.004


def _check_count(n, name):
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise TypeError(f'{name}: expected an int, got {type(n).__name__} {n!r}')


def _check_settings(settings):
    if not (0 <= settings.canonical_fraction <= 1 and 0 <= settings.anchored_fraction <= 1):
        raise ValueError(f'settings: expected canonical_fraction and anchored_fraction in [0, 1], got '
                         f'{settings.canonical_fraction}, {settings.anchored_fraction}')
    if not (settings.column > 0 and settings.clearance >= 0 and settings.tilt_deg >= 0):
        raise ValueError(f'settings: expected column > 0 m, clearance >= 0 m and tilt_deg >= 0 degrees, '
                         f'got {settings.column}, {settings.clearance}, {settings.tilt_deg}')


def area_yaw(area_points):
    """Yaw of the principal horizontal axis of an area cloud.

    Parameters
    ----------
    area_points : (n_a, 3) float, metres

    Returns
    -------
    float, radians
    """
    area_points = check_cloud(area_points, 'area_points')
    xy = area_points[:, :2] - area_points[:, :2].mean(axis=0)
    w, v = np.linalg.eigh(xy.T @ xy)
    return float(np.arctan2(v[1, 1], v[0, 1]))


def sample_rotations(n, rng, settings=CandidateSettings(), yaw0=0.0):
    """(n, 3, 3) rotation matrices from the canonical/uniform mixture.

    Canonical samples take a yaw of ``yaw0 + k pi/4`` (the area's principal
    directions and diagonals) plus ``tilt_deg`` noise, since racks and
    holders are built along their principal axes.

    Parameters
    ----------
    n : int >= 0
    rng : numpy.random.Generator
    settings : CandidateSettings
    yaw0 : float, radians, the area's principal yaw (:func:`area_yaw`)

    Returns
    -------
    (n, 3, 3) float64
    """
    _check_count(n, 'n')
    if n < 0:
        raise ValueError(f'n: expected >= 0 rotations, got {n}')
    canonical = rng.random(n) < settings.canonical_fraction
    rot = Rotation.random(n, random_state=rng).as_matrix()
    k = int(canonical.sum())
    if k:
        base = _CANONICAL[rng.integers(0, 6, k)]
        tilt = Rotation.from_rotvec(rng.normal(0, np.deg2rad(settings.tilt_deg), (k, 3)) * [1, 1, 0])
        yaw = Rotation.from_euler('z', (yaw0 + rng.integers(0, 8, k) * np.pi / 4
                                        + rng.normal(0, np.deg2rad(settings.tilt_deg), k))[:, None])
        rot[canonical] = (yaw * tilt * base).as_matrix()
    return rot


class ColumnIndex:
    """Area points sorted by (x-y column, height) for vectorised drop queries.

    Each area point is entered in its own column and the 8 neighbouring ones,
    so an object point is blocked by area points up to one column away.
    A query point's key is ``column index * 100 + (z - z_lo)``: heights stay
    below 100 m above ``z_lo``, so one sorted array orders points by column,
    then by height, and ``searchsorted`` answers a column's query.

    Parameters
    ----------
    area_points : (n_a, 3) float, metres (checked by the callers)
    column : float, metres, side of the x-y columns
    """

    def __init__(self, area_points, column):
        self.column = column
        self.lo = area_points[:, :2].min(axis=0) - 2 * column
        ij = np.floor((area_points[:, :2] - self.lo) / column).astype(np.int64)
        self.shape = ij.max(axis=0) + 3
        self.z_lo = area_points[:, 2].min() - 1.0
        offs = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)])
        cells = (ij[:, None, :] + offs[None]).reshape(-1, 2)
        z = np.repeat(area_points[:, 2], 9)
        keys = self._col(cells) * 100.0 + (z - self.z_lo)
        self.keys = np.sort(keys)

    def _col(self, ij):
        return ij[..., 0] * self.shape[1] + ij[..., 1]

    def _query(self, points):
        ij = np.floor((points[..., :2] - self.lo) / self.column).astype(np.int64)
        inside = np.all((ij >= 0) & (ij < self.shape), axis=-1)
        col = np.where(inside, self._col(np.clip(ij, 0, self.shape - 1)), -1)
        return col, inside, col * 100.0 + (points[..., 2] - self.z_lo)

    def highest_below(self, points):
        """Height (m) of the highest area point at or below each point in its column; NaN if none.

        ``points`` is (..., 3) metres; the result has shape ``points.shape[:-1]``.
        """
        col, inside, q = self._query(points)
        idx = np.searchsorted(self.keys, q, side='right') - 1
        k = self.keys[np.clip(idx, 0, None)]
        same = (idx >= 0) & inside & (np.floor(k / 100.0) == col)
        return np.where(same, k - col * 100.0 + self.z_lo, np.nan)

    def lowest_above(self, points):
        """Height (m) of the lowest area point above each point in its column; NaN if none.

        ``points`` is (..., 3) metres; the result has shape ``points.shape[:-1]``.
        """
        col, inside, q = self._query(points)
        idx = np.searchsorted(self.keys, q, side='right')
        k = self.keys[np.clip(idx, 0, len(self.keys) - 1)]
        same = (idx < len(self.keys)) & inside & (np.floor(k / 100.0) == col)
        return np.where(same, k - col * 100.0 + self.z_lo, np.nan)

    def fractions(self, points):
        """Shares of each candidate's points with an area point below and above them in their column.

        Both from one search (the features' ``above`` and ``below``).

        Parameters
        ----------
        points : (n, n_o, 3) float64, metres

        Returns
        -------
        above : (n,) float, share with an area point at or below them (the object is above the area)
        below : (n,) float, share with an area point above them (the object is below the area)

        Same as ``isfinite(highest_below(points)).mean(axis=1)`` and ``isfinite(lowest_above(...))``.
        """
        col, inside, q = self._query(points)
        idx = np.searchsorted(self.keys, q, side='right')
        k = self.keys[np.clip(idx - 1, 0, None)]
        under = (idx >= 1) & inside & (np.floor(k / 100.0) == col)
        k = self.keys[np.clip(idx, 0, len(self.keys) - 1)]
        over = (idx < len(self.keys)) & inside & (np.floor(k / 100.0) == col)
        return under.mean(axis=1), over.mean(axis=1)


def drop_to_contact(object_points, area_index, rotations, translations, clearance):
    """Lower each candidate along -z until first contact with the area cloud.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, object frame
    area_index : ColumnIndex
    rotations : (n, 3, 3) float
    translations : (n, 3) float, metres (start positions)
    clearance : float, metres, added back after contact

    Returns
    -------
    translations : (n, 3) float, metres
    supported : (n,) bool, False where nothing lies under the object
    """
    rotations, translations = check_poses(rotations, translations)
    # one (n, n_o) array per coordinate, viewed as (n, n_o, 3): the same values as 'nij,pj->npi',
    # 1.6-1.9x faster
    placed = (np.einsum('nij,pj->inp', rotations, object_points)
              + translations.T[:, :, None]).transpose(1, 2, 0)
    below = area_index.highest_below(placed)
    gap = placed[..., 2] - below
    supported = np.any(np.isfinite(gap), axis=1)
    drop = np.where(supported, np.nanmin(np.where(np.isfinite(gap), gap, np.inf), axis=1), 0.0)
    out = translations.copy()
    out[:, 2] -= drop - clearance
    return out, supported


def sample_candidates(object_points, area_points, n, rng, settings=CandidateSettings(),
                      max_rounds=20):
    """Sample ``n`` supported candidate placements of an object cloud on an area cloud.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, object frame
    area_points : (n_a, 3) float, metres, world frame
    n : int, number of candidates wanted (>= 1)
    rng : numpy.random.Generator
    settings : CandidateSettings
    max_rounds : int, sampling rounds before giving up on reaching ``n``

    Returns
    -------
    rotations : (m, 3, 3) float, m <= n (fewer when few samples land on the area)
    translations : (m, 3) float, metres

    Raises
    ------
    PlacingInputError
        Refused clouds, an object larger than its area, or no supported placement.
    """
    object_points = check_cloud(object_points, 'object_points')
    area_points = check_cloud(area_points, 'area_points')
    _check_count(n, 'n')
    _check_settings(settings)
    if n < 1:
        raise ValueError(f'n: expected >= 1 candidates, got {n}')
    obj_extent = np.ptp(object_points, axis=0)
    area_extent = np.ptp(area_points[:, :2], axis=0)
    if np.all(np.sort(obj_extent)[:2] > np.max(area_extent)):
        raise PlacingInputError(
            f'object larger than its area: object extents {obj_extent.round(3)} m, '
            f'area footprint {area_extent.round(3)} m')
    index = ColumnIndex(area_points, settings.column)
    yaw0 = area_yaw(area_points)
    lo, hi = area_points.min(axis=0), area_points.max(axis=0)
    radius = np.linalg.norm(object_points, axis=1).max()
    rots, trans = [], []
    got = 0
    for _ in range(max_rounds):
        m = 2 * (n - got) + 8
        r = sample_rotations(m, rng, settings, yaw0=yaw0)
        # the object's lowest point starts between the area's lowest point and
        # a radius above its highest one
        lowest = np.einsum('nj,pj->np', r[:, 2, :], object_points).min(axis=1)
        xy = rng.uniform(lo[:2], hi[:2], (m, 2))
        # half of them put a random object point over a random area point
        anchored = rng.random(m) < settings.anchored_fraction
        k = int(anchored.sum())
        if k:
            o = object_points[rng.integers(0, len(object_points), k)]
            xy[anchored] = (area_points[rng.integers(0, len(area_points), k), :2]
                            - np.einsum('nij,nj->ni', r[anchored, :2, :], o)
                            + rng.normal(0, settings.column, (k, 2)))
        t = np.column_stack([xy, rng.uniform(lo[2], hi[2] + radius, m) - lowest])
        t, ok = drop_to_contact(object_points, index, r, t, settings.clearance)
        rots.append(r[ok])
        trans.append(t[ok])
        got += int(ok.sum())
        if got >= n:
            break
    if got == 0:
        raise PlacingInputError('no supported placement found: the object never lands on the area')
    return np.concatenate(rots)[:n], np.concatenate(trans)[:n]
