"""A simulated Microsoft Kinect (the sensor of the thesis's data, Sec. 5.1).

The camera renders RGB, depth and a segmentation mask with PyBullet's
software renderer, then degrades the depth the way a structured-light
sensor does:

* valid range 0.8-3.5 m, NaN outside it (no return);
* axial noise whose standard deviation grows with the square of the
  distance, sigma_z = 1.425e-3 * z**2 m (Khoshelham and Elberink, 2012,
  "Accuracy and resolution of Kinect depth data", Sensors 12(2));
* quantisation of the disparity to 1/8 pixel of the native 640-pixel
  image (whatever size is rendered), so that depth steps grow with distance
  as they do on the real sensor (baseline 7.5 cm).

Points are returned in the world frame (z up) and in the camera's optical
frame (x right, y down, z forward), as ROS REP 103 names it.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pybullet as pb

#: Kinect v1 projector-camera baseline, metres.
KINECT_BASELINE_M = 0.075
#: Disparity quantisation step of the Kinect v1, pixels.
KINECT_DISPARITY_STEP_PX = 1.0 / 8.0
#: Coefficient of the axial noise model sigma_z = k * z**2, 1/metres.
KINECT_NOISE_COEFF_PER_M = 1.425e-3
#: Width of the Kinect's depth image, pixels: the disparity is quantised at this
#: resolution even when a smaller image is rendered (the sensor does not change).
KINECT_NATIVE_WIDTH_PX = 640

# Near and far planes of the render itself (the sensor's range is applied after).
_RENDER_NEAR_M = 0.05
_RENDER_FAR_M = 12.0


class KinectIntrinsics(NamedTuple):
    """Pinhole intrinsics of the depth camera, pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def matrix(self) -> np.ndarray:
        """Return K, the (3, 3) camera matrix of sensor_msgs/CameraInfo."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


class KinectFrame(NamedTuple):
    """One capture of the simulated Kinect.

    Attributes
    ----------
    rgb : (h, w, 3) uint8
        Colour image.
    depth : (h, w) float32, metres
        Depth along the optical axis, NaN where the sensor has no return.
    points_camera : (h, w, 3) float32, metres
        Organised cloud in the optical frame; NaN where depth is NaN.
    points_world : (h, w, 3) float32, metres
        The same cloud in the world frame (z up).
    body_uid : (h, w) int32
        PyBullet body unique id seen at each pixel, -1 for background.
    link_index : (h, w) int32
        Link of that body (-1 for the base), -1 for background.
    camera_to_world : (4, 4) float64
        Pose of the optical frame in the world frame.
    """

    rgb: np.ndarray
    depth: np.ndarray
    points_camera: np.ndarray
    points_world: np.ndarray
    body_uid: np.ndarray
    link_index: np.ndarray
    camera_to_world: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(h, w) bool: pixels with a depth return."""
        return np.isfinite(self.depth)


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Pose of an optical frame at ``eye`` looking at ``target``.

    Parameters
    ----------
    eye, target : (3,) float, metres
        Camera position and the point it looks at, world frame.
    up : (3,) float
        World direction that appears up in the image.

    Returns
    -------
    (4, 4) float64
        Camera-to-world transform; columns are the optical x (right),
        y (down) and z (forward) axes and the position.
    """
    eye = np.asarray(eye, dtype=float)
    target = np.asarray(target, dtype=float)
    up = np.asarray(up, dtype=float)
    if eye.shape != (3,) or target.shape != (3,) or up.shape != (3,):
        raise ValueError('eye, target, up: expected (3,) float metres each')
    forward = target - eye
    norm = np.linalg.norm(forward)
    if norm < 1e-9:
        raise ValueError('eye and target coincide: the camera has no viewing direction')
    forward /= norm
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9:
        raise ValueError('up is parallel to the viewing direction')
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = right, down, forward, eye
    return pose


class SimulatedKinect:
    """Render a Kinect-like RGB-D frame from a PyBullet world.

    Parameters
    ----------
    client_id : int
        PyBullet physics client to render from (passed on every call).
    width, height : int
        Image size, pixels (Kinect: 640 x 480).
    horizontal_fov_deg : float
        Horizontal field of view, degrees (Kinect: about 57; the vertical
        one follows from square pixels, about 44).
    min_range_m, max_range_m : float
        Valid depth range, metres; returns outside it are NaN.
    noise : bool
        Apply the axial noise and disparity quantisation.
    random_state : int or numpy.random.Generator, optional
        Seed of the depth noise.
    """

    def __init__(self, client_id, width=640, height=480, horizontal_fov_deg=57.0,
                 min_range_m=0.8, max_range_m=3.5, noise=True, random_state=None):
        if width <= 0 or height <= 0:
            raise ValueError(f'width, height: expected positive pixels, got {width}x{height}')
        if not 0.0 < horizontal_fov_deg < 180.0:
            raise ValueError(f'horizontal_fov_deg: expected (0, 180) degrees, got {horizontal_fov_deg}')
        if not 0.0 <= min_range_m < max_range_m:
            raise ValueError(f'range: expected 0 <= min_range_m < max_range_m metres, '
                             f'got {min_range_m}, {max_range_m}')
        self.client_id = client_id
        self.width = int(width)
        self.height = int(height)
        self.horizontal_fov_deg = float(horizontal_fov_deg)
        self.min_range_m = float(min_range_m)
        self.max_range_m = float(max_range_m)
        self.noise = bool(noise)
        self._rng = np.random.default_rng(random_state)
        fx = (self.width / 2.0) / math.tan(math.radians(self.horizontal_fov_deg) / 2.0)
        self.intrinsics = KinectIntrinsics(self.width, self.height, fx, fx,
                                           self.width / 2.0, self.height / 2.0)
        self.vertical_fov_deg = math.degrees(2.0 * math.atan((self.height / 2.0) / fx))
        self._projection = pb.computeProjectionMatrixFOV(
            fov=self.vertical_fov_deg, aspect=self.width / self.height,
            nearVal=_RENDER_NEAR_M, farVal=_RENDER_FAR_M)
        # Pixel-centre rays of the optical frame, reused by every capture.
        u = (np.arange(self.width) + 0.5 - self.intrinsics.cx) / fx
        v = (np.arange(self.height) + 0.5 - self.intrinsics.cy) / fx
        self._ray_x, self._ray_y = np.meshgrid(u.astype(np.float32), v.astype(np.float32))

    def capture(self, camera_to_world: np.ndarray) -> KinectFrame:
        """Render one frame from a camera pose.

        Parameters
        ----------
        camera_to_world : (4, 4) float
            Optical-frame pose, e.g. from :func:`look_at`.

        Returns
        -------
        KinectFrame
        """
        pose = np.asarray(camera_to_world, dtype=float)
        if pose.shape != (4, 4):
            raise ValueError(f'camera_to_world: expected (4, 4), got {pose.shape}')
        eye = pose[:3, 3]
        target = eye + pose[:3, 2]
        up = -pose[:3, 1]
        view = pb.computeViewMatrix(eye.tolist(), target.tolist(), up.tolist())
        _, _, rgba, zbuf, seg = pb.getCameraImage(
            self.width, self.height, viewMatrix=view, projectionMatrix=self._projection,
            renderer=pb.ER_TINY_RENDERER,
            flags=pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
            physicsClientId=self.client_id)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3].copy()
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(self.height, self.width)
        seg = np.asarray(seg, dtype=np.int64).reshape(self.height, self.width)
        depth = self._depth_from_buffer(zbuf)
        body_uid = np.where(seg >= 0, seg & ((1 << 24) - 1), -1).astype(np.int32)
        link_index = np.where(seg >= 0, (seg >> 24) - 1, -1).astype(np.int32)
        points_camera = np.stack([self._ray_x * depth, self._ray_y * depth, depth], axis=-1)
        rot = pose[:3, :3].astype(np.float32)
        points_world = points_camera @ rot.T + pose[:3, 3].astype(np.float32)
        return KinectFrame(rgb, depth, points_camera, points_world.astype(np.float32),
                           body_uid, link_index, pose)

    def _depth_from_buffer(self, zbuf: np.ndarray) -> np.ndarray:
        """Metric depth with the sensor's range, noise and quantisation, float32 metres."""
        near, far = _RENDER_NEAR_M, _RENDER_FAR_M
        depth = far * near / (far - (far - near) * zbuf)
        depth[zbuf >= 1.0] = np.nan  # background: nothing within the render range
        if self.noise:
            depth = depth + self._rng.normal(size=depth.shape) * KINECT_NOISE_COEFF_PER_M * depth ** 2
            native_fx = (KINECT_NATIVE_WIDTH_PX / 2.0) / math.tan(
                math.radians(self.horizontal_fov_deg) / 2.0)
            focal_baseline = native_fx * KINECT_BASELINE_M
            disparity = focal_baseline / depth
            disparity = np.round(disparity / KINECT_DISPARITY_STEP_PX) * KINECT_DISPARITY_STEP_PX
            with np.errstate(divide='ignore', invalid='ignore'):
                depth = focal_baseline / disparity
        depth[~((depth >= self.min_range_m) & (depth <= self.max_range_m))] = np.nan
        return depth.astype(np.float32)
