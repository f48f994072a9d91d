"""perception_node: point clouds in, segments out.

Subscribes
    ``camera/depth/points`` (sensor_msgs/PointCloud2, SensorDataQoS)
Publishes
    ``segments`` (scene_interfaces/SegmentArray, reliable, depth 10)
Services
    ``segment_cloud`` (scene_interfaces/SegmentCloud)

Segmentation runs on a worker thread; a frame that arrives while the
worker is busy replaces the waiting one, so stale frames are dropped
rather than queued.
"""
from __future__ import annotations

import sys
import threading
from dataclasses import dataclass

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from scene_interfaces.msg import SegmentArray
from scene_interfaces.srv import SegmentCloud
from sensor_msgs.msg import PointCloud2

from .plane_clustering import PlaneClusteringParams, segment_planes_and_clusters
from .pointcloud2 import PointCloudFormatError, cloud_to_arrays
from .segment_conversion import segments_to_msg

METHOD = 'plane_removal_euclidean_clustering'

_PARAMETERS = {
    # name: (default, description)
    'max_points': (2_000_000, 'Largest cloud accepted, points; larger clouds are refused (bounded memory).'),
    'voxel_size': (0.02, 'Voxel edge of the downsampled cloud, metres (> 0).'),
    'plane_distance': (0.03, 'RANSAC inlier distance of a plane, metres (> 0).'),
    'max_planes': (8, 'Most large planes removed before clustering (>= 0).'),
    'min_plane_points': (3000, 'Fewest points of a removed plane, at about 2 m range (>= 0).'),
    'cluster_eps': (0.05, 'DBSCAN neighbourhood radius of the Euclidean clustering, metres (> 0).'),
    'min_cluster_points': (10, 'DBSCAN core-point neighbourhood size, voxels (>= 0).'),
    'min_segment_points': (200, 'Fewest points of a reported segment (>= 0).'),
    'seed': (0, 'Seed of the RANSAC sampler.'),
}


@dataclass(frozen=True)
class PerceptionConfig:
    """Parameters of the node, read once and handed to the core."""

    max_points: int
    segmentation: PlaneClusteringParams


def _config_from(values: dict) -> PerceptionConfig:
    seg = PlaneClusteringParams(**{k: v for k, v in values.items() if k != 'max_points'})
    if values['max_points'] <= 0:
        raise ValueError(f"max_points: expected > 0, got {values['max_points']}")
    return PerceptionConfig(int(values['max_points']), seg)


class PerceptionNode(Node):
    """Segment incoming clouds and publish the segments."""

    def __init__(self):
        super().__init__('perception_node')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        self.config = _config_from(self._parameter_values())
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._publisher = self.create_publisher(SegmentArray, 'segments', 10)
        self.create_subscription(PointCloud2, 'camera/depth/points', self._on_cloud,
                                 qos_profile_sensor_data)
        self.create_service(SegmentCloud, 'segment_cloud', self._on_segment_cloud,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self._pending = None
        self._dropped = 0
        self._wake = threading.Condition()
        self._running = True
        self._worker = threading.Thread(target=self._work, name='segmentation', daemon=True)
        self._worker.start()
        self.get_logger().info('segmenting camera/depth/points into segments')

    def _parameter_values(self, overrides=()) -> dict:
        values = {name: self.get_parameter(name).value for name in _PARAMETERS}
        values.update({p.name: p.value for p in overrides})
        return values

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            config = _config_from(self._parameter_values(params))
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.config = config
        return SetParametersResult(successful=True)

    def _on_cloud(self, msg: PointCloud2):
        with self._wake:
            if self._pending is not None:
                self._dropped += 1
                self.get_logger().debug(f'busy: dropped a stale frame ({self._dropped} so far)')
            self._pending = msg
            self._wake.notify()

    def _work(self):
        while True:
            with self._wake:
                while self._pending is None and self._running:
                    self._wake.wait()
                if not self._running:
                    return
                msg, self._pending = self._pending, None
            try:
                segments = self.segment(msg)
            except (PointCloudFormatError, ValueError) as exc:
                self.get_logger().warning(f'dropped a cloud: {exc}', throttle_duration_sec=5.0)
                continue
            if not self.context.ok():
                return  # shutting down: the publisher is gone
            self._publisher.publish(segments)

    def segment(self, msg: PointCloud2) -> SegmentArray:
        """Segment one cloud (raises PointCloudFormatError / ValueError on bad input)."""
        config = self.config
        arrays = cloud_to_arrays(msg, max_points=config.max_points)
        result = segment_planes_and_clusters(arrays.points, config.segmentation)
        out = segments_to_msg(result.segments, msg.header, arrays.points.shape[:2], METHOD)
        self.get_logger().debug(f'{len(out.segments)} segments')
        return out

    def _on_segment_cloud(self, request, response):
        try:
            response.segments = self.segment(request.cloud)
        except (PointCloudFormatError, ValueError) as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success = True
        response.message = f'{len(response.segments.segments)} segments'
        return response

    def destroy_node(self):
        with self._wake:
            self._running = False
            self._wake.notify()
        self._worker.join(timeout=5.0)
        return super().destroy_node()


def main(args=None):
    rclpy.init(args=args)
    node = executor = None
    try:
        node = PerceptionNode()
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
