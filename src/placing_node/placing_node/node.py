"""placing_node: learning to place objects stably and sensibly (thesis Ch. 7).

Service ``plan_placements`` (scene_interfaces/PlanPlacements), single-object
mode (Sec. 7.3.1): one object cloud and one area cloud, both in the frame of
the request header (z up; a cloud whose non-empty ``frame_id`` differs is
refused, since the node has no tf to transform it).  The answer is the ``top_k`` placements ranked by
the learned model (Sec. 7.4), best first.  Each pose is that of the object's
frame -- the centroid of its cloud, with the axes of the request frame -- in
the request frame.  A request whose object and area ``item_class`` name a
task of the model (``<object>|<area>``, e.g. ``plate|rack1``: the shipped
model has one per pair of ``catalog.PAIRS``) is ranked by that task's own
weights, as in the thesis's SESO experiments (Table 7.3); any other by the
vote of all tasks (NENO; ``known_pair_model`` false: always the vote); the
message says which.  ``score`` is the score the placements were ranked by
(that task's margin, or the vote); without a check ``stability_score`` is that score too, and
``semantic_score`` is NaN (the model scores stable-and-preferred placements
jointly, Sec. 7.4).

With ``check_stability``, the ranked placements are simulated one by one,
best first, with collision models built from the two clouds
(:mod:`placing_node.cloud_models`; ``object_model``: one convex hull or a
compound of octree convex parts; ``area_model``: octree parts or voxel cubes) in a
PyBullet DIRECT world the request owns, with the labeller's test (2 s at
240 Hz, stable within 5 cm and 45 degrees): the pre-check of the thesis's
robot experiment (Sec. 7.5.6, Table 7.3), where the thesis fitted database
models to the clouds by ICP instead.  The first ``top_k`` that stay are
returned, in rank order, with ``stability_score`` 1.0 (it stayed in the
simulation).  All ``n_candidates`` are ranked; one whose start pose
penetrates the area model is skipped without simulation (the model learned
from collision-free placements only, Sec. 7.5.1).  With ``reject_colliding``
(default) such candidates are dropped before ranking, with or without the
check, using the same collision models.  At most
``max_stability_checks`` are simulated, each for at most 2 s of simulated
time, so a request's time is bounded.  If none stays,
the answer is success=False with a message saying how many were checked.
Multi-object placing (Sec. 7.6) is not implemented yet and is answered with
success=False.

Requests are served one at a time (in their own callback group, so the parameter
services stay live); each runs with the parameters of when it started, and a change
during it holds from the next.  A request whose client has gone is still computed to
its end and its answer dropped.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pybullet as pb
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from scene_interfaces.msg import ObjectPlacement
from scene_interfaces.srv import PlanPlacements

from perception_node.callback_guard import guard_parameter_services, guarded, guarded_parameters
from perception_node.parameter_conversion import ParameterSpec, declare_parameters
from perception_node.run_node import run_node
from perception_node.service_qos import SERVICE_QUEUE
from placing_node.cloud_models import CloudModelSettings
from placing_node.clouds import PlacingInputError
from placing_node.conversion import cloud_points, pose_msg
from placing_node.features import FeatureSettings
from placing_node.ranking import PlacementModel, RankSettings, rank_and_screen, shipped_model_path

# Most candidates per request: every candidate moves every object point (up to 20,000) for its
# features, so memory grows with n_candidates: 1,000 candidates of a 20,000-point object took
# 25 s and 2.9 GB here; 10^9 failed after 47 s asking for a 60 GiB array.
MAX_CANDIDATES = 2000

#: The choices of the collision-model parameters.
OBJECT_MODELS = ('hull', 'parts')
AREA_MODELS = ('parts', 'cubes')

_PARAMETERS = {
    'model_path': ParameterSpec('', 'Trained placing model (.npz); empty: the model shipped with '
                                    'the package.',
                                constraints='empty, or the path of an .npz written by '
                                            'PlacementModel.save'),
    'known_pair_model': ParameterSpec(
        True, "Rank a request whose object and area item_class name a task of the model "
              "('<object>|<area>', e.g. plate|rack1) with that task's own weights (SESO); "
              "otherwise, or when false, with the vote of all tasks (NENO)."),
    'top_k': ParameterSpec(5, 'Default number of ranked placements per object (>= 1).', low=1),
    'seed': ParameterSpec(0, 'Seed of candidate sampling (>= 0); the same request gives the same '
                             'answer.', low=0),
    'n_candidates': ParameterSpec(300, 'Candidate placements sampled per request [1, '
                                       f'{MAX_CANDIDATES}].', low=1, high=MAX_CANDIDATES),
    'reject_colliding': ParameterSpec(
        True, "Drop the sampled candidates that start inside the area's collision model (built "
              "from its cloud, a penetration query each) before ranking."),
    'max_stability_checks': ParameterSpec(30, 'With check_stability: most ranked placements '
                                              'simulated per request (>= 1).', low=1),
    'object_model': ParameterSpec(
        'hull', "For reject_colliding and check_stability: the object's collision model built "
                "from its cloud, 'hull' (one convex hull) or 'parts' (convex parts of an octree, "
                "keeps hollows).", constraints=f'one of {OBJECT_MODELS}'),
    'area_model': ParameterSpec(
        'parts', "For reject_colliding and check_stability: the area's collision model built "
                 "from its cloud, 'parts' (convex parts of an octree) or 'cubes' (one 7.5 mm "
                 "cube per 5 mm voxel).", constraints=f'one of {AREA_MODELS}'),
}


@dataclass(frozen=True)
class PlacingConfig:
    """Parameters of the node, read once and handed to the core."""

    model_path: str
    known_pair_model: bool
    top_k: int
    seed: int
    n_candidates: int
    reject_colliding: bool
    max_stability_checks: int
    object_model: str
    area_model: str


def _config_from(values: dict) -> PlacingConfig:
    for name in ('top_k', 'n_candidates', 'max_stability_checks'):
        if int(values[name]) < 1:
            raise ValueError(f'{name}: expected >= 1, got {values[name]}')
    if values['n_candidates'] > MAX_CANDIDATES:
        raise ValueError(f"n_candidates: expected at most {MAX_CANDIDATES}, got {values['n_candidates']}")
    if values['seed'] < 0:      # numpy's generators take no negative seed
        raise ValueError(f"seed: expected >= 0, got {values['seed']}")
    for name, choices in (('object_model', OBJECT_MODELS), ('area_model', AREA_MODELS)):
        if values[name] not in choices:
            raise ValueError(f'{name}: expected one of {choices}, got {values[name]!r}')
    path = values['model_path'] or shipped_model_path()
    if not os.path.exists(path):
        raise ValueError(f'model_path: no model file at {path!r}')
    return PlacingConfig(path, bool(values['known_pair_model']), int(values['top_k']), int(values['seed']),
                         int(values['n_candidates']), bool(values['reject_colliding']),
                         int(values['max_stability_checks']), str(values['object_model']),
                         str(values['area_model']))


def _load_model(path) -> PlacementModel:
    """The model at ``path``, or ValueError naming the path and what is wrong with the file."""
    try:
        model = PlacementModel.load(path)
    except (OSError, ValueError, KeyError) as exc:   # not an .npz, pickled data, a key missing
        # numpy's answer for a file that is no .npz advises unpickling it: not passed on
        why = 'not an .npz file' if 'pickle' in str(exc) else str(exc)
        raise ValueError(f'model_path: {path!r} is no placing model (an .npz of coef, intercept '
                         f'and tasks written by PlacementModel.save): {why}') from exc
    n_features = FeatureSettings().n_features
    if model.coef.shape[1] != n_features:
        raise ValueError(f'model_path: {path!r} weighs {model.coef.shape[1]} features, the node '
                         f'computes {n_features}')
    return model


def _how_many(n, top_k):
    """'3 placements', or 'only 2 of the 3 requested placements' when fewer than asked for."""
    return f'{n} placements' if n == top_k else f'only {n} of the {top_k} requested placements'


def _check_frames(request_frame, object_frame, area_frame):
    """Refuse clouds in different frames: the node has no tf to bring them together.

    An empty ``frame_id`` means the frame of the request header.
    """
    frames = {f for f in (request_frame, object_frame, area_frame) if f}
    if len(frames) > 1:
        raise PlacingInputError(
            f'frames differ (request header {request_frame!r}, object cloud {object_frame!r}, area cloud '
            f'{area_frame!r}): placing_node does not transform clouds; send both in the frame of the '
            f'request header (an empty frame_id means that frame)')


class PlacingNode(Node):
    """Answer plan_placements with ranked single-object placements."""

    def __init__(self):
        super().__init__('placing_node')
        self.config = _config_from(declare_parameters(self, _PARAMETERS))
        self.model = _load_model(self.config.model_path)
        log = self.get_logger()
        self.add_on_set_parameters_callback(
            guarded_parameters(self._on_set_parameters, log, SetParametersResult))
        guard_parameter_services(self, SetParametersResult)
        self.create_service(PlanPlacements, 'plan_placements',
                            guarded(self._on_plan, log, 'plan_placements'),
                            qos_profile=SERVICE_QUEUE,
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
            model = _load_model(config.model_path) if config.model_path != self.config.model_path \
                else self.model
        except (ValueError, TypeError, OSError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.config, self.model = config, model
        return SetParametersResult(successful=True)

    def plan(self, request):
        """Ranked ObjectPlacement list and a note for a single-object request.

        Raises PlacingInputError for bad input.  With ``check_stability`` the
        list holds only placements that stayed in simulation and may be empty.
        """
        if len(request.objects) != 1 or len(request.areas) != 1:
            raise PlacingInputError(
                f'expected exactly one object and one area (single-object placing), got '
                f'{len(request.objects)} objects and {len(request.areas)} areas; multi-object '
                f'placing (thesis Sec. 7.6) is not implemented yet')
        config = self.config
        obj, area = request.objects[0], request.areas[0]
        model, ranked_by = self.model.for_pair(obj.item_class, area.item_class, config.known_pair_model)
        _check_frames(request.header.frame_id, obj.cloud.header.frame_id, area.cloud.header.frame_id)
        obj_pts = cloud_points(obj.cloud, name='object cloud')
        area_pts = cloud_points(area.cloud, name='area cloud')
        for name, pts in (('object', obj_pts), ('area', area_pts)):
            if len(pts) == 0:
                raise PlacingInputError(f'{name} cloud is empty (or all NaN)')
        obj_pts = obj_pts - obj_pts.mean(axis=0)
        top_k = int(request.top_k) if request.top_k > 0 else config.top_k
        # one generator per request: the same request gives the same answer
        rng = np.random.default_rng(config.seed)
        # with the check, every candidate is ranked: those that start in collision are skipped
        n_ranked = config.n_candidates if request.check_stability else top_k
        models = CloudModelSettings(decomposition=config.object_model, area_model=config.area_model)
        settings = RankSettings(n_candidates=config.n_candidates, reject_colliding=config.reject_colliding,
                                collision_models=models)
        try:
            ranked, screened = rank_and_screen(obj_pts, area_pts, model, n_ranked, rng, settings,
                                               top_k if request.check_stability else None,
                                               config.max_stability_checks)
        except (RuntimeError, pb.error) as exc:  # PyBullet refused the models built from the clouds
            raise PlacingInputError(f'no collision model of the clouds could be simulated ({exc})') from exc
        if screened is None:
            return self._placements(obj, area, ranked, range(len(ranked.scores)), ranked.scores), \
                f'{_how_many(len(ranked.scores), top_k)} {ranked_by} (no stability check)'
        checked = (f'{screened.checked} of the {screened.examined} best-ranked of {len(ranked.scores)} '
                   f'simulated with models built from the clouds ({screened.colliding} skipped: they '
                   f'start in collision)')
        if len(screened.passed) == 0:
            return [], (f'no placement stayed in the stability check: {checked}, {ranked_by}; try another '
                        f'area, a cloud with fewer gaps, or a larger max_stability_checks')
        n = len(screened.passed)
        return self._placements(obj, area, ranked, screened.passed, np.ones(n)), \
            f'{_how_many(n, top_k)} stayed in the stability check; {checked}; {ranked_by}'

    @staticmethod
    def _placements(obj, area, ranked, indices, stability):
        out = []
        for i, s in zip(indices, stability):
            p = ObjectPlacement()
            p.object_id, p.object_class, p.target_id = obj.id, obj.item_class, area.id
            p.pose = pose_msg(ranked.rotations[i], ranked.translations[i])
            p.stability_score = float(s)
            p.semantic_score = float('nan')
            p.score = float(ranked.scores[i])
            out.append(p)
        return out

    def _on_plan(self, request, response):
        try:
            response.placements, response.message = self.plan(request)
        except PlacingInputError as exc:
            self.get_logger().warning(f'plan_placements refused: {exc}', throttle_duration_sec=5.0)
            response.success, response.message = False, str(exc)
            return response
        response.success = len(response.placements) > 0
        self.get_logger().debug(response.message)
        return response


def main(args=None):
    run_node(PlacingNode, 'placing_node', num_threads=2, args=args)


if __name__ == '__main__':
    main()
