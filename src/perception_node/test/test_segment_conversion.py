"""SegmentGeometry <-> SegmentArray and rotation <-> quaternion round trips."""
import numpy as np
from std_msgs.msg import Header

from perception_node.segment_conversion import (msg_to_segments, quaternion_to_rotation,
                                                rotation_to_quaternion, segments_to_msg)
from perception_node.segment_geometry import segment_geometry


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def test_rotation_quaternion_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(50):
        rot = _random_rotation(rng)
        np.testing.assert_allclose(quaternion_to_rotation(rotation_to_quaternion(rot)), rot, atol=1e-9)
    # The trace <= 0 branch: a half turn about each axis.
    for axis in np.eye(3):
        rot = 2 * np.outer(axis, axis) - np.eye(3)
        np.testing.assert_allclose(quaternion_to_rotation(rotation_to_quaternion(rot)), rot, atol=1e-9)


def test_segments_round_trip_through_the_message():
    rng = np.random.default_rng(2)
    segs = [segment_geometry(rng.normal(size=(100, 3)) + k, np.arange(100) + 100 * k) for k in range(3)]
    feats = rng.normal(size=(3, 4)).astype(np.float32)
    msg = segments_to_msg(segs, Header(frame_id='world'), (1, 300), 'test', feats, ['a', 'b', 'c', 'd'])
    assert msg.method == 'test' and list(msg.feature_names) == ['a', 'b', 'c', 'd']
    assert [s.id for s in msg.segments] == [0, 1, 2]
    np.testing.assert_array_equal(np.asarray(msg.segments[1].features), feats[1])
    back = msg_to_segments(msg)
    for a, b in zip(segs, back):
        np.testing.assert_array_equal(a.indices, b.indices)
        np.testing.assert_allclose(a.centroid, b.centroid, atol=1e-9)
        np.testing.assert_allclose(a.bbox_axes, b.bbox_axes, atol=1e-9)
        np.testing.assert_allclose(a.bbox_size, b.bbox_size, atol=1e-9)
