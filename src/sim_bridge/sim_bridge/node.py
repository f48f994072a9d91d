"""sim_bridge: the simulated robot's sensors and world.

Publishes (all at ``rate_hz``)
    ``camera/depth/points``  sensor_msgs/PointCloud2 (x, y, z, rgb; world frame;
                             NaN where there is no return), SensorDataQoS
    ``camera/color/image_raw``  sensor_msgs/Image rgb8, SensorDataQoS
    ``camera/depth/image_raw``  sensor_msgs/Image 32FC1 metres, SensorDataQoS
    ``camera/camera_info``      sensor_msgs/CameraInfo, SensorDataQoS
    ``camera/pose``             geometry_msgs/PoseStamped, optical frame in world
Services
    ``reset_scene``  std_srvs/Trigger: rebuild the world from scratch
"""
from __future__ import annotations

import sys
import threading
from dataclasses import dataclass

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header
from std_srvs.srv import Trigger

from . import image_conversion
from .kinect import SimulatedKinect, look_at
from .tabletop_world import TabletopWorld

_PARAMETERS = {
    'rate_hz': (5.0, 'Publication rate of the camera topics, Hz (0 < rate <= 30).'),
    'frame_id': ('world', 'Frame of the clouds and poses (z up).'),
    'camera_eye': ([0.3, -0.3, 1.6], 'Camera position [x, y, z], metres, world frame.'),
    'camera_target': ([2.0, 0.0, 0.74], 'Point the camera looks at [x, y, z], metres, world frame.'),
    'noise': (True, 'Apply the Kinect depth noise and disparity quantisation.'),
    'seed': (0, 'Seed of the depth noise.'),
    'publish_images': (True, 'Also publish the colour and depth images and camera info.'),
}


@dataclass(frozen=True)
class SimBridgeConfig:
    """Parameters of the node, read once at start-up."""

    rate_hz: float
    frame_id: str
    camera_eye: tuple
    camera_target: tuple
    noise: bool
    seed: int
    publish_images: bool

    def __post_init__(self):
        if not 0.0 < self.rate_hz <= 30.0:
            raise ValueError(f'rate_hz: expected (0, 30] Hz, got {self.rate_hz}')
        for name in ('camera_eye', 'camera_target'):
            if len(getattr(self, name)) != 3:
                raise ValueError(f'{name}: expected [x, y, z] metres, got {getattr(self, name)}')


class SimBridgeNode(Node):
    """Render the tabletop world with the simulated Kinect and publish it."""

    def __init__(self):
        super().__init__('sim_bridge')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        values = {name: self.get_parameter(name).value for name in _PARAMETERS}
        values['camera_eye'] = tuple(float(v) for v in values['camera_eye'])
        values['camera_target'] = tuple(float(v) for v in values['camera_target'])
        self.config = SimBridgeConfig(**values)

        self._lock = threading.Lock()
        self._frames = 0
        self._build_world()
        self._cloud_pub = self.create_publisher(PointCloud2, 'camera/depth/points',
                                                qos_profile_sensor_data)
        self._rgb_pub = self.create_publisher(Image, 'camera/color/image_raw', qos_profile_sensor_data)
        self._depth_pub = self.create_publisher(Image, 'camera/depth/image_raw', qos_profile_sensor_data)
        self._info_pub = self.create_publisher(CameraInfo, 'camera/camera_info', qos_profile_sensor_data)
        self._pose_pub = self.create_publisher(PoseStamped, 'camera/pose', 10)
        self.create_timer(1.0 / self.config.rate_hz, self._on_timer,
                          callback_group=MutuallyExclusiveCallbackGroup())
        self.create_service(Trigger, 'reset_scene', self._on_reset,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info(f'publishing camera/depth/points at {self.config.rate_hz} Hz')

    def _build_world(self):
        self._world = TabletopWorld()
        self._kinect = SimulatedKinect(self._world.client_id, noise=self.config.noise,
                                       random_state=self.config.seed)
        self._camera_pose = look_at(np.asarray(self.config.camera_eye),
                                    np.asarray(self.config.camera_target))

    def _on_timer(self):
        with self._lock:
            frame = self._kinect.capture(self._camera_pose)
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=self.config.frame_id)
        self._cloud_pub.publish(image_conversion.world_cloud(frame, header))
        self._pose_pub.publish(image_conversion.camera_pose(frame, header))
        if self.config.publish_images:
            optical = Header(stamp=header.stamp, frame_id='camera_optical_frame')
            self._rgb_pub.publish(image_conversion.rgb_image(frame, optical))
            self._depth_pub.publish(image_conversion.depth_image(frame, optical))
            self._info_pub.publish(image_conversion.camera_info(self._kinect.intrinsics, optical))
        self._frames += 1
        self.get_logger().debug(f'frame {self._frames}')

    def _on_reset(self, request, response):
        with self._lock:
            self._world.close()
            self._build_world()
        response.success, response.message = True, 'world rebuilt'
        return response

    def destroy_node(self):
        with self._lock:
            self._world.close()
        return super().destroy_node()


def main(args=None):
    rclpy.init(args=args)
    node = executor = None
    try:
        node = SimBridgeNode()
        executor = MultiThreadedExecutor(num_threads=2)
        executor.add_node(node)
        executor.spin()
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
