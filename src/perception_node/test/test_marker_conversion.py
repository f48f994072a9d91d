"""Segments -> MarkerArray and edges -> SegmentArray (needs the ROS message packages)."""
import numpy as np
import pytest

conv = pytest.importorskip('perception_node.marker_conversion',
                           reason='ROS messages not importable: source ros2_ws/env.sh')


def test_one_coloured_points_marker_per_segment_after_deleteall():
    from std_msgs.msg import Header
    from visualization_msgs.msg import Marker
    pts = np.random.default_rng(0).normal(size=(6, 8, 3))
    labels = np.full((6, 8), -1)
    labels[:3] = 0
    labels[3:, :4] = 2          # id 1 is absent: no marker for it
    pts[0, 0] = np.nan
    out = conv.segments_to_markers(pts, labels, Header(frame_id='world'), stride=1)
    assert out.markers[0].action == Marker.DELETEALL
    assert [m.id for m in out.markers[1:]] == [0, 2]
    assert len(out.markers[1].points) == 23 and len(out.markers[2].points) == 12
    assert out.markers[1].header.frame_id == 'world'
    colours = conv.segment_colours(3)
    assert colours.shape == (3, 3) and len({tuple(c) for c in colours}) == 3
    assert np.all((colours >= 0.0) & (colours <= 1.0))


def test_edges_fill_the_array_including_none():
    from scene_interfaces.msg import SegmentArray
    msg = conv.add_edges(SegmentArray(), [[0, 1], [1, 0]], np.arange(6.0).reshape(2, 3),
                         ('a', 'b', 'c'))
    assert [(e.source, e.target) for e in msg.edges] == [(0, 1), (1, 0)]
    np.testing.assert_array_equal(msg.edges[1].features, [3.0, 4.0, 5.0])
    assert list(msg.edge_feature_names) == ['a', 'b', 'c']
    empty = conv.add_edges(SegmentArray(), np.zeros((0, 2)), np.zeros((0, 3)), ('a', 'b', 'c'))
    assert len(empty.edges) == 0 and list(empty.edge_feature_names) == ['a', 'b', 'c']
    with pytest.raises(ValueError):
        conv.add_edges(SegmentArray(), [[0, 1]], np.zeros((1, 2)), ('a', 'b', 'c'))
