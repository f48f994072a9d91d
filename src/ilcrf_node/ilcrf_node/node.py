"""ilcrf_node: scene arrangement with hallucinated humans (thesis Ch. 3-5, Alg. 2).

Services
--------
arrange_objects (scene_interfaces/srv/ArrangeObjects)
    Place objects in a scene given as a sim_bridge scene file (``scene_json``)
    or as labelled segments; answers poses with scores, a floor-plan heatmap
    per class and the hallucinated humans.  Bad requests (unknown types, an
    empty scene, a room where no human fits) get ``success=False`` and a
    message saying what was wrong.
label_scene (scene_interfaces/srv/LabelScene)
    Scene labelling (Sec. 5.1) is not part of this release: answered with
    success=False and a message.

Actions
-------
arrange_objects (scene_interfaces/action/ArrangeObjects)
    The same as a goal, for large rooms: feedback after every Gibbs sweep
    (sweep, total sweeps, number of humans), cancel between sweeps.  Goals
    run one at a time; at most MAX_ACTIVE_GOALS are accepted at once (running
    or waiting), and a waiting goal can be cancelled before it starts.

Requests of the service and goals of the action take the one sampler in turn;
each answer is computed from its own request only.  A request or goal runs with
the parameters of when the node took it (also while it waits for the sampler);
a change during it holds from the next.  A request whose client has gone (timed
out, destroyed, killed) is still computed to its end, and its answer dropped (a
service cannot be cancelled: cancel a goal instead); so is a goal whose client
vanished without cancelling it.

At a stop (SIGINT, SIGTERM) the arrangement that is sampling finishes and is
answered; the goals and the request waiting for the sampler are answered at
once with ``success=False`` (goals aborted) and a message saying the node
stopped, instead of being computed one after another (which outlasted the
launch runner's grace period and was killed, their answers lost).  The
service's group runs one request at a time: the requests queued behind the
one waiting are not taken from the wait set after the stop, and get no answer.

Topics
------
hallucinated_humans (visualization_msgs/MarkerArray)
    Skeletons of the humans of the latest arrangement, for RViz.
hallucinated_human_poses (scene_interfaces/msg/HumanPoseArray)
    The same humans as HumanPose messages.
Both are reliable and transient-local (depth 1): a late subscriber gets the
latest result.

Parameters are in config/ilcrf_node.yaml; ``model_path`` empty loads the model
shipped with the package (``ilcrf_node/data/default_model.npz``).
"""
from __future__ import annotations

import contextlib
import math
import threading
from dataclasses import dataclass
from importlib import resources

from perception_node.callback_guard import (guard_parameter_services, guarded, guarded_parameters,
                                            internal_error)
from perception_node.parameter_conversion import ParameterSpec, declare_parameters
from perception_node.run_node import run_node
from perception_node.service_qos import SERVICE_QUEUE
from rcl_interfaces.msg import SetParametersResult
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction
from scene_interfaces.msg import HumanPoseArray
from scene_interfaces.srv import ArrangeObjects, LabelScene
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from .conversions import (heatmaps_to_msgs, humans_to_markers, humans_to_msgs, placements_to_msgs,
                          request_classes, request_to_scene)
from .errors import ArrangementError
from .ilcrf import ILCRF

#: Most arrange_objects goals accepted at once (one samples, the others wait); a goal holds
#: an executor thread while it waits, so the executor has two threads more (the service, and
#: the cancel and parameter requests, which two waiting goals in two threads had blocked).
MAX_ACTIVE_GOALS = 4


NOT_AVAILABLE = ('not available: scene labelling (LabelScene, thesis Sec. 5.1) is not '
                 'implemented in this release of ilcrf_node')


@dataclass(frozen=True)
class IlcrfParams:
    model_path: str
    alpha_h: float
    gibbs_sweeps: int
    seed: int
    frame_id: str
    heatmap_resolution: float


def default_model_path():
    return str(resources.files('ilcrf_node') / 'data' / 'default_model.npz')


#: Most Gibbs sweeps a request may run (a sweep of a small room takes ~25 ms; the service
#: cannot be cancelled, and 1e9 sweeps held the sampler for days).
MAX_GIBBS_SWEEPS = 10_000
#: Finest heatmap cell, metres: 2,000 x 2,000 cells in the largest (20 m) room; 1e-3 m would
#: be 4e8 cells per class (gigabytes), and 1e-9 m failed with OverflowError.
MIN_HEATMAP_RESOLUTION_M = 0.01

_PARAMETERS = {
    'model_path': ParameterSpec('', 'Trained ILCRF model (.npz); empty: the model shipped with '
                                    'the package.'),
    'alpha_h': ParameterSpec(1.0, 'Concentration of the Dirichlet process over latent humans '
                                  '(finite, > 0).'),
    'gibbs_sweeps': ParameterSpec(40, f'Gibbs sweeps per inference (2 to {MAX_GIBBS_SWEEPS}); the '
                                      'first quarter is burn-in.', low=2, high=MAX_GIBBS_SWEEPS),
    'seed': ParameterSpec(0, 'Default seed of the sampler (>= 0; used when a request gives seed '
                             '0).', low=0),
    'frame_id': ParameterSpec('world', 'Frame of the scene, the placements and the humans (a tf2 '
                                       'frame name: not empty, no leading "/").',
                              constraints='not empty (nor blank), no leading "/"'),
    'heatmap_resolution': ParameterSpec(0.1, 'Cell edge of the placement heatmaps, metres '
                                             f'(finite, >= {MIN_HEATMAP_RESOLUTION_M}).',
                                        low=MIN_HEATMAP_RESOLUTION_M),
}


def _check(name, value):
    # each was accepted and then failed every request with an unclear message
    # (inf alpha_h: 'logp: every entry is -inf or NaN'; seed -1: 'expected non-negative integer')
    if name == 'alpha_h' and not 0 < value < math.inf:
        return f'alpha_h: expected a finite value > 0, got {value}'
    if name == 'gibbs_sweeps' and not 1 < value <= MAX_GIBBS_SWEEPS:
        return f'gibbs_sweeps: expected 2 to {MAX_GIBBS_SWEEPS}, got {value}'
    if name == 'seed' and value < 0:
        return f'seed: expected >= 0, got {value}'
    # an empty frame_id was stamped on every marker and pose (RViz drops them: no frame '');
    # tf2 refuses frame names with a leading '/'
    if name == 'frame_id' and (not value.strip() or value.startswith('/')):
        return f'frame_id: expected a tf2 frame name (not empty, no leading "/"), got {value!r}'
    if name == 'heatmap_resolution' and not MIN_HEATMAP_RESOLUTION_M <= value < math.inf:
        return (f'heatmap_resolution: expected finite metres >= {MIN_HEATMAP_RESOLUTION_M}, '
                f'got {value}')
    return None


class ArrangementCancelled(Exception):
    """The client cancelled an arrange_objects goal between two Gibbs sweeps."""


class IlcrfNode(Node):
    """Serve scene arrangement with the ILCRF."""

    def __init__(self):
        super().__init__('ilcrf_node')
        for name, value in declare_parameters(self, _PARAMETERS).items():
            # start-up values get the same check as changes (a zero heatmap_resolution
            # would otherwise fail every request)
            reason = _check(name, value)
            if reason:
                raise ValueError(reason)
        self._config = self._read_params()
        self.add_on_set_parameters_callback(
            guarded_parameters(self._on_set_parameters, self.get_logger(), SetParametersResult))
        self.add_post_set_parameters_callback(self._on_parameters_set)
        guard_parameter_services(self, SetParametersResult)
        self._lock = threading.Lock()
        self._goals_lock = threading.Lock()
        self._stopping = threading.Event()
        # arrangements sample one at a time but convert and publish after the sampler is
        # free: the latched humans are those of the last to sample, not of the last to publish
        self._publish_lock = threading.Lock()
        self._sampled = 0
        self._published = 0
        self._active_goals = 0
        self._model_for = None
        self._model = None
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._markers = self.create_publisher(MarkerArray, 'hallucinated_humans', latched)
        self._poses = self.create_publisher(HumanPoseArray, 'hallucinated_human_poses', latched)
        # Gibbs sampling takes up to seconds: its own group, so parameter services stay live
        slow = MutuallyExclusiveCallbackGroup()
        log = self.get_logger()
        self.create_service(LabelScene, 'label_scene',
                            guarded(self._not_available, log, 'label_scene'),
                            qos_profile=SERVICE_QUEUE)
        self.create_service(ArrangeObjects, 'arrange_objects',
                            guarded(self._arrange, log, 'arrange_objects'),
                            qos_profile=SERVICE_QUEUE,
                            callback_group=slow)
        self._action = ActionServer(self, ArrangeObjectsAction, 'arrange_objects',
                                    execute_callback=self._execute_arrangement,
                                    goal_callback=self._on_goal,
                                    cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                                    # 3 of 15 goals sent at once got no response
                                    goal_service_qos_profile=SERVICE_QUEUE,
                                    cancel_service_qos_profile=SERVICE_QUEUE,
                                    result_service_qos_profile=SERVICE_QUEUE,
                                    # reentrant: a cancel request must be served while a
                                    # goal executes; the lock serialises the sampler
                                    callback_group=ReentrantCallbackGroup())
        params = self._params()
        try:
            self._load(params.model_path)
        except (OSError, ValueError, KeyError) as exc:
            self.get_logger().error(f'cannot load model {params.model_path or "(default)"}: {exc}')
        self.get_logger().info('ready: arrange_objects')

    def _params(self):
        """The parameters of a request, all of one state (IlcrfParams).

        Read one by one with ``get_parameter``, a request could take ``alpha_h`` from before
        and ``gibbs_sweeps`` from after one ``set_parameters_atomically`` of both (seen in a
        test: all four mixtures of two alternating changes); the snapshot is replaced whole,
        once rclpy has stored a change.
        """
        return self._config

    def _read_params(self):
        get = lambda n: self.get_parameter(n).value  # noqa: E731
        return IlcrfParams(str(get('model_path')), float(get('alpha_h')), int(get('gibbs_sweeps')),
                           int(get('seed')), str(get('frame_id')),
                           float(get('heatmap_resolution')))

    def _on_parameters_set(self, _params):
        # after rclpy stored them: parameter changes come one at a time (the parameter
        # services share the node's default, mutually exclusive callback group)
        self._config = self._read_params()

    def _on_set_parameters(self, params):
        for p in params:
            reason = _check(p.name, p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _load(self, path):
        path = path or default_model_path()
        if self._model_for != path:
            try:
                self._model = ILCRF.load(path)
            except (ValueError, KeyError) as exc:
                # numpy's answer for a file that is no .npz advised unpickling it
                raise ValueError(f'model_path: {path} is not an ILCRF model (an .npz written '
                                 f'by ILCRF.save)') from exc
            self._model_for = path
            self.get_logger().info(f'model {path}: {len(self._model.classes_)} object types')
        return self._model

    def _not_available(self, request, response):
        response.success = False
        response.message = NOT_AVAILABLE
        return response

    def _arrange(self, request, response):
        """Service: run Algorithm 2 and fill the response."""
        return self._run_arrangement(request, response)

    def _on_goal(self, _goal):
        """Accept a goal unless MAX_ACTIVE_GOALS are running or waiting."""
        with self._goals_lock:
            if self._active_goals >= MAX_ACTIVE_GOALS:
                self.get_logger().warning(f'arrange_objects goal rejected: {MAX_ACTIVE_GOALS} '
                                          f'goals are running or waiting')
                return GoalResponse.REJECT
            self._active_goals += 1
        return GoalResponse.ACCEPT

    def on_stop_requested(self):
        """The node is stopping (``run_node``): what waits for the sampler is not started."""
        self._stopping.set()
        with self._goals_lock:
            accepted = self._active_goals
        if accepted:   # an idle node stops without a word, as the others do
            self.get_logger().info(f'stopping: the running arrangement finishes, the waiting '
                                   f'ones are refused ({accepted} goal(s) accepted)')

    @contextlib.contextmanager
    def _sampler(self, goal_handle=None):
        """Hold the sampler; a goal cancelled while it waits for it ends without sampling,
        and neither a goal nor a request starts once the node is stopping."""
        while True:
            acquired = self._lock.acquire(timeout=0.1)
            # also when just acquired: a cancel that came while it waited is honoured
            if goal_handle is not None and goal_handle.is_cancel_requested:
                if acquired:
                    self._lock.release()
                raise ArrangementCancelled('cancelled before it started (it waited for '
                                           'another arrangement)')
            if self._stopping.is_set():
                if acquired:
                    self._lock.release()
                raise ArrangementError('not started: ilcrf_node is stopping (SIGINT or '
                                       'SIGTERM); send it again once the node runs')
            if acquired:
                break
        try:
            yield
        finally:
            self._lock.release()

    def _execute_arrangement(self, goal_handle):
        """Action: the same, with feedback after every sweep and cancel between sweeps."""
        try:
            return self._execute_goal(goal_handle)
        finally:
            with self._goals_lock:
                self._active_goals -= 1

    def _execute_goal(self, goal_handle):
        def on_sweep(sweep, n_sweeps, n_humans):
            if goal_handle.is_cancel_requested:
                raise ArrangementCancelled(f"cancelled after sweep {sweep + 1} of {n_sweeps}")
            goal_handle.publish_feedback(ArrangeObjectsAction.Feedback(
                sweep=int(sweep) + 1, total_sweeps=int(n_sweeps), humans=int(n_humans)))

        result = ArrangeObjectsAction.Result()
        try:
            self._run_arrangement(goal_handle.request, result, callback=on_sweep,
                                  goal_handle=goal_handle)
        except ArrangementCancelled as exc:
            result.success, result.message = False, str(exc)
            goal_handle.canceled()
            self.get_logger().info(f'arrange_objects goal {exc}')
            return result
        except Exception as exc:  # noqa: BLE001 - rclpy would abort it with an empty message
            result = internal_error(type(result), 'arrange_objects', exc, self.get_logger())
        if result.success:
            goal_handle.succeed()
        else:
            goal_handle.abort()
        return result

    def _run_arrangement(self, request, response, callback=None, goal_handle=None):
        """Arrange the request's objects; fills ``response`` (service response or action result)."""
        params = self._params()
        try:
            with self._sampler(goal_handle):
                model = self._load(params.model_path)
                model.alpha_h = params.alpha_h
                model.n_test_iter = params.gibbs_sweeps
                model.burn_in = max(1, params.gibbs_sweeps // 4)
                room, existing = request_to_scene(request)
                classes = request_classes(request)
                if request.seed < 0:
                    raise ArrangementError(f'seed: expected >= 0 (0: the node parameter seed), '
                                           f'got {request.seed}')
                result = model.arrange(room, classes, existing=existing,
                                       random_state=int(request.seed) or params.seed,
                                       callback=callback)
                library = model._library()
                self._sampled += 1
                order = self._sampled
        except (ArrangementError, ValueError, KeyError, TypeError) as exc:
            response.success = False
            response.message = str(exc)
            self.get_logger().warning(f'arrange_objects refused: {exc}')
            return response
        except OSError as exc:
            response.success = False
            response.message = f'model_path: cannot load the model: {exc}'
            return response
        header = self._header(params.frame_id)
        response.success = True
        response.message = (f'placed {len(classes)} object(s) with {len(result.humans)} '
                            f'sampled human configuration(s)')
        if len(request.object_clouds):
            # the interface invites them; say that they changed nothing
            response.message += '; object_clouds are not used in this release (ignored)'
        response.placements = placements_to_msgs(result, room)
        response.heatmaps = heatmaps_to_msgs(result, room, header, params.heatmap_resolution)
        response.humans = humans_to_msgs(result, library)
        self._publish_humans(order, response.humans, header)
        self.get_logger().info(response.message)
        return response

    def _publish_humans(self, order, humans, header):
        """Latch ``humans`` unless an arrangement that sampled later has been published.

        A long conversion (a fine heatmap of a large room) of one arrangement can end after
        a short arrangement that sampled next has published: its humans would have replaced
        the newer ones on the latched topics.
        """
        with self._publish_lock:
            if order < self._published:
                self.get_logger().debug(f'humans of arrangement {order} not published: '
                                        f'{self._published} sampled later')
                return
            self._published = order
            self._poses.publish(HumanPoseArray(header=header, humans=humans))
            self._markers.publish(humans_to_markers(humans, header))

    def _header(self, frame_id):
        return Header(stamp=self.get_clock().now().to_msg(), frame_id=frame_id)


def main(args=None):
    run_node(IlcrfNode, 'ilcrf_node', num_threads=MAX_ACTIVE_GOALS + 2, args=args)


if __name__ == '__main__':
    main()
