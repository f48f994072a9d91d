import numpy as np
import pytest

from perception_node.edge_features import (EDGE_FEATURE_NAMES, closest_distances,
                                           edge_features)
from perception_node.features import node_features


def _patch(x0, y0, z0, size=0.2, n=5, vertical=False):
    a, b = np.meshgrid(np.linspace(0, size, n), np.linspace(0, size, n), indexing='ij')
    if vertical:  # in the x = x0 plane
        return np.stack([np.full(a.size, x0), y0 + a.ravel(), z0 + b.ravel()], 1)
    return np.stack([x0 + a.ravel(), y0 + b.ravel(), np.full(a.size, z0)], 1)


def _scene():
    table = _patch(2.0, 0.0, 0.7)              # horizontal, centroid (2.1, 0.1, 0.7)
    top = _patch(2.0, 0.5, 0.9)                # horizontal, centroid (2.1, 0.6, 0.9)
    wall = _patch(2.5, 0.0, 0.7, vertical=True)  # x = 2.5, centroid (2.5, 0.1, 0.8)
    far = _patch(6.0, 0.0, 0.7)                # more than 0.6 m from everything
    pts = np.concatenate([table, top, wall, far])
    labels = np.repeat([0, 1, 2, 3], 25)
    rgb = np.zeros((100, 3), np.uint8)
    rgb[:25] = (255, 0, 0)      # H 0
    rgb[25:50] = (0, 255, 0)    # H 120
    rgb[50:75] = (0, 0, 128)    # H 240, V 0.502
    rgb[75:] = 255
    return pts, labels, rgb


def test_edge_features_by_hand():
    pts, labels, rgb = _scene()
    view = (0.0, 0.0, 1.5)
    nodes = node_features(pts, labels, rgb, viewpoint=view)
    edges = edge_features(nodes, pts, labels, viewpoint=view)
    assert edges.names == EDGE_FEATURE_NAMES
    # Segment 3 is too far from the others; 0-1, 0-2, 1-2 are neighbours, both orders.
    assert edges.pairs.tolist() == [[0, 1], [0, 2], [1, 0], [1, 2], [2, 0], [2, 1]]
    row = dict(zip(edges.names, edges.values[0]))          # table -> top
    assert row['horizontal_distance'] == pytest.approx(0.5)
    assert row['vertical_displacement'] == pytest.approx(-0.2)
    assert row['closest_distance'] == pytest.approx(np.hypot(0.3, 0.2))
    assert row['angle_difference'] == pytest.approx(0.0, abs=1e-9)
    assert row['normal_dot'] == pytest.approx(1.0)
    rho = np.hypot(2.1, 0.1) - np.hypot(2.1, 0.6)
    assert row['innerness'] == pytest.approx(rho)
    assert row['h_difference'] == pytest.approx(120.0)
    assert row['s_difference'] == pytest.approx(0.0)
    assert row['v_difference'] == pytest.approx(0.0)
    # Parallel planes 0.2 m apart along the normal: coplanarity 1 / 0.2.
    assert row['coplanarity'] == pytest.approx(5.0)
    assert row['convexity'] == 1.0
    row = dict(zip(edges.names, edges.values[1]))          # table -> wall
    assert row['normal_dot'] == pytest.approx(0.0, abs=1e-9)
    assert row['coplanarity'] == -1.0
    assert row['closest_distance'] == pytest.approx(0.3)
    # Wall normal faces the sensor (-x), table normal +z: angle pi/2 - 0.
    assert row['angle_difference'] == pytest.approx(-np.pi / 2)
    assert row['h_difference'] == pytest.approx(240.0)
    assert row['v_difference'] == pytest.approx(1.0 - 128 / 255)
    # Table centroid (2.1, 0.1, 0.7) vs wall (2.5, 0.1, 0.8): n_table . (c_t - c_w)
    # = -0.1 <= 0 and n_wall . (c_w - c_t) = -0.4 <= 0: convex.
    assert row['convexity'] == 1.0
    back = dict(zip(edges.names, edges.values[4]))         # wall -> table
    assert back['vertical_displacement'] == pytest.approx(0.1)
    assert back['angle_difference'] == pytest.approx(np.pi / 2)


def test_coplanar_segments_cap_at_1000():
    a, b = _patch(2.0, 0.0, 0.7), _patch(2.3, 0.0, 0.7)
    pts = np.concatenate([a, b])
    labels = np.repeat([0, 1], 25)
    nodes = node_features(pts, labels, np.zeros((50, 3), np.uint8), viewpoint=(0, 0, 1.5))
    edges = edge_features(nodes, pts, labels, viewpoint=(0, 0, 1.5))
    np.testing.assert_allclose(edges.column('coplanarity'), 1000.0)
    with pytest.raises(KeyError):
        edges.column('nope')


def test_closest_distances_exact_for_small_segments():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(60, 3)) + [1.5, 0.0, 0.0]
    pts = np.concatenate([a, b])
    labels = np.repeat([3, 7], [50, 60])
    pairs, dist = closest_distances(pts, labels, np.array([3, 7]), max_distance=10.0)
    ref = np.sqrt(((a[:, None] - b[None]) ** 2).sum(-1)).min()
    assert pairs.tolist() == [[0, 1]]
    assert dist[0] == pytest.approx(ref)


def test_no_segments_no_edges():
    pts = np.zeros((4, 3))
    nodes = node_features(pts, np.full(4, -1), np.zeros((4, 3), np.uint8))
    edges = edge_features(nodes, pts, np.full(4, -1))
    assert len(edges) == 0 and edges.values.shape == (0, 11)


def test_bad_input_raises():
    pts, labels, rgb = _scene()
    nodes = node_features(pts, labels, rgb)
    with pytest.raises(TypeError, match='features'):
        edge_features({}, pts, labels)
    with pytest.raises(ValueError, match='labels'):
        edge_features(nodes, pts, labels[:-1])
    with pytest.raises(ValueError, match='max_distance'):
        edge_features(nodes, pts, labels, max_distance=0.0)
    with pytest.raises(ValueError, match='max_points'):
        edge_features(nodes, pts, labels, max_points=0)
    with pytest.raises(ValueError, match='viewpoint'):
        edge_features(nodes, pts, labels, viewpoint=(1.0,))
