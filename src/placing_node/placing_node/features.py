"""Stability and preferred-orientation features of candidate placements (thesis Sec. 7.4.1).

For every candidate ``(R, t)`` the object cloud ``O`` is placed as
``O' = R O + t`` and described together with the area cloud ``B`` by
145 numbers with the thesis's settings (Fig. 7.3):

* supporting contacts (12): falling distance, variance in x-y and in z,
  three eigenvalues and two ratios of the contacts' covariance, distance of
  the centroid of ``O'`` to the boundary of the contacts' x-y convex hull,
  the ratio of that hull's area to the object's, and the fractions of object
  points above and below the area;
* caging (37): maximum heights in the 9 top-view regions of the 3x3x3 zones
  (bounding box of ``O'`` scaled by 1.6, centre zone 1.05), the 12 distances
  of Eq. 7.1, and the ``n_r x n_theta`` relative-height histogram, rotated so
  that its highest cell has azimuth index 0;
* histogram (96): ``n_z x n_rho`` point counts of ``O'`` and of ``B`` on a
  cylinder around the centroid of ``O'``, and their ratio capped at 10.

Everything is vectorised over candidates: area points are paired with the
candidates whose neighbourhood they fall in, and per-candidate statistics are
grouped reductions over those pairs.  The pairs come from an x-y grid of the
area points: only the points in the cells a candidate's box meets are tested,
so pairing with a large table costs what its part near the object costs.  They
are kept as one array per coordinate, sorted by candidate and area point as
testing every point against every candidate would give them, so that ties
(flat tables) are broken as they were.  Convex hulls in the x-y plane are
represented by their support function in ``hull_directions`` directions
(the polygon circumscribing the hull with those edge normals), which is
exact for rotations by multiples of ``2 pi / hull_directions``.
"""

from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from placing_node.candidates import ColumnIndex
from placing_node.clouds import check_cloud, check_poses
from placing_node.views import voxel_downsample

CONTACT = slice(0, 12)
CAGING = slice(12, 49)
HISTOGRAM = slice(49, 145)
# read-only: a program that edited the shared table would change every later reader's groups
GROUPS = MappingProxyType({'contact': CONTACT, 'caging': CAGING, 'histogram': HISTOGRAM})


@dataclass(frozen=True)
class FeatureSettings:
    """Feature settings; the defaults are the thesis's (145 features, Sec. 7.4.1).

    Attributes
    ----------
    contact_fraction : float, share of the area points under the object taken as contacts
    min_contacts : int, fewest contacts taken when there are that many
    contact_cell : float, metres, x-y cell of the object's lower envelope
    contact_tolerance : float, metres, how far an area point may poke into that envelope
    cage_scale, cage_center : float, the 3x3x3 zones: bounding box scaled by 1.6, centre zone 1.05
    n_r, n_theta : int, radial and azimuthal cells of the relative-height histogram
    n_z, n_rho : int, layers and rings of the histogram cylinder (both > 2)
    max_ratio : float, cap of the object/area count ratio
    hull_directions : int, directions of the support function standing for x-y convex hulls
    column : float, metres, x-y column of the above/below queries
    max_object_points : int, object points kept (evenly subsampled)
    area_voxel : float, metres, voxel grid of the area cloud (0: none)
    no_contact_distance : float, metres, falling distance reported without contacts
    """

    contact_fraction: float = 0.05
    min_contacts: int = 3
    contact_cell: float = 0.01
    contact_tolerance: float = 0.01
    cage_scale: float = 1.6
    cage_center: float = 1.05
    n_r: int = 4
    n_theta: int = 4
    n_z: int = 4
    n_rho: int = 8
    max_ratio: float = 10.0
    hull_directions: int = 32
    column: float = 0.005
    max_object_points: int = 400
    area_voxel: float = 0.01
    no_contact_distance: float = 0.1

    @property
    def n_features(self):
        """Number of feature columns (145 with the defaults)."""
        return 12 + 9 + 12 + self.n_r * self.n_theta + 3 * self.n_z * self.n_rho


def feature_names(settings=FeatureSettings()):
    """Names of the feature columns, in order.

    Returns
    -------
    list of ``settings.n_features`` str
    """
    names = ['falling_distance', 'var_xy', 'var_z', 'eig1', 'eig2', 'eig3', 'eig2_over_eig1',
             'eig3_over_eig2', 'com_to_hull_boundary', 'hull_area_ratio', 'frac_above', 'frac_below']
    names += [f'cage_max_height_{j}{k}' for j in range(3) for k in range(3)]
    names += [f'cage_distance_{i}_{d}' for i in range(3) for d in ('-x', '+x', '-y', '+y')]
    names += [f'rel_height_{r}_{a}' for r in range(settings.n_r) for a in range(settings.n_theta)]
    for kind in ('object', 'area', 'ratio'):
        names += [f'hist_{kind}_{z}_{p}' for z in range(settings.n_z) for p in range(settings.n_rho)]
    return names


def _group_reduce(ufunc, values, groups, n, fill):
    out = np.full((n,) + values.shape[1:], fill, dtype=float)
    ufunc.at(out, groups, values)
    return out


def _support(points_xy, groups, n, directions):
    """Support function h (n, D) of each group's x-y points; -inf for empty groups."""
    return _group_reduce(np.maximum, points_xy @ directions.T, groups, n, -np.inf)


def _polygon_area(h, angles):
    """Area (m^2) of the polygon {x : u_k . x <= h_k} for consecutive directions u_k."""
    h1 = np.roll(h, -1, axis=1)
    a, a1 = angles, np.roll(angles, -1)
    det = np.sin(a1 - a)
    vx = (h * np.sin(a1) - h1 * np.sin(a)) / det
    vy = (h1 * np.cos(a) - h * np.cos(a1)) / det
    return 0.5 * np.abs(np.sum(vx * np.roll(vy, -1, axis=1) - np.roll(vx, -1, axis=1) * vy, axis=1))


def _hull_vertices(points):
    try:
        return points[ConvexHull(points).vertices]
    except QhullError:
        return points


def _subsample(points, m):
    if len(points) <= m:
        return points
    return points[np.linspace(0, len(points) - 1, m).astype(int)]


def _check_settings(s):
    if s.n_z <= 2 or s.n_rho <= 2 or s.n_r < 1 or s.n_theta < 1:
        raise ValueError(f'settings: expected n_z > 2, n_rho > 2 (the histogram cylinder is scaled by '
                         f'n / (n - 2)), n_r >= 1 and n_theta >= 1, got n_z={s.n_z}, n_rho={s.n_rho}, '
                         f'n_r={s.n_r}, n_theta={s.n_theta}')
    if not (s.contact_cell > 0 and s.column > 0 and s.hull_directions >= 3 and s.max_object_points >= 1):
        raise ValueError(f'settings: expected contact_cell > 0 m, column > 0 m, hull_directions >= 3 and '
                         f'max_object_points >= 1, got {s.contact_cell}, {s.column}, {s.hull_directions}, '
                         f'{s.max_object_points}')


class _Pairs(NamedTuple):
    """Candidate-area point pairs, sorted by candidate, then by area point index.

    Attributes
    ----------
    c : (m,) int64, candidate of each pair
    x, y, z : (m,) float64, metres, coordinates of its area point
    """

    c: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray

    @property
    def coords(self):
        """``(x, y, z)``, the area points' coordinates."""
        return self.x, self.y, self.z

    def select(self, keep):
        """The pairs where ``keep`` ((m,) bool) is true, in the same order."""
        return _Pairs(*(a[keep] for a in self))


class _AreaGrid:
    """Area points bucketed in square x-y cells, to pair them with candidate boxes without testing all.

    Parameters
    ----------
    points : (m, 3) float64, metres
    cell : float, metres, side of the cells (> 0)
    """

    # boxes are widened by 1 micrometre, so that the callers' exact tests, rounded
    # differently, cannot hold a point the cells left out
    margin = 1e-6

    def __init__(self, points, cell):
        self.cell = cell
        self.origin, self.top = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
        self.shape = np.floor((self.top - self.origin) / cell).astype(np.int64) + 1
        key = self._cells(points[:, :2])
        key = key[:, 0] * self.shape[1] + key[:, 1]
        self.order = np.argsort(key, kind='stable')
        self.starts = np.concatenate([[0], np.cumsum(np.bincount(key, minlength=int(self.shape.prod())))])
        self.xyz = tuple(np.ascontiguousarray(points[:, k]) for k in range(3))

    @classmethod
    def for_boxes(cls, points, half_widths, per_box=8, per_point=4):
        """A grid with ``per_box`` cells across the median box (half widths (n, 2), metres).

        A box then meets about ``per_box + 1`` cells along each axis, and its
        pairs are about ``(1 + 1 / per_box)^2`` times those inside it; the cells
        are enlarged where there would be more than ``per_point`` cells per area
        point (a sparse cloud spread wide), which bounds the memory.
        """
        cell = 2.0 * float(np.median(np.min(half_widths, axis=1))) / per_box
        cells = np.prod(np.floor(np.ptp(points[:, :2], axis=0) / cell) + 1)
        if cells > per_point * len(points):
            cell *= np.sqrt(cells / (per_point * len(points)))
        return cls(points, cell)

    def _cells(self, xy):
        return np.clip(np.floor((xy - self.origin) / self.cell), 0, self.shape - 1).astype(np.int64)

    def pairs(self, lo, hi):
        """Pairs of the candidates with the points in the cells that their x-y boxes meet.

        Parameters
        ----------
        lo, hi : (n, 2) float64, metres, corners of candidate ``c``'s box (``lo <= hi``;
            widened by ``margin``)

        Returns
        -------
        _Pairs
            Every point inside box ``c`` is paired with ``c`` (and some outside it:
            the callers apply their exact tests), in the order that
            ``np.nonzero`` of a candidate x point mask would give.
        """
        n_points = len(self.order)
        lo, hi = lo - self.margin, hi + self.margin
        b0, b1 = self._cells(lo), self._cells(hi)
        # one run of consecutive cells per candidate and grid row; none for a box away from the cloud
        away = np.any((hi < self.origin) | (lo > self.top), axis=1)
        rows = np.where(away, 0, b1[:, 0] - b0[:, 0] + 1)
        run_c = np.repeat(np.arange(len(lo)), rows)
        row = np.arange(len(run_c)) - np.repeat(np.cumsum(rows) - rows, rows) + b0[run_c, 0]
        start = self.starts[row * self.shape[1] + b0[run_c, 1]]
        length = self.starts[row * self.shape[1] + b1[run_c, 1] + 1] - start
        pos = np.arange(length.sum()) + np.repeat(start - (np.cumsum(length) - length), length)
        # the runs come candidate after candidate; sort each candidate's points
        # into the cloud's order (32-bit keys sort twice as fast, and mostly suffice)
        dtype = np.int32 if len(lo) * n_points < 2 ** 31 else np.int64
        c = np.repeat(run_c.astype(dtype), length)
        key = c * dtype(n_points) + self.order[pos].astype(dtype)
        key.sort()
        i = key - c * dtype(n_points)
        return _Pairs(c.astype(np.int64), *(a[i] for a in self.xyz))


def placement_features(object_points, area_points, rotations, translations, settings=FeatureSettings()):
    """Features of candidate placements (thesis Sec. 7.4.1).

    Parameters
    ----------
    object_points : (n_o, 3) float64, metres, object frame
    area_points : (n_a, 3) float64, metres, world frame (z up)
    rotations : (n, 3, 3) float64, object-to-world rotations, n >= 1
    translations : (n, 3) float64, metres
    settings : FeatureSettings

    Returns
    -------
    (n, settings.n_features) float64
        145 columns with the default settings; see :func:`feature_names`.

    Raises
    ------
    PlacingInputError
        Clouds refused by :func:`placing_node.clouds.check_cloud`, or placements by
        :func:`placing_node.clouds.check_poses` (no placement, wrong shapes, NaN, not rotations).
    ValueError
        Settings the features cannot be computed with (``n_z`` or ``n_rho`` <= 2, ...).
    """
    object_points = check_cloud(object_points, 'object_points')
    area_points = check_cloud(area_points, 'area_points')
    rotations, translations = check_poses(rotations, translations, min_poses=1)
    _check_settings(settings)
    s = settings
    obj = _subsample(object_points, s.max_object_points)
    if s.area_voxel > 0:
        area_points = voxel_downsample(area_points, s.area_voxel)
    n = len(rotations)
    # O' as one (n, n_o) array per coordinate, so that reductions over the points run along rows
    xyz = np.einsum('nij,pj->inp', rotations, obj) + translations.T[:, :, None]
    placed = xyz.transpose(1, 2, 0)  # (n, n_o, 3) view
    # the centroid summed point after point (a running sum), as numpy sums placed.mean(axis=1)
    centroid = (np.cumsum(xyz, axis=2)[:, :, -1] / xyz.shape[2]).T
    pmin, pmax = xyz.min(axis=2).T, xyz.max(axis=2).T
    extent = np.maximum(pmax - pmin, 1e-3)
    height = np.maximum(extent[:, 2], 0.005)
    dxy2 = (xyz[0] - centroid[:, 0:1]) ** 2 + (xyz[1] - centroid[:, 1:2]) ** 2
    rho = np.maximum(np.sqrt(dxy2.max(axis=1)), 1e-3)

    # pair each area point with the candidates whose cage box or histogram cylinder holds it
    cb = 0.5 * (pmin + pmax)
    half = 0.5 * s.cage_scale * extent
    hist_r = rho * s.n_rho / (s.n_rho - 2)
    reach = np.maximum(np.abs(centroid[:, :2] - cb[:, :2]) + half[:, :2], hist_r[:, None])
    zreach = np.maximum(half[:, 2], 0.5 * s.n_z / (s.n_z - 2) * height)
    grid = _AreaGrid.for_boxes(area_points, reach)
    near = grid.pairs(centroid[:, :2] - reach, centroid[:, :2] + reach)
    c = near.c
    near = near.select((np.abs(near.x - centroid[:, 0][c]) <= reach[:, 0][c])
                       & (np.abs(near.y - centroid[:, 1][c]) <= reach[:, 1][c])
                       & (np.abs(near.z - cb[:, 2][c]) <= zreach[c]))

    contact, lowest_contact = _contact_features(placed, xyz, obj, rotations, translations, area_points,
                                                near, n, pmin, centroid, rho, s)
    # the relative-height cylinder: centred at the lowest contact, just covering O'
    radius = np.maximum(np.sqrt(((xyz[0] - lowest_contact[:, 0:1]) ** 2
                                 + (xyz[1] - lowest_contact[:, 1:2]) ** 2).max(axis=1)), 1e-3)
    cyl = grid.pairs(lowest_contact[:, :2] - radius[:, None], lowest_contact[:, :2] + radius[:, None])
    c = cyl.c
    cyl = cyl.select(((cyl.x - lowest_contact[:, 0][c]) ** 2 + (cyl.y - lowest_contact[:, 1][c]) ** 2
                      <= (radius ** 2)[c]) & (np.abs(cyl.z - cb[:, 2][c]) <= half[:, 2][c]))
    caging = _caging_features(near, cyl, n, pmin, pmax, extent, height, lowest_contact, radius, s)
    hist = _histogram_features(xyz, near, n, pmin, pmax, centroid, height, rho, s)
    return np.concatenate([contact, caging, hist], axis=1)


def _contact_features(placed, xyz, obj, rotations, translations, area_points, near, n, pmin, centroid,
                      rho, s):
    """12 supporting-contact features and the lowest contact point (n, 3).

    ``placed`` is the placed object (n, n_o, 3) and ``xyz`` the same as one
    (n, n_o) array per coordinate; ``near`` pairs area points with the candidates.
    """
    # lower envelope of each placed object on an x-y grid, flattened to (n * gx * gy,)
    cell = s.contact_cell
    gi = np.floor((xyz[0] - pmin[:, 0:1]) / cell).astype(np.int64)
    gj = np.floor((xyz[1] - pmin[:, 1:2]) / cell).astype(np.int64)
    gx, gy = int(gi.max()) + 1, int(gj.max()) + 1
    low = np.full(n * gx * gy, np.inf)
    np.minimum.at(low, ((np.arange(n)[:, None] * gx + gi) * gy + gj).ravel(), xyz[2].ravel())
    # the area points under it: their vertical distance to the envelope's cell
    ti = np.floor((near.x - pmin[:, 0][near.c]) / cell).astype(np.int64)
    tj = np.floor((near.y - pmin[:, 1][near.c]) / cell).astype(np.int64)
    inside = (ti >= 0) & (tj >= 0) & (ti < gx) & (tj < gy)
    under = near.select(inside)
    gap = low[(under.c * gx + ti[inside]) * gy + tj[inside]] - under.z
    valid = np.isfinite(gap) & (gap >= -s.contact_tolerance)
    vc, vd = under.c[valid], gap[valid]
    vx = np.column_stack([a[valid] for a in under.coords])
    # the top 5% of the area points under the object, by vertical distance
    order = np.lexsort((vd, vc))
    vc, vx, vd = vc[order], vx[order], vd[order]
    count = np.bincount(vc, minlength=n)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    rank = np.arange(len(vc)) - start[vc]
    k = np.minimum(np.maximum(s.min_contacts, np.ceil(s.contact_fraction * count)), count)
    sel = rank < k[vc]
    cc, cx, cd = vc[sel], vx[sel], vd[sel]
    kk = np.maximum(np.bincount(cc, minlength=n), 1).astype(float)
    has = np.bincount(cc, minlength=n) > 0

    falling = _group_reduce(np.minimum, cd, cc, n, s.no_contact_distance)
    mean = _group_reduce(np.add, cx, cc, n, 0.0) / kk[:, None]
    d = cx - mean[cc]
    var_xy = np.bincount(cc, weights=(d[:, :2] ** 2).sum(axis=1), minlength=n) / kk
    var_z = np.bincount(cc, weights=d[:, 2] ** 2, minlength=n) / kk
    cov = _group_reduce(np.add, d[:, :, None] * d[:, None, :], cc, n, 0.0) / kk[:, None, None]
    eig = np.linalg.eigvalsh(cov)[:, ::-1]
    ratio21 = eig[:, 1] / np.maximum(eig[:, 0], 1e-12)
    ratio32 = eig[:, 2] / np.maximum(eig[:, 1], 1e-12)

    angles = 2 * np.pi * np.arange(s.hull_directions) / s.hull_directions
    dirs = np.column_stack([np.cos(angles), np.sin(angles)])
    h_con = _support(cx[:, :2], cc, n, dirs)
    com_dist = np.where(has, np.min(h_con - centroid[:, :2] @ dirs.T, axis=1), -rho)
    hull = _hull_vertices(obj)
    placed_hull = np.einsum('nij,pj->npi', rotations[:, :2, :], hull) + translations[:, None, :2]
    h_obj = np.max((placed_hull.reshape(-1, 2) @ dirs.T).reshape(n, len(hull), -1), axis=1)
    area_ratio = np.where(has, _polygon_area(np.where(has[:, None], h_con, 0.0), angles)
                          / np.maximum(_polygon_area(h_obj, angles), 1e-12), 0.0)

    above, below = ColumnIndex(area_points, s.column).fractions(placed)

    # the lowest contact point, centre of the relative-height cylinder
    low_idx = np.full(n, -1)
    if len(cc):
        zorder = np.lexsort((-cx[:, 2], cc))
        low_idx[cc[zorder]] = zorder  # the last write per group is its lowest point
    lowest = np.column_stack([centroid[:, :2], pmin[:, 2]])
    if len(cc):
        lowest = np.where((low_idx >= 0)[:, None], cx[np.maximum(low_idx, 0)], lowest)
    feats = np.column_stack([falling, var_xy, var_z, eig, ratio21, ratio32, com_dist, area_ratio,
                             above, below])
    return feats, lowest


def _zone(d, inner):
    """0, 1 or 2 ((m,) int64) where the offset d (m,) from the cage centre is below -inner, within, above."""
    return (d >= -inner).astype(np.int64) + (d > inner)


def _caging_features(near, cyl, n, pmin, pmax, extent, height, lowest, radius, s):
    """37 caging features: 9 region heights, 12 distances (Eq. 7.1), relative-height histogram.

    ``near`` pairs area points with the candidates near their cage box; ``cyl``
    pairs them with the candidates whose relative-height cylinder holds them.
    """
    centre = 0.5 * (pmin + pmax)
    half = 0.5 * s.cage_scale * extent
    inner = 0.5 * s.cage_center * extent
    c = near.c
    d = [a - centre[:, k][c] for k, a in enumerate(near.coords)]
    inbox = ((np.abs(d[0]) <= half[:, 0][c]) & (np.abs(d[1]) <= half[:, 1][c])
             & (np.abs(d[2]) <= half[:, 2][c]))
    box = near.select(inbox)
    bc = box.c
    # zone 0, 1, 2 along each axis: below, inside and above the centre zone
    zj, zk, zi = (_zone(dk[inbox], inner[:, k][bc]) for k, dk in enumerate(d))
    bottom = centre[:, 2] - half[:, 2]
    heights = _group_reduce(np.maximum, box.z - bottom[bc], bc * 9 + 3 * zj + zk, 9 * n, 0.0)
    heights = heights.reshape(n, 9)
    # Eq. 7.1: horizontal gaps between the object and the area on the four sides, per level
    gap_default = 0.5 * (s.cage_scale - 1.0) * extent
    dist = np.empty((n, 3, 4))
    for side, (axis, zsel, sign) in enumerate([(0, zj == 0, -1), (0, zj == 2, 1),
                                               (1, zk == 0, -1), (1, zk == 2, 1)]):
        g = bc[zsel] * 3 + zi[zsel]
        coord = box.coords[axis][zsel]
        if sign < 0:
            far = _group_reduce(np.maximum, coord, g, 3 * n, -np.inf).reshape(n, 3)
            gap = pmin[:, axis, None] - far
        else:
            far = _group_reduce(np.minimum, coord, g, 3 * n, np.inf).reshape(n, 3)
            gap = far - pmax[:, axis, None]
        dist[:, :, side] = np.where(np.isfinite(gap), gap, gap_default[:, axis, None])
    # relative heights on a polar grid centred at the lowest contact, turned so
    # that the highest point of the area in the cylinder is at azimuth 0
    yc = cyl.c
    rel_x, rel_y = cyl.x - lowest[:, 0][yc], cyl.y - lowest[:, 1][yc]
    yr = np.hypot(rel_x, rel_y)
    theta = np.arctan2(rel_y, rel_x)
    phase = np.zeros(n)
    if len(yc):
        # the highest pair per candidate, the last of them where several are as high
        at_top = np.flatnonzero(cyl.z == _group_reduce(np.maximum, cyl.z, yc, n, -np.inf)[yc])
        top = np.full(n, -1)
        np.maximum.at(top, yc[at_top], at_top)
        phase = np.where(top >= 0, theta[np.maximum(top, 0)], 0.0)
    wedge = 2 * np.pi / s.n_theta
    ia = np.floor(np.mod(theta - phase[yc] + 1e-9, 2 * np.pi) / wedge).astype(int) % s.n_theta
    ir = np.minimum((yr / radius[yc] * s.n_r).astype(int), s.n_r - 1)
    cells = s.n_r * s.n_theta
    relh = _group_reduce(np.maximum, (cyl.z - lowest[:, 2][yc]) / height[yc],
                         yc * cells + ir * s.n_theta + ia, n * cells, -np.inf)
    relh = np.where(np.isfinite(relh), relh, 0.0).reshape(n, cells)
    return np.concatenate([heights, dist.reshape(n, 12), relh], axis=1)


def _histogram_features(xyz, near, n, pmin, pmax, centroid, height, rho, s):
    """96 histogram features: object and area counts on an n_z x n_rho cylinder, and ratios.

    ``xyz`` is the placed object as one (n, n_o) array per coordinate; ``near``
    pairs area points with the candidates.
    """
    radius = rho * s.n_rho / (s.n_rho - 2)
    tall = height * s.n_z / (s.n_z - 2)
    zc = 0.5 * (pmin[:, 2] + pmax[:, 2])
    cells = s.n_z * s.n_rho

    def counts(x, y, z, groups):
        r = np.hypot(x - centroid[:, 0][groups], y - centroid[:, 1][groups]) / radius[groups]
        h = (z - zc[groups]) / tall[groups] + 0.5
        ok = (r <= 1.0 + 1e-9) & (h >= -1e-9) & (h <= 1.0 + 1e-9)
        r, h = r[ok], h[ok]
        # a point on a bin boundary belongs to the bin nearer the cylinder's
        # centre, so the object's own extremes fall in its n_z - 2 middle
        # layers and n_rho - 2 inner rings (the design of Fig. 7.3(d, e))
        ir = np.clip(np.ceil(r * s.n_rho - 1e-9).astype(np.int64) - 1, 0, s.n_rho - 1)
        iz = np.where(h < 0.5, np.floor(h * s.n_z + 1e-9), np.ceil(h * s.n_z - 1e-9) - 1)
        iz = np.clip(iz.astype(np.int64), 0, s.n_z - 1)
        return np.bincount(groups[ok] * cells + iz * s.n_rho + ir,
                           minlength=n * cells).reshape(n, cells)

    cand = np.repeat(np.arange(n), xyz.shape[2])
    h_obj = counts(*(a.ravel() for a in xyz), cand).astype(float)
    h_area = counts(near.x, near.y, near.z, near.c).astype(float)
    ratio = np.where(h_area > 0, np.minimum(h_obj / np.maximum(h_area, 1.0), s.max_ratio),
                     np.where(h_obj > 0, s.max_ratio, 0.0))
    return np.concatenate([h_obj, h_area, ratio], axis=1)
