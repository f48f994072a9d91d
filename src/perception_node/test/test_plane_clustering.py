"""Plane removal + Euclidean clustering on synthetic scenes."""
import numpy as np
import pytest

from perception_node.plane_clustering import PlaneClusteringParams, segment_planes_and_clusters
from perception_node.segment_geometry import segment_geometry


def _floor_and_two_boxes(seed=0):
    rng = np.random.default_rng(seed)
    g = np.arange(-1.0, 1.0, 0.005)
    fx, fy = np.meshgrid(g, g)
    floor = np.stack([fx.ravel(), fy.ravel(), rng.normal(0, 0.002, fx.size)], axis=1)

    def box_surface(centre, size, step=0.005):
        pts = []
        for axis in range(3):
            a, b = [i for i in range(3) if i != axis]
            u = np.arange(-size[a] / 2, size[a] / 2, step)
            v = np.arange(-size[b] / 2, size[b] / 2, step)
            uu, vv = np.meshgrid(u, v)
            for sign in (-1, 1):
                face = np.zeros((uu.size, 3))
                face[:, a], face[:, b], face[:, axis] = uu.ravel(), vv.ravel(), sign * size[axis] / 2
                pts.append(face)
        return np.concatenate(pts) + centre

    box1 = box_surface(np.array([0.4, 0.3, 0.1]), np.array([0.2, 0.2, 0.2]))
    box2 = box_surface(np.array([-0.4, -0.3, 0.075]), np.array([0.15, 0.1, 0.15]))
    box1 = box1[box1[:, 2] > 0.005]   # the bottom faces touch the floor: not seen
    box2 = box2[box2[:, 2] > 0.005]
    points = np.concatenate([floor, box1, box2])
    truth = np.concatenate([np.zeros(len(floor)), np.ones(len(box1)), np.full(len(box2), 2)])
    return points, truth


def test_floor_and_two_boxes_give_three_segments():
    points, truth = _floor_and_two_boxes()
    params = PlaneClusteringParams(voxel_size=0.01, plane_distance=0.01, min_plane_points=5000)
    result = segment_planes_and_clusters(points, params)
    assert len(result.segments) == 3
    assert result.is_plane.sum() == 1
    for k in range(3):
        members = truth[result.labels == k]
        values, counts = np.unique(members, return_counts=True)
        assert counts.max() / counts.sum() > 0.95   # each segment is one true part
    assert len(np.unique(result.labels[result.labels >= 0])) == 3


def test_nans_are_ignored_and_organised_input_is_flattened():
    points, _ = _floor_and_two_boxes()
    n = (len(points) // 100) * 100
    organised = points[:n].reshape(100, -1, 3).copy()
    organised[::7, ::3] = np.nan
    params = PlaneClusteringParams(voxel_size=0.01, plane_distance=0.01, min_plane_points=5000)
    result = segment_planes_and_clusters(organised, params)
    flat = organised.reshape(-1, 3)
    assert result.labels.shape == (len(flat),)
    assert (result.labels[np.isnan(flat).any(axis=1)] == -1).all()
    assert len(result.segments) >= 2


def test_same_seed_same_segments():
    points, _ = _floor_and_two_boxes()
    a = segment_planes_and_clusters(points, PlaneClusteringParams(voxel_size=0.01, seed=3))
    b = segment_planes_and_clusters(points, PlaneClusteringParams(voxel_size=0.01, seed=3))
    np.testing.assert_array_equal(a.labels, b.labels)


def test_bad_input_raises_with_a_clear_message():
    with pytest.raises(ValueError, match='no finite point'):
        segment_planes_and_clusters(np.full((10, 3), np.nan))
    with pytest.raises(ValueError, match=r'expected \(n, 3\)'):
        segment_planes_and_clusters(np.zeros((10, 4)))
    with pytest.raises(ValueError, match='voxel_size'):
        PlaneClusteringParams(voxel_size=0.0)


def test_segment_geometry_of_a_box():
    rng = np.random.default_rng(1)
    pts = rng.uniform([-0.3, -0.1, -0.05], [0.3, 0.1, 0.05], size=(5000, 3)) + [1.0, 2.0, 0.5]
    geo = segment_geometry(pts, np.arange(5000))
    np.testing.assert_allclose(geo.centroid, [1.0, 2.0, 0.5], atol=0.01)
    np.testing.assert_allclose(geo.bbox_size, [0.6, 0.2, 0.1], atol=0.01)
    np.testing.assert_allclose(np.abs(geo.bbox_axes), np.eye(3), atol=0.02)
    np.testing.assert_allclose(geo.normal, [0, 0, 1], atol=0.02)
    assert np.isclose(np.linalg.det(geo.bbox_axes), 1.0)


def test_ransac_finds_the_dominant_plane_and_its_inliers():
    from perception_node.plane_clustering import fit_plane_ransac

    rng = np.random.default_rng(0)
    plane = np.column_stack([rng.uniform(-1, 1, (3000, 2)), np.full(3000, 0.5)])
    clutter = rng.uniform(-1, 1, (1000, 3))
    points = np.concatenate([plane, clutter])
    normal, offset, inliers = fit_plane_ransac(points, 0.01, 200, np.random.default_rng(1))
    np.testing.assert_allclose(np.abs(normal), [0, 0, 1], atol=1e-6)
    assert np.isclose(abs(offset), 0.5, atol=1e-6)
    assert set(range(3000)) <= set(inliers.tolist())
    assert len(inliers) < 3000 + 30   # few clutter points within 1 cm of the plane
