"""Merging of flat neighbouring cells of an octree decomposition into larger convex parts.

:func:`placing_node.cloud_models.octree_parts` cuts an area's cloud into
top-level cells of ``max_cell`` metres and keeps a flat cell whole as one
convex part, so a large flat table becomes a slab per cell: 169 slabs of
8 cm for a 1 m table, on which a resting object touches 10-16 convex parts
at once, each a contact pair that the simulator solves at every step.
:func:`merge_flat_cells` joins such cells again, bottom-up over the same
grid, as a quadtree (an octree in 3-D) is collapsed: the cells whose integer
keys share ``key // 2`` form a block, blocks whose keys share ``key // 4``
the next, and so on.  A block becomes one part when

* every top-level cell in it that has a part is whole (no cell of it was
  split into octants) and every sub-block was merged: a block that holds a
  post, a rim or any other non-flat cell is never merged, and nor is any
  larger block around it;
* the union of the cells' own points is within ``flatness`` of one plane
  (thickness along its thinnest principal axis, the test a cell passes to
  stay whole), and
* the convex hull of the union stays close to the sub-blocks' own parts
  (:func:`departs_from_parts`, on a lattice of ``resolution`` in that
  plane).  In the plane it fills no gap: the area it adds holds no disc of
  radius over ``max_gap``.  The cells' hulls overlap by the octree's margin,
  so they already bridge gaps up to about twice the margin at a cell
  border; with ``max_gap`` equal to the margin the merge bridges none wider
  than those.  Two strips with a gap between them, the rails of a rack's
  floor, the notch of an L-shaped table or a hole stay apart, because the
  union's hull would cover the gap and no sub-block does.  Along the
  plane's normal it rises above (or sinks below) the parts it replaces by
  at most ``max_rise``: on a noisy cloud the hull of a whole region follows
  its highest points, which lie above most cells' own tops, so such a
  region stays in cells.

A failed block keeps its sub-blocks as they are.  The result depends only on
the points and the cells (blocks are visited in sorted key order), so the
same cloud always gives the same parts.

What it cannot do: it merges aligned blocks of 2 x 2 x 2 cells, level by
level, so a flat region that a block border cuts unevenly (an L, a table
beside a post) is left as several parts, a few per level, where greedy
rectangles might make fewer; and it merges only what is flat to within
``max_rise`` of its cells' own tops, so a cloud as noisy as the simulated
Kinect's (heights spread over about 10 mm) keeps most of its cells.
"""

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.spatial import ConvexHull, QhullError


@dataclass(frozen=True)
class FlatCell:
    """One whole (unsplit) top-level cell of an octree decomposition, with its convex part.

    Attributes
    ----------
    key : tuple of 3 int, the cell's integer grid index (>= 0)
    own : (k,) int, indices of the cloud's points inside the cell
    vertices : (v, 3) float, metres, the vertices of the cell's convex part
    """

    key: tuple
    own: np.ndarray
    vertices: np.ndarray


@dataclass(frozen=True)
class MergedGroup:
    """Cells that became one convex part.

    Attributes
    ----------
    keys : tuple of tuples of 3 int, the top-level cells merged, sorted
    vertices : (v, 3) float, metres, the vertices of the merged part: the convex hull of the
        cells' parts (a cell's own part if it was merged with none)
    """

    keys: tuple
    vertices: np.ndarray


def _thin_axis(points):
    """Thickness (metres) of ``points`` (k, 3) along their thinnest principal axis, and the principal
    axes (3, 3) as rows, thinnest last (as the rows of the SVD's ``vt``)."""
    centred = points - points.mean(axis=0)
    axes = np.linalg.eigh(centred.T @ centred)[1][:, ::-1].T
    return float(np.ptp(centred @ axes[2])), axes


def _hull(points):
    """Facet equations (f, d + 1) of the convex hull of ``points`` (k, d), or None if it spans nothing."""
    try:
        return ConvexHull(points).equations
    except QhullError:
        return None


def departs_from_parts(children, axes, resolution, max_gap, max_rise):
    """Whether the convex hull of the children's parts departs from what the parts themselves cover.

    In the frame of ``axes`` (the union's plane and its normal), on a lattice
    of ``resolution`` in the plane: (1) in the plane, the union's hull must
    not fill a gap between the parts: the area it adds must hold no disc of
    radius over ``max_gap`` (a gap between parts as wide as 2 r holds one of
    radius r; a shallow notch of a ragged outer edge, open to the outside,
    only one as wide as the notch); (2) along the normal, wherever a part
    covers a lattice point, the union's hull must not rise above the highest
    part there, nor sink below the lowest, by more than ``max_rise`` (on a
    noisy cloud the union's top would follow the highest points of the whole
    region instead of those of each cell).

    Parameters
    ----------
    children : list of (v_i, 3) float arrays, metres, the vertices of each child's convex part
    axes : (3, 3) float, orthonormal rows: two in-plane axes, then the plane's normal
    resolution : float, metres, lattice spacing of the test
    max_gap, max_rise : float, metres

    Returns
    -------
    bool, True if the union's hull departs by more than ``max_gap`` or ``max_rise`` (or spans no
    volume)
    """
    local = [v @ axes.T for v in children]
    union = np.concatenate(local)
    hull = _hull(union)
    if hull is None:
        return True
    lo = union[:, :2].min(axis=0)
    shape = np.floor((union[:, :2].max(axis=0) - lo) / resolution).astype(int) + 1
    grid = [lo[d] + resolution * np.arange(shape[d]) for d in (0, 1)]
    eps = 1e-9

    def heights(eq, i0, i1, j0, j1):
        """Top and bottom (metres along the normal) of the 3-D hull of facets ``eq`` over the
        lattice points [i0:i1, j0:j1], two (i1 - i0, j1 - j0) arrays; top < bottom off the hull."""
        x, y = grid[0][i0:i1, None], grid[1][None, j0:j1]
        top, bottom = np.full((i1 - i0, j1 - j0), np.inf), np.full((i1 - i0, j1 - j0), -np.inf)
        for a, b, c, d in eq:  # a x + b y + c w + d <= 0 inside
            if c > eps:
                top = np.minimum(top, -(a * x + b * y + d) / c)
            elif c < -eps:
                bottom = np.maximum(bottom, -(a * x + b * y + d) / c)
            else:  # a side parallel to the normal bounds the hull's shadow in the plane
                top = np.where(a * x + b * y + d > eps, -np.inf, top)
        return top, bottom

    u_top, u_bottom = heights(hull, 0, shape[0], 0, shape[1])
    covered = np.zeros(shape, dtype=bool)
    top, bottom = np.full(shape, -np.inf), np.full(shape, np.inf)
    for p in local:
        eq = _hull(p)
        if eq is None:  # a part of no volume covers no area; the gap test judges its strip
            continue
        i0, j0 = np.maximum(np.floor((p[:, :2].min(axis=0) - lo) / resolution).astype(int), 0)
        i1, j1 = np.minimum(np.ceil((p[:, :2].max(axis=0) - lo) / resolution).astype(int) + 1, shape)
        p_top, p_bottom = heights(eq, i0, i1, j0, j1)
        mask = p_top >= p_bottom
        covered[i0:i1, j0:j1] |= mask
        top[i0:i1, j0:j1] = np.where(mask, np.maximum(top[i0:i1, j0:j1], p_top), top[i0:i1, j0:j1])
        bottom[i0:i1, j0:j1] = np.where(mask, np.minimum(bottom[i0:i1, j0:j1], p_bottom), bottom[i0:i1, j0:j1])
    gaps = (u_top >= u_bottom) & ~covered
    if gaps.any() and distance_transform_edt(gaps, sampling=resolution).max() > max_gap:
        return True
    return bool(np.any((u_top[covered] - top[covered] > max_rise) | (bottom[covered] - u_bottom[covered] > max_rise)))


def merge_flat_cells(points, cells, blocked, flatness, max_gap, max_rise, resolution):
    """Merge whole flat top-level cells of an octree into larger flat convex parts, bottom-up.

    See the module docstring for the rule.  A merged part is the convex hull
    of the merged cells' parts.

    Parameters
    ----------
    points : (n, 3) float, metres, the cloud the cells index
    cells : list of FlatCell, the whole top-level cells that made a part (distinct keys)
    blocked : iterable of tuples of 3 int, keys of the top-level cells that were split into
        octants: no block that holds one is merged
    flatness : float, metres, largest thickness of a merged union of own points
    max_gap, max_rise : float, metres, see :func:`departs_from_parts`
    resolution : float, metres, lattice spacing of :func:`departs_from_parts` (> 0)

    Returns
    -------
    list of MergedGroup, one per resulting part (an unmerged cell is a group of one), in the order
    of the first cell of each group in ``cells``
    """
    if not resolution > 0 or min(max_gap, max_rise, flatness) < 0:
        raise ValueError(f'resolution, max_gap, max_rise, flatness: expected > 0, >= 0, >= 0 and >= 0 '
                         f'metres, got {resolution}, {max_gap}, {max_rise}, {flatness}')
    order = {c.key: i for i, c in enumerate(cells)}
    if len(order) != len(cells):
        raise ValueError('cells: expected distinct keys')
    # a unit is (keys, own, vertices); units and blocked blocks are indexed by their block key at
    # the current level, which halves at each pass: the loop ends when one unit is left (after at
    # most log2 of the largest key passes)
    units = {c.key: ((c.key,), c.own, c.vertices) for c in cells}
    blocked = {tuple(int(v) for v in k) for k in blocked}
    done = []
    while len(units) > 1:
        parents = {}
        for key in sorted(units):
            parents.setdefault(tuple(v >> 1 for v in key), []).append(units[key])
        blocked = {tuple(v >> 1 for v in k) for k in blocked}
        units = {}
        for parent, group in parents.items():
            merged = None if parent in blocked else group[0] if len(group) == 1 else \
                _merge(points, group, flatness, max_gap, max_rise, resolution)
            if merged is None:
                done.extend(group)
                blocked.add(parent)
            else:
                units[parent] = merged
    done.extend(units.values())
    groups = [MergedGroup(tuple(sorted(keys)), vertices) for keys, _, vertices in done]
    return sorted(groups, key=lambda g: min(order[k] for k in g.keys))


def _merge(points, group, flatness, max_gap, max_rise, resolution):
    """The union unit of ``group`` (units of :func:`merge_flat_cells`), or None if it is not flat or its
    hull departs from the group's parts."""
    own = np.concatenate([u[1] for u in group])
    thickness, axes = _thin_axis(points[own])
    children = [u[2] for u in group]
    if thickness > flatness or departs_from_parts(children, axes, resolution, max_gap, max_rise):
        return None
    union = np.concatenate(children)
    return sum((u[0] for u in group), ()), own, union[ConvexHull(union).vertices]
