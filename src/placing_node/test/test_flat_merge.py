"""Merging flat neighbouring octree cells of an area's collision model (flat_merge.py, cloud_models.py)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from placing_node import catalog
from placing_node.cloud_models import CloudModelSettings, CloudStabilityChecker, area_model_from_cloud
from placing_node.dataset import perceive
from placing_node.evaluation.benchmark import box_cloud, large_table
from placing_node.flat_merge import FlatCell, departs_from_parts, merge_flat_cells

MERGED = CloudModelSettings()
UNMERGED = CloudModelSettings(area_merge=False)


def _grid(x_range, y_range, step=0.005, z=0.0):
    """A flat grid of points (n, 3), metres, over [x0, x1] x [y0, y1] at height z."""
    gx = np.arange(x_range[0], x_range[1] + 1e-9, step)
    gy = np.arange(y_range[0], y_range[1] + 1e-9, step)
    xx, yy = np.meshgrid(gx, gy)
    return np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, z)])


def _covered(parts, points, tolerance=1e-9):
    """Whether each of ``points`` (k, 3) lies inside some convex part, (k,) bool."""
    out = np.zeros(len(points), dtype=bool)
    for p in parts:
        eq = ConvexHull(p).equations
        out |= np.all(points @ eq[:, :3].T + eq[:, 3] <= tolerance, axis=1)
    return out


def test_merging_is_the_default_and_can_be_turned_off():
    assert MERGED.area_merge is True and UNMERGED.area_merge is False
    assert MERGED.area_merge_rise == 0.001


def test_a_flat_1_m_table_becomes_a_handful_of_parts_covering_it():
    table = large_table()
    unmerged = area_model_from_cloud(table, UNMERGED)
    merged = area_model_from_cloud(table, MERGED)
    assert len(unmerged.parts) == 169
    assert 1 <= len(merged.parts) <= 4
    np.testing.assert_allclose(merged.bounds[0], unmerged.bounds[0], atol=1e-9)
    np.testing.assert_allclose(merged.bounds[1], unmerged.bounds[1], atol=1e-9)
    # the slab is the unmerged slabs' thickness about the plane: 4 mm, top 2 mm above the points
    np.testing.assert_allclose([p[:, 2].max() for p in merged.parts], 0.002, atol=1e-9)
    # every table point is inside the merged model
    assert _covered(merged.parts, table[::37]).all()


def test_the_same_cloud_gives_the_same_parts():
    table = large_table(side=81)
    a, b = (area_model_from_cloud(table, MERGED) for _ in range(2))
    assert len(a.parts) == len(b.parts)
    assert all(np.array_equal(p, q) for p, q in zip(a.parts, b.parts))


def test_two_strips_with_a_gap_are_not_merged_across_it():
    # strips x in [0, 0.155] and [0.24, 0.4]: the 8 cm cell [0.16, 0.24) between them is empty
    strips = np.concatenate([_grid((0.0, 0.155), (0.0, 0.4)), _grid((0.24, 0.4), (0.0, 0.4))])
    merged = area_model_from_cloud(strips, MERGED)
    unmerged = area_model_from_cloud(strips, UNMERGED)
    assert len(merged.parts) < len(unmerged.parts)  # each strip is merged along itself
    gap = _grid((0.17, 0.23), (0.0, 0.4), step=0.01)
    assert not _covered(merged.parts, gap).any()
    assert _covered(merged.parts, strips[::13]).all()


def test_an_l_shaped_table_keeps_its_notch_empty():
    square = _grid((0.0, 0.4), (0.0, 0.4))
    l_shape = square[~((square[:, 0] > 0.157) & (square[:, 1] > 0.157))]  # the notch: the cells from 0.16 on
    merged = area_model_from_cloud(l_shape, MERGED)
    unmerged = area_model_from_cloud(l_shape, UNMERGED)
    assert len(merged.parts) < len(unmerged.parts)
    notch = _grid((0.175, 0.4), (0.175, 0.4), step=0.01)
    assert not _covered(merged.parts, notch).any()
    # the merge covers no point of the plane farther than area_margin (6 mm) from the unmerged
    # model (it may add slivers narrower than twice that, here along the notch's edges)
    plane = _grid((-0.01, 0.41), (-0.01, 0.41), step=0.0025)
    added = _covered(merged.parts, plane) & ~_covered(unmerged.parts, plane)
    assert added.any() and not (added & ~_covered(unmerged.parts, plane, tolerance=MERGED.area_margin)).any()


def test_a_rack_like_cloud_keeps_its_posts():
    base = _grid((-0.2, 0.2), (-0.15, 0.15))
    xs, ys = np.linspace(-0.15, 0.15, 4), (0.1,)  # a row of posts near one side
    heights = np.arange(0.005, 0.1, 0.005)
    ring = 0.004 * np.column_stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)])
    posts = np.concatenate([np.column_stack([np.tile(ring + (x, y), (len(heights), 1)),
                                             np.repeat(heights, len(ring))]) for x in xs for y in ys])
    rack = np.concatenate([base, posts])
    merged = area_model_from_cloud(rack, MERGED)
    # each post is modelled up to its top, and the space between posts above the base stays free
    tops = np.array([[x, y, 0.09] for x in xs for y in ys])
    assert _covered(merged.parts, tops, tolerance=0.002).all()
    between = np.array([[x, 0.1, h] for x in (-0.1, 0.0, 0.1) for h in (0.03, 0.06, 0.09)])
    assert not _covered(merged.parts, between).any()
    # the merge keeps all the unmerged model holds of the base, with fewer parts
    unmerged = area_model_from_cloud(rack, UNMERGED)
    assert len(merged.parts) < len(unmerged.parts)
    probe = base[::7] + (0.0, 0.0, 0.001)
    assert not (_covered(unmerged.parts, probe) & ~_covered(merged.parts, probe)).any()


def test_departs_from_parts_tells_touching_flat_parts_from_separated_or_uneven_ones():
    def slab(x0, x1, z=0.0):
        return np.array([[x, y, z + dz] for x in (x0, x1) for y in (0.0, 0.1) for dz in (0.0, 0.004)])

    frame = np.eye(3)  # the plane z = const, its normal +z

    def departs(children, max_rise=0.001):
        return departs_from_parts(children, frame, 0.005, 0.006, max_rise)

    assert not departs([slab(0.0, 0.1), slab(0.095, 0.2)])  # overlapping
    assert not departs([slab(0.0, 0.1), slab(0.11, 0.2)])  # 1 cm apart: as the margins bridge
    assert departs([slab(0.0, 0.1), slab(0.13, 0.2)])  # 3 cm apart
    # an L of three squares: the hull of the union covers the missing fourth
    assert departs([slab(0.0, 0.1), slab(0.1, 0.2), slab(0.0, 0.1) + (0.0, 0.1, 0.0)])
    # a step of 2 mm: the union's hull rises 2 mm above the lower slab
    assert departs([slab(0.0, 0.1), slab(0.095, 0.2, z=0.002)])
    assert not departs([slab(0.0, 0.1), slab(0.095, 0.2, z=0.002)], max_rise=0.003)


def test_merge_flat_cells_refuses_bad_settings_and_keeps_blocked_blocks():
    points = _grid((0.0, 0.155), (0.0, 0.075))
    cells = []
    for i in range(2):
        own = np.flatnonzero((points[:, 0] >= 0.08 * i) & (points[:, 0] < 0.08 * (i + 1)))
        p = points[own]
        cells.append(FlatCell((i, 0, 0), own, np.concatenate([p + (0, 0, 0.002), p - (0, 0, 0.002)])))
    merged = merge_flat_cells(points, cells, (), 0.012, 0.006, 0.001, 0.005)
    assert [g.keys for g in merged] == [((0, 0, 0), (1, 0, 0))]
    np.testing.assert_allclose(merged[0].vertices.min(axis=0), (0.0, 0.0, -0.002), atol=1e-12)
    np.testing.assert_allclose(merged[0].vertices.max(axis=0), (0.155, 0.075, 0.002), atol=1e-12)
    kept = merge_flat_cells(points, cells, [(1, 1, 0)], 0.012, 0.006, 0.001, 0.005)  # a split cell in the block
    assert [g.keys for g in kept] == [((0, 0, 0),), ((1, 0, 0),)]
    with pytest.raises(ValueError, match='resolution'):
        merge_flat_cells(points, cells, (), 0.012, 0.006, 0.001, 0.0)
    with pytest.raises(ValueError, match='max_rise'):
        merge_flat_cells(points, cells, (), 0.012, 0.006, -0.001, 0.005)
    with pytest.raises(ValueError, match='distinct keys'):
        merge_flat_cells(points, cells + cells[:1], (), 0.012, 0.006, 0.001, 0.005)


DROP = 0.0075  # the lowest point 7.5 mm above the table points: 5.5 mm above the model's top


def test_on_the_merged_1_m_table_flat_placements_stay_and_unstable_ones_fall():
    table = large_table()
    rng = np.random.default_rng(0)
    plate = perceive(catalog.build_object('plate'), rng)
    box = box_cloud(rng)
    on_rim = Rotation.from_euler('x', np.pi / 2).as_matrix()
    on_edge = Rotation.from_euler('y', np.pi / 4).as_matrix()  # the box on one edge, 45 degrees
    for cloud, unstable in ((plate, on_rim), (box, on_edge)):
        cloud = cloud - cloud.mean(axis=0)
        rots = np.stack([np.eye(3), unstable])
        starts = np.stack([(0.1, -0.2, DROP - (cloud @ r.T)[:, 2].min()) for r in rots])
        with CloudStabilityChecker(cloud, table, MERGED) as checker:
            assert len(checker.area_model.parts) <= 4
            stable, colliding = checker.check(rots, starts)
            assert not colliding.any()
            assert stable.tolist() == [True, False]
            sunk = starts[:1] - (0.0, 0.0, 0.01)
            assert checker.colliding(rots[:1], sunk).tolist() == [True]



def test_a_tilted_plane_is_merged_across_layers_and_a_noisy_one_is_not():
    plane = _grid((0.0, 0.4), (0.0, 0.4))
    tilted = plane + np.outer(plane[:, 0], (0.0, 0.0, 0.3))  # rises 12 cm: it crosses two layers of 8 cm cells
    merged, unmerged = (area_model_from_cloud(tilted, s) for s in (MERGED, UNMERGED))
    assert len(merged.parts) <= 4 < len(unmerged.parts)
    assert _covered(merged.parts, tilted[::17]).all()
    # heights spread by sensor noise (a few mm): a merged hull would follow the highest points of a
    # whole region; area_merge_rise keeps the merged top within 1 mm of the cells' tops
    noisy = plane + np.outer(np.random.default_rng(0).normal(0.0, 0.0015, len(plane)), (0.0, 0.0, 1.0))
    merged, unmerged, loose = (area_model_from_cloud(noisy, s) for s in
                               (MERGED, UNMERGED, CloudModelSettings(area_merge_rise=np.inf)))
    probe = _grid((0.005, 0.395), (0.005, 0.395), step=0.0025)[:, :2]
    cells_top = _top(unmerged.parts, probe)
    assert np.all(_top(merged.parts, probe) <= cells_top + 0.001 + 1e-9)
    assert len(loose.parts) < len(merged.parts) and np.max(_top(loose.parts, probe) - cells_top) > 0.001


def _top(parts, xy):
    """The highest point (metres) of the convex parts above each of ``xy`` (k, 2); -inf where none is."""
    top = np.full(len(xy), -np.inf)
    for p in parts:
        eq = ConvexHull(p).equations
        up, down, side = eq[:, 2] > 1e-9, eq[:, 2] < -1e-9, np.abs(eq[:, 2]) <= 1e-9
        h = -(xy @ eq[:, :2].T + eq[:, 3]) / np.where(side, 1.0, eq[:, 2])
        hi, lo = np.where(up, h, np.inf).min(axis=1), np.where(down, h, -np.inf).max(axis=1)
        inside = (hi >= lo) & np.all(xy @ eq[side, :2].T + eq[side, 3] <= 1e-9, axis=1)
        top = np.where(inside, np.maximum(top, hi), top)
    return top
