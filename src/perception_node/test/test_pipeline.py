import numpy as np
import pytest

from perception_node.box_scenes import EYE, FLOOR_BOX, render_boxes
from perception_node.edge_features import EDGE_FEATURE_NAMES
from perception_node.features import NODE_FEATURE_NAMES
from perception_node.pipeline import (PerceptionParams, segment_geometries, segment_indices,
                                      segment_scene)

CAM = dict(width=320, height=240, fx=290.0)


def _scene():
    pts, rgb, part = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), noise=0.001, **CAM)
    return pts, rgb, part


def test_segment_scene_gives_features_for_every_segment():
    pts, rgb, part = _scene()
    scene = segment_scene(pts, rgb, EYE, PerceptionParams(stride=1, min_segment_size=150))
    assert scene.n_segments == 3
    assert scene.nodes.names == NODE_FEATURE_NAMES
    assert scene.nodes.values.shape == (3, 52)
    assert np.all(np.isfinite(scene.nodes.values))       # organised: HOG present
    assert scene.edges.names == EDGE_FEATURE_NAMES
    # Floor, box front and box top all touch: 3 pairs, both orders.
    assert len(scene.edges) == 6
    # The red box's faces have hue 0, the floor's hue is 30 degrees.
    h = scene.nodes.column('HAvg')
    assert sorted(np.round(h, 6).tolist()) == [0.0, 0.0, 30.0]


def test_params_are_checked_once_and_turn_off_edges():
    with pytest.raises(ValueError, match='angle_threshold_deg'):
        PerceptionParams(angle_threshold_deg=100.0)
    with pytest.raises(ValueError, match='feature_stride'):
        PerceptionParams(feature_stride=0)
    pts, rgb, _ = _scene()
    scene = segment_scene(pts, rgb, EYE, PerceptionParams(edge_features=False))
    assert scene.edges is None
    assert PerceptionParams(adaptive_range_m=0.0).region_growing().adaptive_range_m is None
    with pytest.raises(TypeError, match='params'):
        segment_scene(pts, rgb, EYE, params={'stride': 1})


def test_segment_indices_and_geometries():
    labels = np.array([[1, 1, -1], [0, 2, 1]])
    idx = segment_indices(labels)
    assert [i.tolist() for i in idx] == [[3], [0, 1, 5], [4]]
    pts, rgb, part = _scene()
    params = PerceptionParams(stride=1, min_segment_size=150)
    scene = segment_scene(pts, rgb, EYE, params)
    geoms = segment_geometries(pts, scene)
    assert len(geoms) == scene.n_segments
    for k, g in enumerate(geoms):
        assert np.all(scene.labels.ravel()[g.indices] == k)
        # Features use every 2nd row and column: about a quarter of the points.
        assert abs(scene.nodes.point_counts[k] - len(g.indices) / 4) < 0.1 * len(g.indices)
        np.testing.assert_allclose(np.linalg.det(g.bbox_axes), 1.0)
    # The box top: a flat 40 x 40 cm square (its in-plane principal axes are
    # arbitrary, so the box is between 0.4 and 0.4 * sqrt(2) on a side).
    top = [g for g in geoms if g.normal[2] > 0.9 and g.bbox_size[0] < 1.0][0]
    size = np.sort(top.bbox_size)
    assert size[0] < 0.01 and 0.37 < size[1] <= size[2] < 0.58


def test_all_nan_frame_gives_no_segments():
    pts = np.full((48, 64, 3), np.nan)
    scene = segment_scene(pts, np.zeros((48, 64, 3), np.uint8), EYE)
    assert scene.n_segments == 0 and len(scene.edges) == 0
    assert segment_geometries(pts, scene) == []

