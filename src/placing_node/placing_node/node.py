"""placing_node: learning to place objects stably and sensibly (thesis Ch. 7).

Service ``plan_placements`` (scene_interfaces/PlanPlacements), single-object
mode (Sec. 7.3.1): one object cloud and one area cloud, both in the frame of
the request header (z up).  The answer is the ``top_k`` placements ranked by
the learned model (Sec. 7.4), best first.  Each pose is that of the object's
frame -- the centroid of its cloud, with the axes of the request frame -- in
the request frame.  Multi-object placing (Sec. 7.6) is not implemented yet
and is answered with success=False.
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass

import numpy as np
import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from scene_interfaces.msg import ObjectPlacement
from scene_interfaces.srv import PlanPlacements

from placing_node.clouds import PlacingInputError
from placing_node.conversion import cloud_points, pose_msg
from placing_node.ranking import PlacementModel, RankSettings, rank_placements

_PARAMETERS = {
    'model_path': ('', 'Trained placing model (.npz); empty: the model shipped with the package.'),
    'top_k': (5, 'Default number of ranked placements per object (>= 1).'),
    'seed': (0, 'Seed of candidate sampling.'),
    'n_candidates': (300, 'Candidate placements sampled per request (>= 1).'),
}


def shipped_model_path():
    """The model installed with the package (share/placing_node/models), or the source tree's."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = os.path.join(get_package_share_directory('placing_node'), 'models', 'placing_model.npz')
        if os.path.exists(path):
            return path
    except Exception:  # not installed: fall back to the source tree
        pass
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'models',
                        'placing_model.npz')


@dataclass(frozen=True)
class PlacingConfig:
    """Parameters of the node, read once and handed to the core."""

    model_path: str
    top_k: int
    seed: int
    n_candidates: int


def _config_from(values: dict) -> PlacingConfig:
    if int(values['top_k']) < 1:
        raise ValueError(f"top_k: expected >= 1, got {values['top_k']}")
    if int(values['n_candidates']) < 1:
        raise ValueError(f"n_candidates: expected >= 1, got {values['n_candidates']}")
    path = values['model_path'] or shipped_model_path()
    if not os.path.exists(path):
        raise ValueError(f'model_path: no model file at {path!r}')
    return PlacingConfig(path, int(values['top_k']), int(values['seed']), int(values['n_candidates']))


class PlacingNode(Node):
    """Answer plan_placements with ranked single-object placements."""

    def __init__(self):
        super().__init__('placing_node')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        self.config = _config_from(self._parameter_values())
        self.model = PlacementModel.load(self.config.model_path)
        self._requests = 0
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_service(PlanPlacements, 'plan_placements', self._on_plan,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info(f'ranking placements with {self.config.model_path} '
                               f'({len(self.model.tasks)} task models)')

    def _parameter_values(self, overrides=()) -> dict:
        values = {name: self.get_parameter(name).value for name in _PARAMETERS}
        values.update({p.name: p.value for p in overrides})
        return values

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            config = _config_from(self._parameter_values(params))
            model = PlacementModel.load(config.model_path) if config.model_path != self.config.model_path \
                else self.model
        except (ValueError, TypeError, OSError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.config, self.model = config, model
        return SetParametersResult(successful=True)

    def plan(self, request):
        """Ranked ObjectPlacement list for a single-object request (raises PlacingInputError)."""
        if len(request.objects) != 1 or len(request.areas) != 1:
            raise PlacingInputError(
                f'expected exactly one object and one area (single-object placing), got '
                f'{len(request.objects)} objects and {len(request.areas)} areas; multi-object '
                f'placing (thesis Sec. 7.6) is not implemented yet')
        config, model = self.config, self.model
        obj, area = request.objects[0], request.areas[0]
        obj_pts = cloud_points(obj.cloud)
        area_pts = cloud_points(area.cloud)
        if len(obj_pts) == 0 or len(area_pts) == 0:
            raise PlacingInputError('object or area cloud is empty (or all NaN)')
        centre = obj_pts.mean(axis=0)
        top_k = int(request.top_k) if request.top_k > 0 else config.top_k
        # one generator per request: the same request gives the same answer
        rng = np.random.default_rng([config.seed, self._requests])
        self._requests += 1
        ranked = rank_placements(obj_pts - centre, area_pts, model, top_k, rng,
                                 RankSettings(n_candidates=config.n_candidates))
        out = []
        for rot, trans, score in zip(ranked.rotations, ranked.translations, ranked.scores):
            p = ObjectPlacement()
            p.object_id, p.object_class, p.target_id = obj.id, obj.item_class, area.id
            p.pose = pose_msg(rot, trans)
            p.stability_score = float(score)
            p.semantic_score = float('nan')
            p.score = float(score)
            out.append(p)
        return out

    def _on_plan(self, request, response):
        try:
            response.placements = self.plan(request)
        except PlacingInputError as exc:
            self.get_logger().warning(f'plan_placements refused: {exc}', throttle_duration_sec=5.0)
            response.success, response.message = False, str(exc)
            return response
        response.success = True
        response.message = f'{len(response.placements)} placements ranked'
        if request.check_stability:
            response.message += ('; no stability check in simulation: it needs object models '
                                 '(scores are SVM votes)')
        return response


def main(args=None):
    rclpy.init(args=args)
    node = executor = None
    try:
        node = PlacingNode()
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
