"""Features of Sec. 7.4.1 on hand-built configurations, computed by hand, and their invariances."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from placing_node import features
from placing_node.candidates import ColumnIndex
from placing_node.clouds import PlacingInputError
from placing_node.features import (CAGING, CONTACT, HISTOGRAM, FeatureSettings, feature_names,
                                   placement_features)

# no resampling of the hand-built clouds
EXACT = FeatureSettings(contact_fraction=1.0, area_voxel=0.0)


def _grid(half, step, z):
    g = np.arange(-half, half + 1e-9, step)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, z)])


def _slab():
    """A 3.9 x 3.9 x 2 cm slab: 5 x 5 points on its bottom and top faces, object frame."""
    return np.concatenate([_grid(0.0195, 0.00975, -0.01), _grid(0.0195, 0.00975, 0.01)])


def _on_floor(settings=EXACT):
    floor = _grid(0.1, 0.01, 0.0)
    return placement_features(_slab(), floor, np.eye(3)[None], np.array([[0.0, 0.0, 0.015]]), settings)[0]


def test_there_are_145_named_features():
    assert FeatureSettings().n_features == 145 == len(feature_names())
    assert CONTACT.stop - CONTACT.start == 12 and CAGING.stop - CAGING.start == 37
    assert HISTOGRAM.stop - HISTOGRAM.start == 96
    f = _on_floor()
    assert f.shape == (145,)


def test_supporting_contact_features_by_hand():
    f = _on_floor()[CONTACT]
    # the 16 floor points under the 4 x 4 one-centimetre cells of the footprint,
    # x, y in {-1, 0, 1, 2} cm, all 5 mm below the slab
    assert f[0] == pytest.approx(0.005)                   # falling distance
    assert f[1] == pytest.approx(2 * 1.25e-4)             # variance in x-y: 2 x mean((-1.5,-.5,.5,1.5)^2) cm^2
    assert f[2] == pytest.approx(0.0, abs=1e-15)          # variance in z
    np.testing.assert_allclose(f[3:6], [1.25e-4, 1.25e-4, 0.0], atol=1e-15)  # eigenvalues
    assert f[6] == pytest.approx(1.0)                     # eig2 / eig1
    assert f[7] == pytest.approx(0.0, abs=1e-9)           # eig3 / eig2
    assert f[8] == pytest.approx(0.01)                    # centroid (0, 0) to the hull [-1, 2]^2 cm
    assert f[9] == pytest.approx(0.03 ** 2 / 0.039 ** 2)  # hull areas
    assert f[10] == pytest.approx(1.0) and f[11] == pytest.approx(0.0)  # all above, none below


def test_caging_features_by_hand():
    f = _on_floor()[CAGING]
    # cage box: half sizes 0.8 x (3.9, 3.9, 2) cm around (0, 0, 1.5) cm; its bottom is at -1 mm
    np.testing.assert_allclose(f[:9], 0.001, atol=1e-12)  # floor points in all 9 regions
    dist = f[9:21].reshape(3, 4)
    np.testing.assert_allclose(dist[0], 0.03 - 0.0195, atol=1e-12)  # bottom level: floor at +-3 cm
    np.testing.assert_allclose(dist[1:], 0.3 * 0.039, atol=1e-12)   # empty levels: gap to the cage wall
    np.testing.assert_allclose(f[21:], 0.0, atol=1e-12)             # flat floor: relative heights 0


def test_histogram_features_by_hand():
    f = _on_floor()[HISTOGRAM]
    obj, area, ratio = f[:32].reshape(4, 8), f[32:64].reshape(4, 8), f[64:].reshape(4, 8)
    # cylinder: radius 4/3 x 1.95 sqrt(2) cm, height 4 cm from -0.5 cm; rings of r * 8 / R
    ring = [1, 0, 8, 0, 12, 4, 0, 0]  # 5 x 5 face points: r = 0, .975, 1.38, 1.95, 2.18, 2.76 cm
    np.testing.assert_array_equal(obj, [[0] * 8, ring, ring, [0] * 8])
    # floor points within 3.68 cm, at r = 0, 1, 1.41, 2, 2.24, 2.83, 3, 3.16, 3.61 cm
    np.testing.assert_array_equal(area, [[1, 0, 4, 4, 12, 0, 16, 8], [0] * 8, [0] * 8, [0] * 8])
    np.testing.assert_array_equal(ratio, [[0] * 8, [10, 0, 10, 0, 10, 10, 0, 0],
                                          [10, 0, 10, 0, 10, 10, 0, 0], [0] * 8])


def test_the_closest_five_percent_give_the_falling_distance():
    floor = _grid(0.1, 0.01, 0.0)
    bump = np.array([[0.005, 0.005, 0.003]])
    area = np.concatenate([floor, bump])
    f = placement_features(_slab(), area, np.eye(3)[None], np.array([[0.0, 0.0, 0.015]]),
                           FeatureSettings(area_voxel=0.0))[0]
    assert f[0] == pytest.approx(0.002)
    # 17 points under the slab: k = max(3, ceil(0.05 * 17)) = 3 contacts, the bump among them
    assert f[2] > 0.0


def test_relative_heights_align_with_the_highest_point():
    floor = _grid(0.1, 0.01, 0.0)
    post = np.array([[0.025, 0.004, z] for z in (0.01, 0.02, 0.03)])
    area = np.concatenate([floor, post])
    f = placement_features(_slab(), area, np.eye(3)[None], np.array([[0.0, 0.0, 0.015]]), EXACT)[0]
    rel = f[CAGING][21:].reshape(4, 4)
    # the post top (3 cm above the contacts) over the slab height (2 cm), in azimuth cell 0
    assert rel.max() == pytest.approx(0.03 / 0.02)
    assert np.argmax(rel) % 4 == 0


def _scene():
    rng = np.random.default_rng(4)
    a = rng.uniform(0, 2 * np.pi, 300)
    h = rng.uniform(-0.04, 0.04, 300)
    mug = np.column_stack([0.03 * np.cos(a), 0.03 * np.sin(a), h]) + rng.normal(0, 0.001, (300, 3))
    floor = np.column_stack([rng.uniform(-0.15, 0.15, (1500, 2)), rng.normal(0, 0.001, 1500)])
    b = rng.uniform(0, 2 * np.pi, 400)
    wall = np.column_stack([0.05 * np.cos(b) + 0.02, 0.05 * np.sin(b), rng.uniform(0, 0.06, 400)])
    area = np.concatenate([floor, wall])
    rot = Rotation.from_euler('xz', [[0.0, 0.2], [0.05, 1.0], [0.0, 0.4], [0.1, 2.0]]).as_matrix()
    trans = np.array([[0.02, 0.0, 0.045], [0.01, 0.01, 0.046], [0.0, 0.02, 0.043], [-0.03, 0.0, 0.05]])
    return mug, area, rot, trans


def test_features_are_invariant_under_translation():
    mug, area, rot, trans = _scene()
    f0 = placement_features(mug, area, rot, trans)
    v = np.array([1.234, -5.678, 0.9])
    f1 = placement_features(mug, area + v, rot, trans + v)
    np.testing.assert_allclose(f1, f0, rtol=1e-6, atol=1e-9)


def test_stability_features_are_invariant_under_rotation_about_z():
    mug, area, rot, trans = _scene()
    settings = FeatureSettings(area_voxel=0.0)
    f0 = placement_features(mug, area, rot, trans, settings)
    for angle in (np.pi / 2, 0.7):
        rz = Rotation.from_euler('z', angle).as_matrix()
        f1 = placement_features(mug, area @ rz.T, rz @ rot, trans @ rz.T, settings)
        # histogram: exact
        np.testing.assert_allclose(f1[:, HISTOGRAM], f0[:, HISTOGRAM], atol=1e-9)
        # supporting contacts and relative heights: up to the 1 cm contact grid
        np.testing.assert_allclose(f1[:, 0], f0[:, 0], atol=3e-3)
        np.testing.assert_allclose(f1[:, 8], f0[:, 8], atol=0.01)
        np.testing.assert_allclose(f1[:, 10:12], f0[:, 10:12], atol=0.1)  # 5 mm columns, sparse floor
        np.testing.assert_allclose(f1[:, 33:49].max(axis=1), f0[:, 33:49].max(axis=1), atol=0.15)


def test_features_are_seed_free_and_repeatable():
    mug, area, rot, trans = _scene()
    np.testing.assert_array_equal(placement_features(mug, area, rot, trans),
                                  placement_features(mug, area, rot, trans))


@pytest.mark.parametrize('rot, trans, match', [
    (np.eye(3), np.zeros((1, 3)), 'rotations'),
    (np.eye(3)[None], np.zeros((2, 3)), 'translations'),
    (np.eye(3)[None], np.full((1, 3), np.nan), 'NaN'),
])
def test_bad_poses_raise(rot, trans, match):
    mug, area, _, _ = _scene()
    with pytest.raises(ValueError, match=match):
        placement_features(mug, area, rot, trans)


@pytest.mark.parametrize('cloud', [np.zeros((0, 3)), np.full((5, 3), np.nan), np.ones((1, 3)),
                                   np.outer(np.linspace(0, 1, 20), (1.0, 0.0, 0.0))])
def test_bad_clouds_raise(cloud):
    mug, area, rot, trans = _scene()
    with pytest.raises(PlacingInputError):
        placement_features(cloud, area, rot, trans)
    with pytest.raises(PlacingInputError):
        placement_features(mug, cloud, rot, trans)


def test_a_candidate_far_from_the_area_gets_finite_defaults():
    f = placement_features(_slab(), _grid(0.1, 0.01, 0.0), np.eye(3)[None],
                           np.array([[100.0, 0.0, 0.015]]), EXACT)[0]
    assert np.all(np.isfinite(f))
    assert f[0] == pytest.approx(FeatureSettings().no_contact_distance)  # no support below
    assert f[10] == 0.0 and f[32 + 49:64 + 49].sum() == 0.0  # nothing of the area around it


def test_ties_in_the_falling_distance_go_to_the_earlier_area_points():
    # the 16 floor points under the slab are all 5 mm below it; the default 5 % makes
    # k = max(3, ceil(0.05 * 16)) = 3 contacts, the first three in the area cloud's order
    floor = _grid(0.1, 0.01, 0.0)  # row by row in y, x fastest
    settings = FeatureSettings(area_voxel=0.0)
    pose = np.eye(3)[None], np.array([[0.0, 0.0, 0.015]])
    first = placement_features(_slab(), floor, *pose, settings)[0]
    last = placement_features(_slab(), floor[::-1], *pose, settings)[0]
    for f in (first, last):
        assert f[0] == pytest.approx(0.005)
        assert f[1] == pytest.approx(2 / 3 * 1e-4)  # three points 1 cm apart on a line: x or y of 2/3 cm^2
        np.testing.assert_allclose(f[3:6], [2 / 3 * 1e-4, 0.0, 0.0], atol=1e-15)
    # contacts (-1, 0, 1; -1) cm: the centroid is 1 cm from their segment; reversed,
    # (2, 1, 0; 2) cm: 2 cm
    assert first[8] == pytest.approx(-0.01)
    assert last[8] == pytest.approx(-0.02)


def _one_cell(cls, points, half_widths):
    return cls(points, 1e3)  # one cell: every area point tested against every candidate


def _fine(cls, points, half_widths):
    return cls(points, 1e-3)


def _flat_table_scene():
    floor = _grid(0.1, 0.005, 0.0)
    rot = Rotation.from_euler('xyz', [[0, 0, 0], [np.pi / 2, 0, 0.3], [0.1, 0.2, 0], [0, 0, 0]]).as_matrix()
    trans = np.array([[0.0, 0.0, 0.015], [0.031, -0.02, 0.024], [-0.07, 0.06, 0.02], [5.0, 0.0, 0.015]])
    return _slab(), floor, rot, trans


@pytest.mark.parametrize('scene', [_scene, _flat_table_scene])
def test_the_area_grid_changes_no_feature(scene, monkeypatch):
    obj, area, rot, trans = scene()
    settings = FeatureSettings(area_voxel=0.0)
    default = placement_features(obj, area, rot, trans, settings)
    for grid in (_one_cell, _fine):
        monkeypatch.setattr(features._AreaGrid, 'for_boxes', classmethod(grid))
        np.testing.assert_array_equal(placement_features(obj, area, rot, trans, settings), default)


def test_a_candidates_features_do_not_depend_on_the_others():
    # (the grid's cells are sized by the batch's median box) up to the last bit of
    # the support functions, matrix products that BLAS computes by size-dependent kernels
    for obj, area, rot, trans in (_scene(), _flat_table_scene()):
        together = placement_features(obj, area, rot, trans)
        alone = np.concatenate([placement_features(obj, area, rot[i:i + 1], trans[i:i + 1])
                                for i in range(len(rot))])
        np.testing.assert_allclose(together, alone, rtol=1e-12, atol=1e-15)


def test_area_grid_pairs_hold_every_point_of_each_box_in_the_clouds_order():
    rng = np.random.default_rng(7)
    points = np.column_stack([rng.uniform(-0.5, 0.5, (3000, 2)), rng.normal(0, 0.01, 3000)])
    # 40 random boxes, one away from the cloud, one holding all of it
    centre = np.concatenate([rng.uniform(-0.6, 0.6, (40, 2)), [[3.0, 3.0], [0.0, 0.0]]])
    half = np.concatenate([rng.uniform(0.0, 0.2, (40, 2)), [[0.1, 0.1], [2.0, 2.0]]])
    pairs = features._AreaGrid.for_boxes(points, half).pairs(centre - half, centre + half)
    index = {p: k for k, p in enumerate(points[:, 0].tolist())}  # the x are distinct
    i = np.array([index[x] for x in pairs.x.tolist()])
    np.testing.assert_array_equal(points[i], np.column_stack(pairs.coords))
    inside = np.all(np.abs(points[None, :, :2] - centre[:, None]) <= half[:, None], axis=2)
    assert set(zip(*np.nonzero(inside))) <= set(zip(pairs.c.tolist(), i.tolist()))
    assert len(i) < 1.5 * inside.sum()  # the cells left out most of the 42 x 3000 tests
    assert np.all(np.diff(pairs.c * len(points) + i) > 0)  # by candidate, then as in the cloud
    assert np.sum(pairs.c == 40) == 0 and np.sum(pairs.c == 41) == len(points)


def test_one_column_search_answers_both_column_queries():
    rng = np.random.default_rng(3)
    area = np.column_stack([rng.uniform(0, 0.2, (500, 2)), rng.uniform(0, 0.05, 500)])
    query = np.concatenate([rng.uniform(-0.05, 0.25, (7, 60, 2)), rng.uniform(-0.02, 0.07, (7, 60, 1))], axis=2)
    index = ColumnIndex(area, 0.005)
    above, below = index.fractions(query)
    np.testing.assert_array_equal(above, np.isfinite(index.highest_below(query)).mean(axis=1))
    np.testing.assert_array_equal(below, np.isfinite(index.lowest_above(query)).mean(axis=1))
    assert 0 < above.min() and below.max() < 1
