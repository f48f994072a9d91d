"""Geometry, catalog, PyBullet world, simulated views and candidate sampling."""

import numpy as np
import pytest

from placing_node import catalog, geometry
from placing_node.candidates import ColumnIndex, drop_to_contact, sample_candidates, sample_rotations
from placing_node.clouds import PlacingInputError, check_cloud
from placing_node.views import ViewSettings, capture, kinect_sigma, voxel_downsample
from placing_node.world import PhysicsWorld, PoseSaver


def test_revolve_part_count_and_radius():
    parts = geometry.revolve([(0.04, 0.0), (0.04, 0.1), (0.05, 0.12)], thickness=0.004, n_sectors=10)
    assert len(parts) == 20
    r = np.linalg.norm(np.concatenate(parts)[:, :2], axis=1)
    assert r.max() == pytest.approx(0.05 + 0.002 * np.cos(np.arctan2(0.01, 0.02)) + 1e-12, abs=1e-3)


def test_box_mass_properties():
    vol, com = geometry.mass_properties([geometry.box((1.0, 2.0, 3.0), (0.1, 0.2, 0.3))])
    assert vol == pytest.approx(0.2 * 0.4 * 0.6)
    np.testing.assert_allclose(com, (1.0, 2.0, 3.0), atol=1e-12)


def test_union_mass_properties_weights_by_volume():
    parts = [geometry.box((0, 0, 0), (0.5, 0.5, 0.5)), geometry.box((3, 0, 0), (0.5, 0.5, 1.0))]
    vol, com = geometry.mass_properties(parts)
    assert vol == pytest.approx(3.0)
    assert com[0] == pytest.approx(2.0)


@pytest.mark.parametrize('bad', [np.zeros((1, 2)), np.zeros((3, 3)), np.array([(-1.0, 0.0), (1.0, 1.0)])])
def test_revolve_rejects_bad_profile(bad):
    with pytest.raises(ValueError, match='profile'):
        geometry.revolve(bad, thickness=0.01)


def test_revolve_rejects_bad_thickness():
    with pytest.raises(ValueError, match='thickness'):
        geometry.revolve([(0.1, 0.0), (0.1, 1.0)], thickness=0.0)


def test_tube_and_box_reject_bad_input():
    with pytest.raises(ValueError, match='path'):
        geometry.tube(np.zeros((1, 3)), 0.01)
    with pytest.raises(ValueError, match='radius'):
        geometry.tube(np.zeros((2, 3)) + [[0, 0, 0], [0, 0, 1]], 0.0)
    with pytest.raises(ValueError, match='half_extents'):
        geometry.box((0, 0, 0), (0.1, -0.1, 0.1))


def test_catalog_has_the_thesis_objects_areas_and_27_pairs():
    assert len(catalog.OBJECT_BUILDERS) == 8 and len(catalog.AREA_BUILDERS) == 7
    assert len(catalog.PAIRS) == 27 and len(set(catalog.PAIRS)) == 27
    for name in catalog.OBJECT_BUILDERS:
        model = catalog.build_object(name)
        _, com = geometry.mass_properties(model.parts)
        np.testing.assert_allclose(com, 0.0, atol=1e-9)  # built in the centre-of-mass frame
        assert model.mass > 0
    for name in catalog.AREA_BUILDERS:
        assert catalog.build_area(name).mass == 0.0
    with pytest.raises(ValueError, match='name'):
        catalog.build_object('teapot')
    with pytest.raises(ValueError, match='name'):
        catalog.build_area('teapot')


def test_compound_mug_is_hollow_to_rays():
    mug = catalog.build_object('mug')
    with PhysicsWorld() as world:
        body = world.add(mug)
        top = mug.bounds[1][2] + 0.1
        # a ray down the middle reaches the inside of the bottom, not the rim height
        ids, frac, _ = world.ray_test(np.array([[0.0, 0.0, top]]), np.array([[0.0, 0.0, -1.0]]))
        assert ids[0] == body
        hit_z = top + frac[0] * (-1.0 - top)
        assert hit_z < mug.bounds[0][2] + 0.02
        # a ray down through the wall stops at the rim
        ids, frac, _ = world.ray_test(np.array([[0.04, 0.0, top]]), np.array([[0.04, 0.0, -1.0]]))
        assert top + frac[0] * (-1.0 - top) > mug.bounds[1][2] - 0.01


def test_worlds_are_independent_clients():
    with PhysicsWorld() as a, PhysicsWorld() as b:
        assert a.client != b.client
        body = a.add(catalog.build_object('disc'), position=(0, 0, 1))
        a.step(24)
        assert a.pose(body).position[2] < 1.0
        with pytest.raises(Exception):
            b.pose(body + 5)


def test_pose_saver_restores():
    with PhysicsWorld() as world:
        body = world.add(catalog.build_object('disc'), position=(0, 0, 1))
        with PoseSaver(world, body):
            world.step(48)
        assert world.pose(body).position[2] == pytest.approx(1.0)


def test_capture_is_noisy_incomplete_and_seeded():
    mug = catalog.build_object('mug')
    with PhysicsWorld() as world:
        body = world.add(mug)
        lo, hi = mug.bounds
        clouds = [capture(world, body, (lo + hi) / 2, 0.1, rng=np.random.default_rng(s)) for s in (1, 1, 2)]
    np.testing.assert_array_equal(clouds[0], clouds[1])
    assert clouds[0].shape != clouds[2].shape or not np.allclose(clouds[0], clouds[2])
    pts = clouds[0]
    assert len(pts) > 200
    # views are biased toward the top: almost nothing of the underside is seen
    bottom = pts[(pts[:, 2] < lo[2] + 0.002) & (np.linalg.norm(pts[:, :2], axis=1) < 0.03)]
    assert len(bottom) < 0.02 * len(pts)
    with pytest.raises(ValueError, match='rng'):
        capture(None, 0, (0, 0, 0), 0.1)


def test_kinect_noise_grows_with_range_and_voxel_downsample():
    assert kinect_sigma(2.0) > kinect_sigma(1.0) > kinect_sigma(0.5)
    pts = np.array([[0.001, 0.001, 0.0], [0.002, 0.002, 0.0], [0.5, 0.5, 0.5]])
    out = voxel_downsample(pts, 0.01)
    assert len(out) == 2
    assert any(np.allclose(p, (0.0015, 0.0015, 0.0)) for p in out)
    np.testing.assert_allclose(np.sort(voxel_downsample(pts + 0.0042, 0.01), axis=0),
                               np.sort(out + 0.0042, axis=0))



def _voxel_by_rows(points, voxel):
    """voxel_downsample as first written: np.unique over the (x, y, z) index rows."""
    keys = np.floor((points - points.min(axis=0)) / voxel).astype(np.int64)
    _, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    out = np.zeros((len(counts), 3))
    np.add.at(out, inv.ravel(), points)
    return out / counts[:, None]


@pytest.mark.parametrize('scale', [1.0, 1e7])  # a 10^7 m cube at 1 cm: too many voxels for one int64
def test_voxel_downsample_equals_the_unique_rows_bit_for_bit(scale):
    points = np.random.default_rng(3).uniform(-0.5, 0.5, (5000, 3)) * scale
    np.testing.assert_array_equal(voxel_downsample(points, 0.01), _voxel_by_rows(points, 0.01))


def _plane(z=0.0, half=0.2, step=0.005):
    g = np.arange(-half, half + 1e-9, step)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, z)])


def _cube(half=0.02, step=0.005):
    g = np.arange(-half, half + 1e-9, step)
    xx, yy, zz = np.meshgrid(g, g, g)
    pts = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    return pts[np.abs(pts).max(axis=1) > half - 1e-9]


def test_drop_lands_a_cube_on_a_plane():
    cube = _cube()
    index = ColumnIndex(_plane(z=0.1), 0.005)
    rot = np.repeat(np.eye(3)[None], 2, axis=0)
    t, ok = drop_to_contact(cube, index, rot, np.array([[0.0, 0.0, 0.5], [0.05, 0.0, 0.3]]), 0.004)
    assert ok.all()
    np.testing.assert_allclose(t[:, 2], 0.1 + 0.02 + 0.004, atol=1e-9)


def test_drop_places_the_points_as_the_plain_rotation_does_bit_for_bit():
    # drop_to_contact computes R p + t one coordinate at a time; the values must not change
    rng = np.random.default_rng(4)
    cube, area = _cube(), np.concatenate([_plane(z=0.0), _plane(z=0.3, half=0.05)])
    rot = sample_rotations(50, rng)
    t0 = np.column_stack([rng.uniform(-0.1, 0.1, (50, 2)), rng.uniform(0.2, 0.6, 50)])
    index = ColumnIndex(area, 0.005)
    t, ok = drop_to_contact(cube, index, rot, t0, 0.003)
    placed = np.einsum('nij,pj->npi', rot, cube) + t0[:, None, :]
    gap = placed[..., 2] - index.highest_below(placed)
    finite = np.isfinite(gap)
    drop = np.where(finite.any(axis=1), np.nanmin(np.where(finite, gap, np.inf), axis=1), 0.0)
    np.testing.assert_array_equal(ok, finite.any(axis=1))
    np.testing.assert_array_equal(t[:, 2], t0[:, 2] - (drop - 0.003))


def test_drop_stops_on_the_highest_support_below_and_ignores_overhangs():
    area = np.concatenate([_plane(z=0.0), _plane(z=0.3, half=0.05)])  # floor and a shelf above
    index = ColumnIndex(area, 0.005)
    # starting below the shelf: lands on the floor
    t, ok = drop_to_contact(_cube(), index, np.eye(3)[None], np.array([[0.0, 0.0, 0.2]]), 0.0)
    assert ok[0] and t[0, 2] == pytest.approx(0.02)
    # starting above it: lands on the shelf
    t, _ = drop_to_contact(_cube(), index, np.eye(3)[None], np.array([[0.0, 0.0, 0.6]]), 0.0)
    assert t[0, 2] == pytest.approx(0.32)
    # nothing below: unsupported
    _, ok = drop_to_contact(_cube(), index, np.eye(3)[None], np.array([[1.0, 1.0, 0.6]]), 0.0)
    assert not ok[0]


def test_sample_candidates_are_seeded_and_rest_on_the_cloud():
    cube, plane = _cube(), _plane()
    r1, t1 = sample_candidates(cube, plane, 50, np.random.default_rng(3))
    r2, t2 = sample_candidates(cube, plane, 50, np.random.default_rng(3))
    np.testing.assert_array_equal(t1, t2)
    assert r1.shape == (50, 3, 3) and t1.shape == (50, 3)
    np.testing.assert_allclose(np.einsum('nij,nkj->nik', r1, r1), np.repeat(np.eye(3)[None], 50, 0), atol=1e-9)
    lowest = np.einsum('nij,pj->npi', r1, cube)[..., 2].min(axis=1) + t1[:, 2]
    inner = np.abs(t1[:, :2]).max(axis=1) < 0.15  # wholly over the plane
    assert inner.sum() > 20
    np.testing.assert_allclose(lowest[inner], 0.004, atol=1e-9)


def test_canonical_rotations_are_axis_aligned():
    from placing_node.candidates import CandidateSettings

    def aligned(fraction):
        rot = sample_rotations(400, np.random.default_rng(0), CandidateSettings(canonical_fraction=fraction))
        up_z = np.abs(rot[:, 2, 2])
        return ((up_z > 0.95) | (up_z < 0.3)).mean()

    assert aligned(1.0) > 0.95
    assert aligned(0.0) < 0.5  # uniform rotations: 0.35 expected


def test_check_cloud_rejects_bad_clouds():
    with pytest.raises(TypeError, match='object'):
        check_cloud([[0, 0, 0]], 'object')
    with pytest.raises(PlacingInputError, match=r'\(n, 3\)'):
        check_cloud(np.zeros((5, 2)), 'object')
    with pytest.raises(PlacingInputError, match='at least'):
        check_cloud(np.zeros((0, 3)), 'object')
    with pytest.raises(PlacingInputError, match='NaN'):
        check_cloud(np.array([[np.nan, 0, 0]] * 5), 'object')
    with pytest.raises(PlacingInputError, match='degenerate'):
        check_cloud(np.ones((10, 3)), 'object')
    with pytest.raises(PlacingInputError, match='degenerate'):
        check_cloud(np.outer(np.arange(10.0), (1.0, 2.0, 3.0)), 'object')


def test_sampler_rejects_an_object_larger_than_its_area():
    big = _cube(half=0.5, step=0.1)
    with pytest.raises(PlacingInputError, match='larger than its area'):
        sample_candidates(big, _plane(half=0.1), 5, np.random.default_rng(0))
