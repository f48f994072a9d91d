"""sim_bridge: the simulated robot's sensors and world.

Publishes (all at ``rate_hz``, with one header stamp per frame)
    ``camera/depth/points``  sensor_msgs/PointCloud2 (x, y, z, rgb; world frame;
                             NaN where there is no return), SensorDataQoS
    ``camera/color/image_raw``  sensor_msgs/Image rgb8, SensorDataQoS
    ``camera/depth/image_raw``  sensor_msgs/Image 32FC1 metres, SensorDataQoS
    ``camera/camera_info``      sensor_msgs/CameraInfo, SensorDataQoS
    ``camera/pose``             geometry_msgs/PoseStamped, optical frame in world; reliable,
                                depth 10
    ``sim/ground_truth``        scene_interfaces/SceneGroundTruth, per pixel of the cloud
                                with the same stamp; reliable, transient local (latched),
                                depth 1; for evaluation only
Services (one at a time, in the order served, whoever calls; the camera keeps publishing
while they run; an edit applies to the scene current when it is served, which its answer's
``scene_id`` names: another client may have loaded a new one meanwhile)
    ``reset_scene``    std_srvs/Trigger: rebuild the current scene from its description
    ``load_scene``     scene_interfaces/LoadScene: a scene file (``path``) or JSON
    ``generate_scene`` scene_interfaces/GenerateScene: a procedural room by type and seed
    ``add_object``     scene_interfaces/AddObject: one object, an item of the scene format
                       (docs/scene_format.md), as JSON
    ``remove_object``  scene_interfaces/RemoveObject: an object by its id
    ``set_camera_pose`` scene_interfaces/SetCameraPose: move the camera (eye and look-at
                       point); the same as setting the camera parameters
    ``check_placement_stability`` scene_interfaces/CheckPlacementStability: drop a scene
                       object (``object_id``; ``pose`` is its bottom-centre frame) or a cloud
                       (``object.cloud``, in the object's own frame, placed by ``pose``) in a
                       private copy of the scene and report whether it stays
Moving the camera
    call ``set_camera_pose``, or set the parameters ``camera_eye`` and/or ``camera_target``
    (``ros2 param set``); a pose outside the room or inside furniture (in the tabletop demo
    room: behind its walls, above them or inside the table or an object), or one that is
    not finite, is refused with the reason.
"""
from __future__ import annotations

import json
import threading
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped
from perception_node.pointcloud2 import cloud_to_arrays
from perception_node.callback_guard import (guard_parameter_services, guarded, guarded_callback,
                                            guarded_parameters)
from perception_node.parameter_conversion import ParameterSpec, declare_parameters
from perception_node.run_node import run_node
from perception_node.service_qos import SERVICE_QUEUE
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import InvalidHandle
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from scene_interfaces.msg import SceneGroundTruth
from scene_interfaces.srv import (AddObject, CheckPlacementStability, GenerateScene,
                                  LoadScene, RemoveObject, SetCameraPose)
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header
from std_srvs.srv import Trigger

from . import image_conversion
from .ground_truth_conversion import ground_truth_message
from .scene_format import ROOM_TYPES, SceneError
from .simulator import Simulator
from .tabletop_world import DEFAULT_CAMERA_EYE, DEFAULT_CAMERA_TARGET

#: The parameters: only the camera's change at run time (read-only: the others are read at
#: start-up, a change of them is refused).
_PARAMETERS = {
    'rate_hz': ParameterSpec(5.0, 'Publication rate of the camera topics, Hz (0 < rate <= 30).',
                             read_only=True),
    'frame_id': ParameterSpec('world', 'Frame of the clouds and poses (z up; a tf2 frame name: '
                                       'not empty, no leading "/").', read_only=True,
                              constraints='not empty (nor blank), no leading "/"'),
    'camera_eye': ParameterSpec(
        [float(v) for v in DEFAULT_CAMERA_EYE],
        'Camera position [x, y, z], metres, world frame; at start-up, the tabletop demo room\'s '
        'camera (inside its walls, 0.05-2.45 m high, not in the table; a start-up scene is shown '
        'from its own view instead).',
        constraints='3 finite values; inside the current room, not in furniture'),
    'camera_target': ParameterSpec([float(v) for v in DEFAULT_CAMERA_TARGET],
                                   'Point the camera looks at [x, y, z], metres, world frame.',
                                   constraints='3 finite values, not equal to camera_eye'),
    'noise': ParameterSpec(True, 'Apply the Kinect depth noise and disparity quantisation.',
                           read_only=True),
    'seed': ParameterSpec(0, 'Seed of the depth noise (>= 0).', low=0, read_only=True),
    'publish_images': ParameterSpec(True, 'Also publish the colour and depth images and camera '
                                          'info.', read_only=True),
    'publish_ground_truth': ParameterSpec(True, 'Publish sim/ground_truth with every frame.',
                                          read_only=True),
    'textures': ParameterSpec(True, 'Procedural textures on floors, walls, wood and fabric of '
                                    'scenes (about 15 % of the render time).', read_only=True),
    'scene_file': ParameterSpec('', 'Scene file to load at start-up (empty: see room_type).',
                                read_only=True),
    'room_type': ParameterSpec('', 'Room to generate at start-up when scene_file is empty: '
                                   'office, kitchen, living_room or bedroom (empty: the tabletop '
                                   'demo room).', read_only=True,
                               constraints=f'empty or one of {ROOM_TYPES} (another: the tabletop '
                                           'demo room, with an error logged)'),
    'room_seed': ParameterSpec(0, 'Layout seed of the generated start-up room (>= 0).', low=0,
                               read_only=True),
    'arrangement': ParameterSpec(0, 'Arrangement index of the generated start-up room (>= 0).',
                                 low=0, read_only=True),
}

#: Latched: a late subscriber gets the last ground truth.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Largest object cloud check_placement_stability accepts, points (a whole Kinect frame
#: is 307,200).
MAX_CLOUD_POINTS = 310_000
# What a bad request can raise; anything else is a bug, answered as an internal error (guarded).
_BAD_INPUT = (SceneError, ValueError, KeyError, OSError)


@dataclass(frozen=True)
class SimBridgeConfig:
    """Parameters of the node, read once at start-up (the camera can move later)."""

    rate_hz: float
    frame_id: str
    camera_eye: tuple
    camera_target: tuple
    noise: bool
    seed: int
    publish_images: bool
    publish_ground_truth: bool
    textures: bool
    scene_file: str
    room_type: str
    room_seed: int
    arrangement: int

    def __post_init__(self):
        if not 0.0 < self.rate_hz <= 30.0:
            raise ValueError(f'rate_hz: expected (0, 30] Hz, got {self.rate_hz}')
        if not self.frame_id.strip() or self.frame_id.startswith('/'):   # RViz drops '' frames
            raise ValueError(f'frame_id: expected a tf2 frame name (not empty, no leading "/"), '
                             f'got {self.frame_id!r}')
        for name in ('camera_eye', 'camera_target'):
            if len(getattr(self, name)) != 3:
                raise ValueError(f'{name}: expected [x, y, z] metres, got {getattr(self, name)}')
        if self.room_seed < 0 or self.arrangement < 0:
            raise ValueError(f'room_seed, arrangement: expected >= 0, got {self.room_seed}, '
                             f'{self.arrangement}')
        if self.seed < 0:   # numpy's Generator said only 'expected non-negative integer'
            raise ValueError(f'seed: expected >= 0, got {self.seed}')


def _error_text(exc: BaseException) -> str:
    return str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)


class SimBridgeNode(Node):
    """Render the current world with the simulated Kinect and publish it with its truth."""

    def __init__(self):
        # before Node.__init__: the overrides below may be called from it
        self._parameters_lock = threading.RLock()
        super().__init__('sim_bridge')
        values = declare_parameters(self, _PARAMETERS)
        values['camera_eye'] = tuple(float(v) for v in values['camera_eye'])
        values['camera_target'] = tuple(float(v) for v in values['camera_target'])
        self.config = SimBridgeConfig(**values)

        self._frames = 0
        c = self.config
        # With a start-up scene the camera goes to a view of that room and the parameters are
        # set to it: camera_eye/camera_target are the demo room's camera, checked there, only
        # when the node stays in it (a camera of the office was refused as 'outside the
        # tabletop demo room')
        start_scene = bool(c.scene_file or c.room_type)
        eye, target = ((DEFAULT_CAMERA_EYE, DEFAULT_CAMERA_TARGET) if start_scene
                       else (c.camera_eye, c.camera_target))
        self._sim = Simulator(eye, target, noise=c.noise, seed=c.seed, textures=c.textures)
        self._load_start_scene()
        if start_scene and not np.allclose([c.camera_eye, c.camera_target],
                                           [DEFAULT_CAMERA_EYE, DEFAULT_CAMERA_TARGET]):
            self.get_logger().warning(
                f'camera_eye/camera_target {list(c.camera_eye)}/{list(c.camera_target)} not used: '
                f'they are the start camera of the tabletop demo room; {self._sim.scene_id} is '
                f'shown from its own view (move the camera with set_camera_pose)')
        self._cloud_pub = self.create_publisher(PointCloud2, 'camera/depth/points',
                                                qos_profile_sensor_data)
        self._rgb_pub = self.create_publisher(Image, 'camera/color/image_raw', qos_profile_sensor_data)
        self._depth_pub = self.create_publisher(Image, 'camera/depth/image_raw', qos_profile_sensor_data)
        self._info_pub = self.create_publisher(CameraInfo, 'camera/camera_info', qos_profile_sensor_data)
        self._pose_pub = self.create_publisher(PoseStamped, 'camera/pose', 10)
        self._truth_pub = self.create_publisher(SceneGroundTruth, 'sim/ground_truth', LATCHED_QOS)
        log = self.get_logger()
        self.create_timer(1.0 / self.config.rate_hz,
                          guarded_callback(self._on_timer, log, 'camera timer'),
                          callback_group=MutuallyExclusiveCallbackGroup())
        services = MutuallyExclusiveCallbackGroup()
        for srv_type, name, callback in (
                (Trigger, 'reset_scene', self._on_reset),
                (LoadScene, 'load_scene', self._on_load),
                (GenerateScene, 'generate_scene', self._on_generate),
                (AddObject, 'add_object', self._on_add_object),
                (RemoveObject, 'remove_object', self._on_remove_object),
                (SetCameraPose, 'set_camera_pose', self._on_set_camera_pose),
                (CheckPlacementStability, 'check_placement_stability', self._on_check_stability)):
            self.create_service(srv_type, name, guarded(callback, log, name),
                                qos_profile=SERVICE_QUEUE, callback_group=services)
        self.add_on_set_parameters_callback(
            guarded_parameters(self._on_set_parameters, log, SetParametersResult))
        guard_parameter_services(self, SetParametersResult)
        self.get_logger().info(f'publishing camera/depth/points at {self.config.rate_hz} Hz '
                               f'from {self._sim.scene_id}')

    def _load_start_scene(self):
        """The scene of the parameters; on bad parameters, say why and keep the demo room."""
        c = self.config
        try:
            if c.scene_file:
                message = self._sim.load_file(c.scene_file)
            elif c.room_type:
                message = self._sim.generate(c.room_type, c.room_seed, c.arrangement)
            else:
                return
        except _BAD_INPUT as exc:
            self.get_logger().error(f'start-up scene refused, showing the tabletop demo: '
                                    f'{_error_text(exc)}')
            self._sync_camera_parameters()  # its default camera (the parameters' was not used)
            return
        self.get_logger().info(message)
        self._sync_camera_parameters()

    # ------------------------------------------------------------------ publishing

    def _on_timer(self):
        try:
            self._publish_frame()
        except InvalidHandle:
            # the node was destroyed under this worker thread while a frame was rendering:
            # spun by an executor that does not wait for running callbacks (Jazzy's
            # MultiThreadedExecutor, as a test may spin it); run_node, the node's main, waits
            return
        except _rclpy.RCLError:
            if not self.context.ok():
                return  # the same, one step earlier: the context shut down, publish failed
            raise

    def _publish_frame(self):
        """Render one Kinect frame and publish the cloud, the pose, images and ground truth."""
        capture = self._sim.capture()
        frame = capture.frame
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=self.config.frame_id)
        self._cloud_pub.publish(image_conversion.world_cloud(frame, header))
        self._pose_pub.publish(image_conversion.camera_pose(frame, header))
        if self.config.publish_images:
            optical = Header(stamp=header.stamp, frame_id='camera_optical_frame')
            self._rgb_pub.publish(image_conversion.rgb_image(frame, optical))
            self._depth_pub.publish(image_conversion.depth_image(frame, optical))
            self._info_pub.publish(image_conversion.camera_info(self._sim.intrinsics, optical))
        if self.config.publish_ground_truth:
            self._truth_pub.publish(ground_truth_message(capture, header))
        self._frames += 1
        self.get_logger().debug(f'frame {self._frames}')

    # ------------------------------------------------------------------ services

    def _answer(self, response, action, *args, camera_moved=False):
        """Run an edit of the simulator; bad input becomes success=False with the reason."""
        try:
            response.message = action(*args)
            response.success = True
        except _BAD_INPUT as exc:
            response.success, response.message = False, _error_text(exc)
            self.get_logger().warning(f'refused: {response.message}')
        else:
            self.get_logger().info(response.message)
            if camera_moved:
                self._sync_camera_parameters()
        if hasattr(response, 'scene_id'):
            response.scene_id = self._sim.scene_id
        return response

    def _sync_camera_parameters(self):
        """Make camera_eye / camera_target show the camera the simulator chose."""
        pose = self._sim.camera_pose
        eye, forward = pose[:3, 3], pose[:3, 2]
        self.set_parameters([Parameter('camera_eye', value=[float(v) for v in eye]),
                             Parameter('camera_target',
                                       value=[float(v) for v in eye + 2.0 * forward])])

    def _on_reset(self, request, response):
        return self._answer(response, self._sim.reset, camera_moved=True)

    def _on_load(self, request, response):
        if bool(request.path) == bool(request.scene_json):
            response.success = False
            response.message = 'set exactly one of path and scene_json'
            response.scene_id = self._sim.scene_id
            return response
        if request.path:
            return self._answer(response, self._sim.load_file, request.path, camera_moved=True)
        return self._answer(response, self._sim.load_json, request.scene_json, camera_moved=True)

    def _on_generate(self, request, response):
        self._answer(response, self._sim.generate, request.room_type, int(request.seed),
                     int(request.arrangement), camera_moved=True)
        if response.success:
            response.scene_json = self._sim.scene_json
        return response

    def _on_add_object(self, request, response):
        return self._answer(response, self._sim.add_object, request.object_json)

    def _on_remove_object(self, request, response):
        return self._answer(response, self._sim.remove_object, request.object_id)

    def _on_set_camera_pose(self, request, response):
        """Move the camera through its parameters, so that they always show where it is."""
        eye = [float(request.eye.x), float(request.eye.y), float(request.eye.z)]
        target = [float(request.target.x), float(request.target.y), float(request.target.z)]
        result = self.set_parameters_atomically([Parameter('camera_eye', value=eye),
                                                 Parameter('camera_target', value=target)])
        response.success = result.successful
        response.message = (f'camera at ({eye[0]:.2f}, {eye[1]:.2f}, {eye[2]:.2f}) m'
                            if result.successful else result.reason)
        pose = self._sim.camera_pose
        response.camera_pose = image_conversion.pose_from_matrix(pose)
        return response

    def _on_check_stability(self, request, response):
        p, q = request.pose.position, request.pose.orientation
        position, quaternion = (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)
        # 0 asks for the default; anything else (negative, NaN, too long) is checked
        kwargs = {}
        if request.duration_s != 0:
            kwargs['duration_s'] = float(request.duration_s)
        if request.max_displacement_m != 0:
            kwargs['max_displacement_m'] = float(request.max_displacement_m)

        def check():
            if request.object_id and request.object.cloud.fields:
                # the cloud was silently ignored for the scene object
                raise ValueError('object_id, object.cloud: give exactly one of them')
            if request.object_id:
                result = self._sim.check_stability(position, quaternion,
                                                   object_id=request.object_id, **kwargs)
            else:
                if not request.object.cloud.fields:
                    raise ValueError('set object_id or give the object as a cloud')
                points = cloud_to_arrays(request.object.cloud,
                                         max_points=MAX_CLOUD_POINTS).points.reshape(-1, 3)
                result = self._sim.check_stability(position, quaternion, points=points, **kwargs)
            response.stable = result.stable
            response.displacement_m = result.displacement_m
            response.rotation_rad = result.rotation_rad
            pose = Pose()
            (pose.position.x, pose.position.y, pose.position.z) = (float(v) for v in
                                                                    result.final_position)
            (pose.orientation.x, pose.orientation.y, pose.orientation.z,
             pose.orientation.w) = (float(v) for v in result.final_quaternion)
            response.final_pose = pose
            return (f'{"stable" if result.stable else "unstable"}: moved '
                    f'{result.displacement_m * 100:.1f} cm, turned '
                    f'{np.degrees(result.rotation_rad):.1f} deg')
        return self._answer(response, check)

    def _on_set_parameters(self, parameters):
        """Move the camera when camera_eye / camera_target change; refuse bad poses."""
        # the others are read-only: rclpy refuses them before this callback, also when set
        # together with the camera (accepted, they would be silently ignored)
        new = {p.name: p.value for p in parameters}
        if 'camera_eye' not in new and 'camera_target' not in new:
            return SetParametersResult(successful=True)
        eye = new.get('camera_eye', self.get_parameter('camera_eye').value)
        target = new.get('camera_target', self.get_parameter('camera_target').value)
        try:
            eye = np.asarray(list(eye), dtype=float)
            target = np.asarray(list(target), dtype=float)
            if eye.shape != (3,) or target.shape != (3,):
                raise ValueError('camera_eye, camera_target: expected [x, y, z] metres')
            message = self._sim.move_camera(eye, target)
        except (ValueError, TypeError) as exc:
            self.get_logger().warning(f'camera move refused: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        self.get_logger().info(message)
        return SetParametersResult(successful=True)

    def set_parameters(self, parameter_list):
        """rclpy's ``set_parameters``, one change of the node's parameters at a time."""
        with self._parameters_lock:
            return super().set_parameters(parameter_list)

    def set_parameters_atomically(self, parameter_list):
        """rclpy's ``set_parameters_atomically``, one change at a time.

        The camera parameters change from two threads: the parameter services' (``ros2 param
        set``, which calls this) and the scene services' (``set_camera_pose``, the camera of a
        loaded scene).  rclpy stores the values after the callback that moved the camera has
        returned, with no lock, so without this one the first of two changes at once could
        store its values after the second had moved the camera: the parameters named a
        camera the simulator did not have.
        """
        with self._parameters_lock:
            return super().set_parameters_atomically(parameter_list)

    def destroy_node(self):
        self._sim.close()
        return super().destroy_node()


def main(args=None):
    run_node(SimBridgeNode, 'sim_bridge', num_threads=2, args=args)


if __name__ == '__main__':
    main()
