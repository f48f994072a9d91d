"""Messages <-> arrays for placing_node (the conversion layer; no algorithm here)."""

import numpy as np
from geometry_msgs.msg import Pose
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header

from placing_node.clouds import PlacingInputError

_TYPES = {PointField.FLOAT32: '<f4', PointField.FLOAT64: '<f8'}
# Largest coordinate accepted, metres (as perception_node's clouds).
MAX_COORDINATE_M = 1e4


def cloud_points(msg: PointCloud2, max_points=500_000, name='cloud'):
    """(n, 3) float64 x, y, z of a PointCloud2, metres; rows with NaN are dropped.

    Raises PlacingInputError for clouds without float x, y, z fields, with x, y, z
    fields repeated, of a count other than 1, that overlap or lie outside ``point_step``,
    coordinates beyond ``MAX_COORDINATE_M``, big-endian data, a data
    buffer of the wrong size, or more than ``max_points`` points; its message
    starts with ``name``.
    """
    fields = {f.name: f for f in msg.fields}
    if not all(k in fields for k in 'xyz'):
        raise PlacingInputError(f'{name}: expected fields x, y, z, got {sorted(fields)}')
    for k in 'xyz':     # a second field of a name would otherwise hide the first
        same = sum(f.name == k for f in msg.fields)
        if same > 1 or fields[k].count != 1:
            raise PlacingInputError(f'{name}: expected one field {k} of count 1, got {same} '
                                    f'(count {fields[k].count})')
    if msg.is_bigendian:
        raise PlacingInputError(f'{name}: big-endian clouds are not supported')
    n = msg.width * msg.height
    if n > max_points:
        raise PlacingInputError(f'{name}: {n} points, more than the {max_points} read from one cloud')
    if len(msg.data) < msg.row_step * msg.height or msg.point_step * msg.width > msg.row_step:
        raise PlacingInputError(f'{name}: data size does not match width, height and row_step')
    formats, spans = [], []
    for k in 'xyz':
        if fields[k].datatype not in _TYPES:
            raise PlacingInputError(f'{name}: field {k} must be float32 or float64')
        formats.append(_TYPES[fields[k].datatype])
        start, size = fields[k].offset, np.dtype(formats[-1]).itemsize
        if start + size > msg.point_step:
            raise PlacingInputError(f'{name}: field {k} (bytes {start} to {start + size}) lies outside '
                                    f'point_step {msg.point_step}')
        spans.append((start, start + size, k))
    spans.sort()
    for (_, end, a), (start, _, b) in zip(spans, spans[1:]):
        if start < end:
            raise PlacingInputError(f'{name}: fields {a} and {b} overlap')
    dtype = np.dtype({'names': list('xyz'), 'formats': formats,
                      'offsets': [fields[k].offset for k in 'xyz'], 'itemsize': msg.point_step})
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8)[:msg.row_step * msg.height]
    rows = raw.reshape(msg.height, msg.row_step)[:, :msg.point_step * msg.width]
    pts = np.ascontiguousarray(rows).view(dtype).reshape(-1)
    xyz = np.column_stack([pts['x'], pts['y'], pts['z']]).astype(np.float64)
    xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
    if len(xyz) and np.abs(xyz).max() > MAX_COORDINATE_M:
        # far out, float32 has a metre's resolution: the cloud would collapse into a line
        raise PlacingInputError(f'{name}: a coordinate of {np.abs(xyz).max():.3g} m, beyond the '
                                f'{MAX_COORDINATE_M:g} m accepted (metres, near the robot)')
    return xyz


def points_to_cloud(points, header=None):
    """An unorganised float32 PointCloud2 of (n, 3) points (for tests and clients)."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    msg = PointCloud2()
    msg.header = header if header is not None else Header()
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(name=k, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, k in enumerate('xyz')]
    msg.is_bigendian = False
    msg.point_step, msg.row_step = 12, 12 * len(points)
    msg.is_dense = bool(np.all(np.isfinite(points)))
    msg.data = points.tobytes()
    return msg


def pose_msg(rotation, translation):
    """geometry_msgs/Pose of a rotation (3, 3) and translation (3,) in metres."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in translation)
    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
        float(x), float(y), float(z), float(w))
    return pose


def pose_arrays(pose):
    """Rotation (3, 3) and translation (3,) of a geometry_msgs/Pose."""
    q = pose.orientation
    rot = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    return rot, np.array([pose.position.x, pose.position.y, pose.position.z])
