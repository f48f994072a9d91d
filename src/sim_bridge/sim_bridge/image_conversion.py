"""Kinect frames -> sensor_msgs Image, CameraInfo and PointCloud2 (conversion layer)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped
from perception_node.pointcloud2 import arrays_to_cloud
from perception_node.segment_conversion import rotation_to_quaternion
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header

from .kinect import KinectFrame, KinectIntrinsics


def rgb_image(frame: KinectFrame, header: Header) -> Image:
    """The colour image as rgb8."""
    h, w, _ = frame.rgb.shape
    return Image(header=header, height=h, width=w, encoding='rgb8', is_bigendian=0, step=3 * w,
                 data=np.ascontiguousarray(frame.rgb).tobytes())


def depth_image(frame: KinectFrame, header: Header) -> Image:
    """The depth image as 32FC1, metres, NaN for no return (REP 118)."""
    h, w = frame.depth.shape
    return Image(header=header, height=h, width=w, encoding='32FC1', is_bigendian=0, step=4 * w,
                 data=np.ascontiguousarray(frame.depth, dtype='<f4').tobytes())


def camera_info(intrinsics: KinectIntrinsics, header: Header) -> CameraInfo:
    """Pinhole CameraInfo with no distortion."""
    k = intrinsics.matrix()
    info = CameraInfo(header=header, height=intrinsics.height, width=intrinsics.width,
                      distortion_model='plumb_bob')
    info.d = [0.0] * 5
    info.k = k.reshape(-1).tolist()
    info.r = np.eye(3).reshape(-1).tolist()
    info.p = np.hstack([k, np.zeros((3, 1))]).reshape(-1).tolist()
    return info


def world_cloud(frame: KinectFrame, header: Header) -> PointCloud2:
    """The organised cloud in the world frame with rgb."""
    return arrays_to_cloud(frame.points_world, frame.rgb, header)


def pose_from_matrix(transform: np.ndarray) -> Pose:
    """(4, 4) rigid transform -> geometry_msgs/Pose."""
    pose = Pose()
    t = transform[:3, 3]
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in t)
    pose.orientation = rotation_to_quaternion(transform[:3, :3])
    return pose


def camera_pose(frame: KinectFrame, header: Header) -> PoseStamped:
    """Pose of the optical frame in the world frame."""
    return PoseStamped(header=header, pose=pose_from_matrix(frame.camera_to_world))
