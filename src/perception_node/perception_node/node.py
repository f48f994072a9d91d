"""perception_node: point clouds in, segments with their features out.

Subscribes
    ``camera/depth/points`` (sensor_msgs/PointCloud2, SensorDataQoS: best
    effort, a late cloud is worth nothing)
    ``camera/pose`` (geometry_msgs/PoseStamped, reliable, depth 10): the
    sensor position the features need (normals face it, the wall distance is
    measured around it).  Each cloud takes the pose of its own stamp
    (:mod:`perception_node.pose_history`: the nearest of the last 64 poses of
    the cloud's frame, waiting up to 0.2 s for one within 20 ms; a cloud
    with a zero stamp takes the latest, and so does every cloud while the
    latest pose is stamped zero), so a moving camera's frames are not
    described from a newer viewpoint; ``sensor_position`` stands in until a
    pose of the cloud's frame arrives.
Publishes
    ``segments`` (scene_interfaces/SegmentArray, reliable, depth 10): the
    segments of thesis Sec. 2.1 with the 52 Cornell node features and the
    Eq. 2.1 edge features, names travelling with the vectors
    ``segment_markers`` (visualization_msgs/MarkerArray, reliable, depth 1):
    each segment's points in its own colour, for RViz (only built while
    someone subscribes)
Services
    ``segment_cloud`` (scene_interfaces/SegmentCloud)

Segmentation runs on a worker thread; a frame that arrives while the
worker is busy replaces the waiting one, so stale frames are dropped
rather than queued, and memory holds at most one waiting cloud. Clouds
larger than ``max_points`` are refused before they are converted.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass, fields

import numpy as np
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from scene_interfaces.msg import SegmentArray
from scene_interfaces.srv import SegmentCloud
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from .marker_conversion import add_edges, segments_to_markers
from .parameter_conversion import ParameterSpec, declare_parameters
from .pipeline import PerceptionParams, segment_geometries, segment_scene
from .plane_clustering import PlaneClusteringParams, segment_planes_and_clusters
from .pointcloud2 import PointCloudFormatError, cloud_to_arrays
from .pose_history import PoseHistory
from .segment_conversion import segments_to_msg
from .callback_guard import (guard_parameter_services, guarded, guarded_callback,
                             guarded_parameters)
from .run_node import run_node
from .service_qos import SERVICE_QUEUE

METHODS = {'region_growing': 'smoothness_region_growing',
           'plane_clustering': 'plane_removal_euclidean_clustering'}
RG_PREFIX = 'region_growing.'
#: Largest |x|, |y| or |z| of a finite point, metres: a range camera sees a few metres; a
#: cloud of 1e30 m (or one in millimetres of a large hall) is no cloud in metres, and
#: 1e20 m overflows the voxel keys of the segmenters.
MAX_COORDINATE_M = 1e4
#: A camera pose this close to a cloud's stamp is the cloud's own (seconds; a 30 Hz
#: Kinect's frames are 33 ms apart).
POSE_TOLERANCE_S = 0.02
#: Longest wait of a cloud for its own pose, still on its way (seconds).
POSE_WAIT_S = 0.2

#: The choices of ``method``, for its descriptor.
_METHOD_CHOICES = ' or '.join(f'"{m}"' for m in METHODS)

_PARAMETERS = {
    'method': ParameterSpec('region_growing', 'Segmenter: "region_growing" (thesis Sec. 2.1, with '
                                              'the Cornell features) or "plane_clustering" (RANSAC '
                                              'planes + DBSCAN, no features).',
                            constraints=f'one of {_METHOD_CHOICES}'),
    'max_points': ParameterSpec(2_000_000, 'Largest cloud accepted, points (>= 1); larger clouds '
                                           'are refused (bounded memory).', low=1),
    'sensor_position': ParameterSpec(
        [0.0, 0.0, 1.6], 'Sensor position [x, y, z] in the cloud frame, metres (finite, within '
                         f'{MAX_COORDINATE_M:.0f} m), used until camera/pose gives one.',
        constraints=f'3 finite values, each within [-{MAX_COORDINATE_M:.0f}, '
                    f'{MAX_COORDINATE_M:.0f}] m'),
    'marker_stride': ParameterSpec(8, 'Draw every n-th point of each segment in segment_markers '
                                      '(>= 1).', low=1),
    'voxel_size': ParameterSpec(0.02, 'plane_clustering: voxel edge of the downsampled cloud, '
                                      'metres (finite, > 0).'),
    'plane_distance': ParameterSpec(0.03, 'plane_clustering: RANSAC inlier distance of a plane, '
                                          'metres (finite, > 0).'),
    'max_planes': ParameterSpec(8, 'plane_clustering: most large planes removed before '
                                   'clustering (>= 0).', low=0),
    'min_plane_points': ParameterSpec(3000, 'plane_clustering: fewest points of a removed plane '
                                            '(>= 0).', low=0),
    'cluster_eps': ParameterSpec(0.05, 'plane_clustering: DBSCAN neighbourhood radius, metres '
                                       '(finite, > 0).'),
    'min_cluster_points': ParameterSpec(10, 'plane_clustering: DBSCAN core-point neighbourhood '
                                            'size (>= 0).', low=0),
    'min_segment_points': ParameterSpec(200, 'plane_clustering: fewest points of a reported '
                                             'segment (>= 0).', low=0),
    'seed': ParameterSpec(0, 'plane_clustering: seed of the RANSAC sampler (>= 0).', low=0),
}
#: The region-growing parameters (``region_growing.<name>``; defaults from PerceptionParams):
#: description and range, as RegionGrowing._check_params and PerceptionParams check them.
_RG_SPECS = {
    'angle_threshold_deg': dict(description='Largest normal angle between neighbours of a '
                                            'region, degrees (0, 90).'),
    'curvature_threshold': dict(description='Largest surface variation of a point that '
                                            'propagates growth, (0, 1/3].'),
    'distance_threshold_m': dict(description='Euclidean continuity between neighbours, metres '
                                             '(finite, > 0).'),
    'distance_threshold_quadratic': dict(description='Range-dependent continuity term, '
                                                     '1/metres (finite, >= 0).', low=0.0),
    'min_segment_size': dict(description='Fewest points of a segment (>= 1, <= '
                                         'max_segment_size).', low=1,
                             constraints='<= region_growing.max_segment_size'),
    'max_segment_size': dict(description='Most points of a segment (>= min_segment_size).',
                             low=1, constraints='>= region_growing.min_segment_size'),
    'stride': dict(description='Grow on every n-th row and column of an organised cloud '
                               '(>= 1).', low=1),
    'window': dict(description='Odd normal-estimation window on that grid, pixels (>= 3).',
                   low=3, step=2),
    'adaptive_range_m': dict(description='Range beyond which the window grows with range, '
                                         'metres (finite, >= 0; 0: off).', low=0.0),
    'max_window_scale': dict(description='Largest growth of the window (finite, >= 1).',
                             low=1.0),
    'relaxed_curvature_threshold': dict(description='Second-pass curvature threshold for small '
                                                    'curved objects [0, 1/3] (0: off).',
                                        low=0.0, high=1.0 / 3.0),
    'relaxed_angle_threshold_deg': dict(description='Second-pass normal-angle threshold, '
                                                    'degrees (0, 90).'),
    'absorb_rounds': dict(description='Rings of border points regions absorb (>= 0).', low=0),
    'cluster_remainder': dict(description='Group what no region took by continuity alone.'),
    'voxel_size_m': dict(description='Unorganised clouds: voxel edge, metres (finite, >= 0; '
                                     '0: none).', low=0.0),
    'radius_m': dict(description='Unorganised clouds: neighbourhood radius, metres (finite, '
                                 '> 0).'),
    'max_nn': dict(description='Unorganised clouds: most neighbours per point (>= 3).', low=3),
    'feature_stride': dict(description='Feature statistics from every n-th row and column '
                                       '(>= 1).', low=1),
    'edge_features': dict(description='Compute the Eq. 2.1 edge features.'),
    'edge_max_points': dict(description='Points per segment in the edge closest-point search '
                                        '(>= 1).', low=1),
}


@dataclass(frozen=True)
class PerceptionConfig:
    """Parameters of the node, read once and handed to the core."""

    method: str
    max_points: int
    sensor_position: tuple
    marker_stride: int
    segmentation: PlaneClusteringParams
    perception: PerceptionParams


def _stamp_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` as integer nanoseconds, whatever its values.

    Not ``rclpy.time.Time.from_msg``: it raises ``ValueError('Seconds value must not be
    negative')`` for a stamp before 1970 (``sec`` is an int32), which refused such a cloud
    with that bare sentence and logged such a pose as an unexpected error; the stamp only
    orders poses and clouds here, so any value does.
    """
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _config_from(values: dict) -> PerceptionConfig:
    if values['method'] not in METHODS:
        raise ValueError(f"method: expected one of {sorted(METHODS)}, got {values['method']!r}")
    if values['max_points'] <= 0:
        raise ValueError(f"max_points: expected > 0, got {values['max_points']}")
    position = tuple(float(v) for v in values['sensor_position'])
    # bounded as camera/pose is: 1e30 m was accepted as a viewpoint
    if len(position) != 3 or not np.all(np.abs(position) <= MAX_COORDINATE_M):
        raise ValueError(f'sensor_position: expected [x, y, z] finite metres within '
                         f'{MAX_COORDINATE_M:.0f} m, got {position}')
    if values['marker_stride'] < 1:
        raise ValueError(f"marker_stride: expected >= 1, got {values['marker_stride']}")
    plane_names = {f.name for f in fields(PlaneClusteringParams)}
    seg = PlaneClusteringParams(**{k: v for k, v in values.items() if k in plane_names})
    rg = PerceptionParams(**{k[len(RG_PREFIX):]: v for k, v in values.items()
                             if k.startswith(RG_PREFIX)})
    return PerceptionConfig(values['method'], int(values['max_points']), position,
                            int(values['marker_stride']), seg, rg)


def _all_parameters() -> dict:
    """Every parameter of the node, ``{name: ParameterSpec}``."""
    out = dict(_PARAMETERS)
    for name, default in PerceptionParams().as_dict().items():
        out[RG_PREFIX + name] = ParameterSpec(default, **_RG_SPECS[name])
    return out


class PerceptionNode(Node):
    """Segment incoming clouds and publish the segments, their features and markers."""

    def __init__(self):
        super().__init__('perception_node')
        self._param_specs = _all_parameters()
        self.config = _config_from(declare_parameters(self, self._param_specs))
        log = self.get_logger()
        self.add_on_set_parameters_callback(
            guarded_parameters(self._on_set_parameters, log, SetParametersResult))
        guard_parameter_services(self, SetParametersResult)

        self._publisher = self.create_publisher(SegmentArray, 'segments', 10)
        self._markers = self.create_publisher(MarkerArray, 'segment_markers', 1)
        self.create_subscription(PointCloud2, 'camera/depth/points',
                                 guarded_callback(self._on_cloud, log, 'camera/depth/points'),
                                 qos_profile_sensor_data)
        self.create_subscription(PoseStamped, 'camera/pose',
                                 guarded_callback(self._on_pose, log, 'camera/pose'), 10)
        self.create_service(SegmentCloud, 'segment_cloud',
                            guarded(self._on_segment_cloud, log, 'segment_cloud'),
                            qos_profile=SERVICE_QUEUE,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self._poses = PoseHistory()
        self._pending = None
        self._dropped = 0
        self._wake = threading.Condition()
        self._running = True
        self._stopping = False
        self._worker = threading.Thread(target=self._work, name='segmentation', daemon=True)
        self._worker.start()
        self.get_logger().info(f'segmenting camera/depth/points into segments '
                               f'({self.config.method})')

    def _parameter_values(self, overrides=()) -> dict:
        values = {name: self.get_parameter(name).value for name in self._param_specs}
        values.update({p.name: p.value for p in overrides})
        return values

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            config = _config_from(self._parameter_values(params))
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.config = config
        return SetParametersResult(successful=True)

    def _on_pose(self, msg: PoseStamped):
        p = msg.pose.position
        position = np.array([p.x, p.y, p.z])
        # kept, one NaN pose made every later cloud and segment_cloud request fail
        if not np.isfinite(position).all() or np.abs(position).max() > MAX_COORDINATE_M:
            self.get_logger().warning(
                f'camera/pose: ignored position {position.tolist()} (expected finite metres '
                f'within {MAX_COORDINATE_M:.0f} m); keeping the last good one',
                throttle_duration_sec=5.0)
            return
        self._poses.add(msg.header.frame_id, _stamp_ns(msg.header.stamp),
                        position)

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
            if not self.context.ok():
                return  # shutting down: the publishers are gone
            try:
                self._segment_and_publish(msg)
            except (PointCloudFormatError, ValueError, TypeError) as exc:
                self.get_logger().warning(f'dropped a cloud: {exc}', throttle_duration_sec=5.0)
            except Exception as exc:  # a bug: say so loudly, keep serving
                self.get_logger().error(f'segmentation failed: {exc!r}', throttle_duration_sec=5.0)

    def _segment_and_publish(self, msg: PointCloud2):
        """Segments of one cloud on ``segments`` (and markers): the worker's unit of work."""
        segments, points, labels = self.segment(msg)
        if not self.context.ok():
            return  # shut down while segmenting
        self._publisher.publish(segments)
        if self._markers.get_subscription_count() > 0:
            self._markers.publish(segments_to_markers(points, labels, msg.header,
                                                      stride=self.config.marker_stride))

    def on_stop_requested(self):
        """The node is stopping (``run_node``): no pose message is taken any more, so the
        cloud in flight does not wait for its own pose, and is not warned about it."""
        self._stopping = True

    def _viewpoint(self, header) -> np.ndarray:
        """The camera position of the cloud of ``header``: its pose, else ``sensor_position``."""
        stopping = self._stopping
        match = self._poses.lookup(header.frame_id, _stamp_ns(header.stamp),
                                   POSE_TOLERANCE_S, 0.0 if stopping else POSE_WAIT_S)
        if match is None:
            return np.asarray(self.config.sensor_position, dtype=np.float64)
        # self._stopping again: the stop may have come during the wait
        if abs(match.offset_s) > POSE_TOLERANCE_S and not self._stopping:
            self.get_logger().warning(
                f'camera/pose: no pose within {POSE_TOLERANCE_S * 1e3:.0f} ms of the cloud '
                f'(the nearest is {match.offset_s:+.3f} s from its stamp); using it',
                throttle_duration_sec=5.0)
        return match.position

    def segment(self, msg: PointCloud2):
        """Segment one cloud (raises PointCloudFormatError / ValueError on bad input:
        a malformed cloud, no finite point, or a coordinate over MAX_COORDINATE_M).

        Returns
        -------
        SegmentArray, the points (organised or (n, 3)) and their labels
        """
        config = self.config
        arrays = cloud_to_arrays(msg, max_points=config.max_points)
        points, rgb = arrays.points, arrays.rgb
        if not arrays.organised:
            points = points.reshape(-1, 3)
            rgb = None if rgb is None else rgb.reshape(-1, 3)
        finite = np.isfinite(points).all(axis=-1)
        if not finite.any():
            raise ValueError('points: the cloud has no finite point')
        reach = float(np.abs(points[finite]).max())
        if reach > MAX_COORDINATE_M:
            raise ValueError(f'points: a coordinate of {reach:.3g} m, beyond the '
                             f'{MAX_COORDINATE_M:.0f} m accepted (x, y, z are metres)')
        shape = arrays.points.shape[:2]
        if config.method == 'plane_clustering':
            result = segment_planes_and_clusters(points, config.segmentation)
            out = segments_to_msg(result.segments, msg.header, shape, METHODS[config.method])
            labels = result.labels.reshape(points.shape[:-1])
        else:
            scene = segment_scene(points, rgb, self._viewpoint(msg.header), config.perception)
            geometries = segment_geometries(points, scene, stride=config.perception.feature_stride)
            out = segments_to_msg(geometries, msg.header, shape, METHODS[config.method],
                                  features=scene.nodes.values, feature_names=scene.nodes.names)
            if scene.edges is not None:
                add_edges(out, scene.edges.pairs, scene.edges.values, scene.edges.names)
            labels = scene.labels
        self.get_logger().debug(f'{len(out.segments)} segments')
        return out, points, labels

    def _on_segment_cloud(self, request, response):
        try:
            response.segments, _, _ = self.segment(request.cloud)
        except (PointCloudFormatError, ValueError, TypeError) as exc:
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
    run_node(PerceptionNode, 'perception_node', num_threads=2, args=args)


if __name__ == '__main__':
    main()
