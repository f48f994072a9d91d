"""SegmentGeometry lists <-> scene_interfaces/SegmentArray (the conversion layer)."""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from scene_interfaces.msg import Segment, SegmentArray
from std_msgs.msg import Header

from .segment_geometry import SegmentGeometry


def rotation_to_quaternion(rot: np.ndarray) -> Quaternion:
    """(3, 3) rotation matrix -> geometry_msgs/Quaternion (x, y, z, w)."""
    m = np.asarray(rot, dtype=float)
    trace = np.trace(m)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.empty(3)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        w = (m[k, j] - m[j, k]) / s
        x, y, z = q
    return Quaternion(x=float(x), y=float(y), z=float(z), w=float(w))


def quaternion_to_rotation(q: Quaternion) -> np.ndarray:
    """geometry_msgs/Quaternion -> (3, 3) rotation matrix."""
    x, y, z, w = q.x, q.y, q.z, q.w
    n = x * x + y * y + z * z + w * w
    if n < 1e-12:
        return np.eye(3)
    s = 2.0 / n
    return np.array([
        [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]])


def _point(v) -> Point:
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def segments_to_msg(segments: Sequence[SegmentGeometry], header: Header, cloud_shape,
                    method: str, features: Optional[np.ndarray] = None,
                    feature_names: Sequence[str] = ()) -> SegmentArray:
    """Build a SegmentArray.

    Parameters
    ----------
    segments : sequence of SegmentGeometry
    header : std_msgs/Header of the source cloud
    cloud_shape : (height, width) of the source cloud
    method : str
        Name of the segmentation method.
    features : (k, f) float, optional
        Node features, one row per segment, named by ``feature_names``.
    """
    msg = SegmentArray(header=header, method=method)
    msg.cloud_height, msg.cloud_width = int(cloud_shape[0]), int(cloud_shape[1])
    msg.feature_names = list(feature_names)
    if features is not None and len(features) != len(segments):
        raise ValueError(f'features: expected {len(segments)} rows, got {len(features)}')
    for k, seg in enumerate(segments):
        out = Segment(id=k, point_count=len(seg.indices))
        out.point_indices = seg.indices.astype(np.uint32)
        out.centroid = _point(seg.centroid)
        out.normal = Vector3(x=float(seg.normal[0]), y=float(seg.normal[1]), z=float(seg.normal[2]))
        out.bbox_pose = Pose(position=_point(seg.bbox_center),
                             orientation=rotation_to_quaternion(seg.bbox_axes))
        out.bbox_size = Vector3(x=float(seg.bbox_size[0]), y=float(seg.bbox_size[1]),
                                z=float(seg.bbox_size[2]))
        if features is not None:
            out.features = np.asarray(features[k], dtype=np.float32)
        msg.segments.append(out)
    return msg


def msg_to_segments(msg: SegmentArray) -> list:
    """SegmentArray -> list of SegmentGeometry (ids in message order)."""
    out = []
    for seg in msg.segments:
        out.append(SegmentGeometry(
            indices=np.asarray(seg.point_indices, dtype=np.int64),
            centroid=np.array([seg.centroid.x, seg.centroid.y, seg.centroid.z]),
            normal=np.array([seg.normal.x, seg.normal.y, seg.normal.z]),
            bbox_center=np.array([seg.bbox_pose.position.x, seg.bbox_pose.position.y,
                                  seg.bbox_pose.position.z]),
            bbox_axes=quaternion_to_rotation(seg.bbox_pose.orientation),
            bbox_size=np.array([seg.bbox_size.x, seg.bbox_size.y, seg.bbox_size.z])))
    return out
