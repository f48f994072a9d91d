"""Messages <-> arrays for placing_node (the conversion layer; no algorithm here)."""

import numpy as np
from geometry_msgs.msg import Pose
from perception_node.pointcloud2 import PointCloudFormatError, arrays_to_cloud, cloud_to_arrays
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header

from placing_node.clouds import PlacingInputError

# Largest coordinate accepted, metres (as perception_node's clouds).
MAX_COORDINATE_M = 1e4


def cloud_points(msg: PointCloud2, max_points=500_000, name='cloud'):
    """(n, 3) float64 x, y, z of a PointCloud2, metres; rows with NaN are dropped.

    The cloud is read by perception_node's reader (``cloud_to_arrays``, as every node of the
    graph reads its clouds). Raises PlacingInputError, its message starting with ``name``, for
    more than ``max_points`` points, coordinates beyond ``MAX_COORDINATE_M``, and every cloud
    that reader refuses (no float x, y, z fields, fields repeated, of a count other than 1,
    overlapping or outside ``point_step``, a row step or data buffer of the wrong size,
    big-endian data). An empty cloud gives an empty array.
    """
    n = msg.width * msg.height
    if n > max_points:
        raise PlacingInputError(f'{name}: {n} points, more than the {max_points} read from one cloud')
    if n == 0:
        return np.empty((0, 3))
    try:
        xyz = cloud_to_arrays(msg, dtype=np.float64).points.reshape(-1, 3)
    except PointCloudFormatError as exc:
        raise PlacingInputError(f'{name}: {exc}') from exc
    xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
    if len(xyz) and np.abs(xyz).max() > MAX_COORDINATE_M:
        # far out, float32 has a metre's resolution: the cloud would collapse into a line
        raise PlacingInputError(f'{name}: a coordinate of {np.abs(xyz).max():.3g} m, beyond the '
                                f'{MAX_COORDINATE_M:g} m accepted (metres, near the robot)')
    return xyz


def points_to_cloud(points, header=None):
    """An unorganised float32 PointCloud2 of (n, 3) points (for tests and clients)."""
    return arrays_to_cloud(np.asarray(points, dtype=np.float32).reshape(-1, 3), header=header)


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
