"""Region growing on a neighbourhood graph: the core of :mod:`.region_growing`.

Nodes are points (or grid nodes, or voxels); edges are neighbour pairs that
pass the Euclidean continuity test, with the cosine of their normal angle.
The sequential algorithm of Rabbani et al. (2006) becomes connected
components over the smooth edges between seedable nodes, followed by
vectorised attachment steps (see :func:`grow_regions`).
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

UNLABELLED = -1


def _norm3(dx, dy, dz):
    return np.sqrt(dx * dx + dy * dy + dz * dz)


def _grow_pass(seedable, i, j, dot, smooth):
    """One pass of region growing: components of seedable nodes, then attachment."""
    m = len(seedable)
    labels = np.full(m, UNLABELLED, dtype=np.int64)
    si, sj = seedable[i], seedable[j]
    both = si & sj & smooth
    graph = coo_matrix((np.ones(int(both.sum()), dtype=np.int8), (i[both], j[both])), shape=(m, m))
    _, comp = connected_components(graph, directed=False)
    labels[seedable] = comp[seedable]
    # Attach each high-curvature node to its most parallel seedable neighbour.
    one = (si ^ sj) & smooth
    node = np.where(si[one], j[one], i[one])
    via = np.where(si[one], i[one], j[one])
    _assign_best(labels, node, labels[via], dot[one])
    return labels


def _assign_best(labels, node, label, score):
    """labels[node] = the label of the highest-scoring candidate of each node."""
    if len(node) == 0:
        return
    order = np.lexsort((-np.nan_to_num(score, nan=-2.0), node))
    node, label = node[order], label[order]
    first = np.ones(len(node), dtype=bool)
    first[1:] = node[1:] != node[:-1]
    labels[node[first]] = label[first]


def _dissolve_small(labels, min_nodes):
    if min_nodes <= 1:
        return
    ok = labels >= 0
    if not np.any(ok):
        return
    sizes = np.bincount(labels[ok])
    small = np.zeros(len(labels), dtype=bool)
    small[ok] = sizes[labels[ok]] < min_nodes
    labels[small] = UNLABELLED


def grow_regions(seedable, i, j, dot, smooth, *, relaxed_seedable=None, relaxed_smooth=None,
                 min_region_nodes=0, absorb_rounds=0, cluster_remainder=False):
    """Region growing on a graph of continuous neighbour pairs (Rabbani et al. 2006).

    Parameters
    ----------
    seedable : (m,) bool
        Nodes with a defined normal and curvature below the threshold: they
        seed regions and propagate growth.
    i, j : (e,) int
        Undirected neighbour pairs that pass the Euclidean continuity test.
    dot : (e,) float
        Cosine of the angle between the normals of each pair (NaN where a
        normal is undefined); ranks the regions a high-curvature node could
        join.
    smooth : (e,) bool
        Pairs that also pass the normal-angle test.
    relaxed_seedable, relaxed_smooth : (m,) bool and (e,) bool, optional
        A second pass over the nodes the first left unlabelled (after
        regions of fewer than ``min_region_nodes`` are dissolved), with
        looser curvature and angle tests: small curved objects (a mug seen
        at 2 m has about 13 degrees between neighbouring grid normals and
        grows only slivers in the first pass) become regions of their own,
        while the narrow, very curved bands along creases stay out.
    min_region_nodes : int
        Regions of fewer nodes are dissolved before the relaxed pass and the
        remainder clustering.
    absorb_rounds : int
        Then let regions take this many rings of the unlabelled nodes
        continuous with them (the band of high-curvature points along
        creases and depth edges, whose normals are unreliable), each ring
        taking the region of its most parallel labelled neighbour.
    cluster_remainder : bool
        Finally give the nodes still unlabelled the ids of their connected
        components under continuity alone, instead of -1.

    Returns
    -------
    (m,) int64
        Region id per node (not consecutive), -1 unlabelled.
    """
    m = len(seedable)
    if m == 0:
        return np.full(0, UNLABELLED, dtype=np.int64)
    labels = _grow_pass(seedable, i, j, dot, smooth)
    if relaxed_seedable is not None:
        _dissolve_small(labels, min_region_nodes)
        free = labels < 0
        # Nodes touching a first-pass region are its disturbed border (their
        # windows straddle the crease); they are left to the absorption step,
        # so that the relaxed regions do not bridge into the first ones.
        touch = free[i] ^ free[j]
        border = np.zeros(m, dtype=bool)
        border[i[touch & free[i]]] = True
        border[j[touch & free[j]]] = True
        free &= ~border
        second = _grow_pass(relaxed_seedable & free, i, j, dot,
                            relaxed_smooth & free[i] & free[j])
        took = second >= 0
        labels[took] = m + second[took]
    for _ in range(absorb_rounds):
        lab_i, lab_j = labels[i], labels[j]
        edge = (lab_i >= 0) ^ (lab_j >= 0)
        if not np.any(edge):
            break
        node = np.where(lab_i[edge] >= 0, j[edge], i[edge])
        src = np.where(lab_i[edge] >= 0, lab_i[edge], lab_j[edge])
        _assign_best(labels, node, src, dot[edge])
    if cluster_remainder:
        _dissolve_small(labels, min_region_nodes)
        free = labels < 0
        rest = free[i] & free[j]
        graph = coo_matrix((np.ones(int(rest.sum()), dtype=np.int8), (i[rest], j[rest])),
                           shape=(m, m))
        _, comp = connected_components(graph, directed=False)
        # Only nodes with at least one continuous neighbour: isolated points
        # (invalid pixels among them) stay unlabelled.
        linked = np.zeros(m, dtype=bool)
        linked[i[rest]] = True
        linked[j[rest]] = True
        labels[linked] = 2 * m + comp[linked]
    return labels


def continuous_pairs(points, normals, i, j, *, distance_threshold_m,
                     distance_threshold_quadratic, viewpoint):
    """Keep the neighbour pairs that pass the Euclidean continuity test.

    Parameters
    ----------
    points, normals : (m, 3) float64
        Positions (metres) and unit normals (NaN where undefined).
    i, j : (e,) int
        Candidate neighbour pairs.
    distance_threshold_m, distance_threshold_quadratic : float
        Continuity: ``|p_i - p_j| <= d0 + d2 * r**2``, r the mean range.
    viewpoint : (3,) float64, metres

    Returns
    -------
    i, j, dot : (e',) arrays
        The continuous pairs and the cosine of their normal angle.
    """
    pi, pj = points[i], points[j]
    gap = _norm3(*(pi[:, a] - pj[:, a] for a in range(3)))
    r = 0.5 * (_norm3(*(pi[:, a] - viewpoint[a] for a in range(3)))
               + _norm3(*(pj[:, a] - viewpoint[a] for a in range(3))))
    with np.errstate(invalid='ignore'):
        ok = gap <= distance_threshold_m + distance_threshold_quadratic * r * r
    i, j = i[ok], j[ok]
    ni, nj = normals[i], normals[j]
    dot = ni[:, 0] * nj[:, 0] + ni[:, 1] * nj[:, 1] + ni[:, 2] * nj[:, 2]
    return i, j, dot


def _grid_continuous_pairs(grid, normals, *, distance_threshold_m, distance_threshold_quadratic,
                           viewpoint):
    """Continuous 4-neighbour pairs of an (h, w) grid, by slicing instead of gathering."""
    h, w = grid.shape[:2]
    idx = np.arange(h * w).reshape(h, w)
    rx, ry, rz = (grid[..., a] - viewpoint[a] for a in range(3))
    rng = _norm3(rx, ry, rz)
    out_i, out_j, out_dot = [], [], []
    for a_sl, b_sl in (((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
                       ((slice(None, -1), slice(None)), (slice(1, None), slice(None)))):
        pa, pb = grid[a_sl], grid[b_sl]
        gap = _norm3(*(pa[..., c] - pb[..., c] for c in range(3)))
        r = 0.5 * (rng[a_sl] + rng[b_sl])
        with np.errstate(invalid='ignore'):
            ok = gap <= distance_threshold_m + distance_threshold_quadratic * r * r
        na, nb = normals[a_sl][ok], normals[b_sl][ok]
        out_i.append(idx[a_sl][ok])
        out_j.append(idx[b_sl][ok])
        out_dot.append(na[:, 0] * nb[:, 0] + na[:, 1] * nb[:, 1] + na[:, 2] * nb[:, 2])
    return np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_dot)


def relabel_by_size(labels, min_size, max_size):
    """Drop regions outside [min_size, max_size] points and renumber from 0.

    Parameters
    ----------
    labels : (n,) int
        Region ids, any non-negative ints; negative means unlabelled.
    min_size, max_size : int
        Size limits, points.

    Returns
    -------
    labels : (n,) int64
        Consecutive ids in order of each region's first point (so the result
        is deterministic); -1 for unlabelled and dropped points.
    n_regions : int
    """
    labels = np.asarray(labels)
    out = np.full(labels.shape, UNLABELLED, dtype=np.int64)
    ok = labels >= 0
    if not np.any(ok):
        return out, 0
    where = np.flatnonzero(ok)
    ids = labels[where]
    top = int(ids.max())
    if top > 4 * len(ids) + 1024:
        # Sparse ids: compact them first (rare; region ids are node indices).
        _, ids = np.unique(ids, return_inverse=True)
        top = int(ids.max())
    counts = np.bincount(ids, minlength=top + 1)
    first = np.full(top + 1, len(labels), dtype=np.int64)
    np.minimum.at(first, ids, where)
    keep = (counts >= min_size) & (counts <= max_size)
    kept = np.flatnonzero(keep)
    order = np.argsort(first[kept], kind='stable')
    new_id = np.full(top + 1, UNLABELLED, dtype=np.int64)
    new_id[kept[order]] = np.arange(len(kept))
    out[where] = new_id[ids]
    return out, len(kept)
