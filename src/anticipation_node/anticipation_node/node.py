"""anticipation_node: human activity anticipation with the GP-LCRF (thesis Ch. 6).

Subscribes
    ``skeleton_frames`` (scene_interfaces/SkeletonFrame, SensorDataQoS: best effort, depth 5;
    a late frame is worth nothing and best effort also accepts reliable publishers such as a
    bag replay). Frames are kept per ``person_id`` (of the last ``MAX_PEOPLE`` people heard
    of, with a warning when one is forgotten); lost joints (NaN / zero confidence) are
    filled from the last frame or the frame is dropped, late frames, frames stamped before the
    epoch (``sec < 0``) and frames that are no skeleton in metres are dropped, and a stamp
    more than ``history_s`` older than the newest (a bag played again) starts that person's
    history anew (``skeleton_history.py``); a warning at most every 5 s counts the dropped
    frames per person and reason.
    ``object_tracks`` (scene_interfaces/ObjectTrack, reliable, depth 10): recorded (the last
    ``max_objects`` objects heard of; the one heard of longest ago is forgotten, with a
    throttled warning) and listed in the futures; classes outside the CAD-120 vocabulary are
    ignored with a warning.
Publishes (reliable, depth 10; markers depth 1)
    ``anticipations`` (ActivityAnticipation) at ``rate_hz`` for every person whose history is
    long enough: the top-k futures with right-hand trajectories.
    ``anticipation_markers`` (visualization_msgs/MarkerArray): anticipated hand paths and
    skeletons.
Services
    ``anticipate`` (Anticipate): anticipation for a given history (at most
    ``MAX_REQUEST_FRAMES`` frames, none stamped before the epoch, and at most ``max_objects``
    object tracks; ``horizon_s`` and ``top_k`` 0 take the parameters); bad requests get
    ``success=False`` and a message saying what was wrong.
Parameters (``config/anticipation_node.yaml``)
    ``horizon_s``, ``top_k``, ``seed``, ``min_history_s``, ``rate_hz`` and ``max_objects`` take
    effect when set at run time; ``model_path``, ``data_dir`` and ``history_s`` are read at
    start-up only (read-only: a change is refused).

The model is the GP-LCRF hand model (``hand_anticipation.py``), read on a worker thread: by
default (``model_path: default``) the one shipped with the package (``data/default_model.npz``,
3.3 MB, rebuilt by ``python -m anticipation_node.default_model``; it loads in under 0.1 s after
about half a second of imports: ``benchmark --model-load``); any
other ``.npz`` written by ``HandTrajectoryAnticipator.save``; or, when ``model_path`` is empty,
one learned at start-up from the UTKinect skeletons under ``data_dir`` (default
``$SHARED_DATA_DIR``; about half a minute). Until it is ready the service answers
``success=False``.

Vocabulary of the futures: the skeleton model is learned on UTKinect, which has no CAD-120
labels and no objects, so ``ActivityFuture.sub_activity`` carries the *UTKinect action* of the
training motion the future was sampled from (``walk``, ``sitDown``, ``standUp``, ``pickUp``,
``carry``, ``throw``, ``push``, ``pull``, ``waveHands``, ``clapHands``), not a CAD-120
sub-activity, and the listed objects carry an empty affordance. The CAD-120 label model
(``activity_anticipation.py``) works on per-frame 2-D boxes of the human and the objects, which
neither ``SkeletonFrame`` nor ``ObjectTrack`` carries, so it is not wired in.

Anticipation runs on one worker thread that keeps only the newest waiting request, so the
executor never blocks on it.

Time. The ``rate_hz`` timer runs on the node clock: with ``use_sim_time:=true`` it follows
``/clock`` (``bag.py play --clock``, ``ros2 bag play --clock``), so a replay at ``--rate 2``
is anticipated at ``rate_hz`` per second of bag time, twice as often per wall second (while the
worker keeps up: it drops a waiting batch for a newer one). Histories, their ordering and the
jump-back restart use the frames' stamps only, and an anticipation carries the stamp of the
newest frame of its history (the recorded time in a replay, whichever clock the node runs on).
Until a first ``/clock`` arrives the simulated clock stands at 0 and the timer does not fire:
frames are kept, nothing is published, and a warning says so (at most every 5 s while frames
arrive).
"""
from __future__ import annotations

import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from perception_node.callback_guard import (guard_parameter_services, guarded, guarded_callback,
                                            guarded_parameters)
from perception_node.parameter_conversion import ParameterSpec, declare_parameters
from perception_node.run_node import run_node
from perception_node.service_qos import SERVICE_QUEUE
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from scene_interfaces.msg import ActivityAnticipation, ObjectTrack, SkeletonFrame
from scene_interfaces.srv import Anticipate
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from .anticipation_conversion import (frame_to_arrays, futures_to_markers, futures_to_msg,
                                      s_to_stamp)
from .data_paths import default_data_dir
from .default_model import default_model_path, learn_default_model
from .motion_library import RATE_HZ
from .skeleton_history import ACCEPTED, RESTARTED, PersonHistories, history_from_frames

# Most skeleton frames an Anticipate request may carry (100 s at 30 Hz): the service keeps
# only the last history_s seconds, and each frame costs about 0.2 ms to convert and check.
MAX_REQUEST_FRAMES = 3000
# People remembered from the topic (a Kinect tracks 6 people): beyond these, the person heard
# of longest ago is forgotten, so new ids cannot exhaust memory (objects: max_objects).
MAX_PEOPLE = 32
# Shortest horizon: one step of the anticipated trajectory (a shorter one has no point in it).
MIN_HORIZON_S = 1.0 / RATE_HZ
# Longest history kept per person (the MAX_REQUEST_FRAMES of a request, at 30 Hz).
MAX_HISTORY_S = 100.0
KNOWN_OBJECT_CLASSES = ("cup", "microwave", "remote", "plate", "milk", "bowl", "book", "cloth",
                        "medcinebox", "box")

#: The parameters; the read-only ones are read at start-up only (the model and the
#: per-person histories are built from them): a change at run time is refused.
_PARAMETERS = {
    'model_path': ParameterSpec(
        'default', 'Trained GP-LCRF hand model (.npz); "default": the model shipped with the '
                   'package; empty: learn one at start-up from the UTKinect skeletons under '
                   'data_dir (about half a minute).', read_only=True,
        constraints='"default", empty, or the path of an .npz written by '
                    'HandTrajectoryAnticipator.save'),
    'horizon_s': ParameterSpec(3.0, 'Default anticipation horizon, seconds [1/15, 10] (one '
                                    'trajectory step at least).', low=MIN_HORIZON_S, high=10.0,
                               constraints="at most the loaded model's horizon"),
    'top_k': ParameterSpec(3, 'Default number of futures returned (>= 1).', low=1),
    'seed': ParameterSpec(0, 'Seed of the future sampler for the topic anticipations (>= 0).',
                          low=0),
    'data_dir': ParameterSpec('', 'Shared data folder for start-up learning; empty: '
                                  '$SHARED_DATA_DIR or <repo>/../shared/data.', read_only=True),
    'rate_hz': ParameterSpec(2.0, 'Rate of published anticipations per person, Hz (0, 30].'),
    'history_s': ParameterSpec(3.0, 'Seconds of skeleton history kept per person [1, '
                                    f'{MAX_HISTORY_S:g}].', low=1.0, high=MAX_HISTORY_S,
                               read_only=True),
    'min_history_s': ParameterSpec(0.6, 'Shortest history anticipated from, seconds (>= 0.6, '
                                        '< history_s).', low=0.6, constraints='< history_s'),
    'max_objects': ParameterSpec(64, 'Most object tracks an anticipate request may carry (more: '
                                     'refused) and objects remembered from object_tracks (more: '
                                     'the one heard of longest ago is forgotten), >= 1.', low=1),
}


@dataclass(frozen=True)
class AnticipationConfig:
    """Parameters read once and validated."""

    model_path: str
    horizon_s: float
    top_k: int
    seed: int
    data_dir: str
    rate_hz: float
    history_s: float
    min_history_s: float
    max_objects: int


def _config_from(v: dict) -> AnticipationConfig:
    # "not (lo <= x <= hi)" also refuses NaN, which every comparison answers False
    if not MIN_HORIZON_S <= v['horizon_s'] <= 10.0:
        raise ValueError(f"horizon_s: expected [{MIN_HORIZON_S:.3f}, 10] seconds (one trajectory "
                         f"step at least), got {v['horizon_s']}")
    if v['top_k'] < 1:
        raise ValueError(f"top_k: expected >= 1, got {v['top_k']}")
    if v['seed'] < 0:
        raise ValueError(f"seed: expected >= 0, got {v['seed']}")
    if not 0 < v['rate_hz'] <= 30:
        raise ValueError(f"rate_hz: expected (0, 30] Hz, got {v['rate_hz']}")
    if not 1.0 <= v['history_s'] <= MAX_HISTORY_S:
        raise ValueError(f"history_s: expected [1, {MAX_HISTORY_S:g}] s, got {v['history_s']}")
    if not 0.6 <= v['min_history_s'] < v['history_s']:
        raise ValueError(f"min_history_s: expected >= 0.6 s and below history_s "
                         f"({v['history_s']:g} s, the history kept), got {v['min_history_s']}")
    if v['max_objects'] < 1:
        raise ValueError(f"max_objects: expected >= 1 object tracks, got {v['max_objects']}")
    return AnticipationConfig(str(v['model_path']), float(v['horizon_s']), int(v['top_k']),
                              int(v['seed']), str(v['data_dir']), float(v['rate_hz']),
                              float(v['history_s']), float(v['min_history_s']),
                              int(v['max_objects']))


class AnticipationNode(Node):
    """Anticipate where a watched person's hand goes and publish the top-k futures."""

    def __init__(self):
        super().__init__('anticipation_node')
        self.config = _config_from(declare_parameters(self, _PARAMETERS))
        log = self.get_logger()
        self.add_on_set_parameters_callback(
            guarded_parameters(self._on_set_parameters, log, SetParametersResult))
        guard_parameter_services(self, SetParametersResult)
        self.model = None
        self.model_error = 'model still loading'
        self._lock = threading.Lock()
        self._histories = PersonHistories(max_people=MAX_PEOPLE,
                                          max_history_s=self.config.history_s)
        self._frames_of = {}
        self._dirty = set()
        self._dropped = {}              # (person_id, reason) -> frames since the last report
        self._drops_reported = -float('inf')
        self._objects = {}
        self._job = None
        self._job_ready = threading.Condition()
        self._stop = False
        self._pub = self.create_publisher(ActivityAnticipation, 'anticipations', 10)
        self._markers = self.create_publisher(MarkerArray, 'anticipation_markers', 1)
        self.create_subscription(SkeletonFrame, 'skeleton_frames',
                                 guarded_callback(self._on_frame, log, 'skeleton_frames'),
                                 qos_profile_sensor_data)
        self.create_subscription(ObjectTrack, 'object_tracks',
                                 guarded_callback(self._on_object, log, 'object_tracks'), 10)
        self.create_service(Anticipate, 'anticipate',
                            guarded(self._on_anticipate, log, 'anticipate'),
                            qos_profile=SERVICE_QUEUE,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self._timer = self.create_timer(1.0 / self.config.rate_hz,
                                        guarded_callback(self._on_timer, log, 'anticipation timer'))
        threading.Thread(target=self._load_model, daemon=True).start()
        self._worker = threading.Thread(target=self._work, daemon=True)
        self._worker.start()
        self.get_logger().info('started; loading the GP-LCRF model')

    # ---------------------------------------------------------------- parameters
    def _values(self):
        return {n: self.get_parameter(n).value for n in _PARAMETERS}

    def _on_set_parameters(self, params):
        """Apply horizon_s, top_k, seed, min_history_s, rate_hz and max_objects (rclpy refuses
        a change of the read-only ones before this callback)."""
        values = self._values()
        values.update({p.name: p.value for p in params})
        try:
            config = _config_from(values)
        except (ValueError, TypeError) as e:
            return SetParametersResult(successful=False, reason=str(e))
        model = self.model
        if model is not None and config.horizon_s > model.horizon_s + 1e-9:
            return SetParametersResult(successful=False, reason=(
                f'horizon_s: {config.horizon_s:g} s is beyond the loaded model\'s {model.horizon_s:g} s'))
        if config.rate_hz != self.config.rate_hz:
            self._timer.timer_period_ns = int(round(1e9 / config.rate_hz))
        self.config = config
        self._forget_objects(config.max_objects)
        return SetParametersResult(successful=True)

    # ---------------------------------------------------------------- model
    def _load_model(self):
        from .hand_anticipation import HandTrajectoryAnticipator
        path = self.config.model_path
        try:
            if path:
                model = HandTrajectoryAnticipator.load(
                    default_model_path() if path == 'default' else path)
            else:
                data = Path(self.config.data_dir) if self.config.data_dir else default_data_dir()
                self.get_logger().info(f'learning the GP-LCRF model from {data}')
                model = learn_default_model(data, random_state=self.config.seed)
        except (OSError, ValueError, KeyError) as e:
            self.model_error = f'no model: {e}'
            self.get_logger().error(self.model_error)
            return
        except Exception as e:  # noqa: BLE001 - e.g. a corrupt .npz; else 'still loading' for ever
            self.model_error = f'no model: {type(e).__name__}: {e}'
            self.get_logger().error(f'{self.model_error}\n{traceback.format_exc().rstrip()}')
            return
        self.model = model
        self.get_logger().info(f'model ready (latent dim {model.n_components}, horizon up to '
                               f'{model.horizon_s:g} s)')
        if self.config.horizon_s > model.horizon_s + 1e-9:
            self.get_logger().error(f'horizon_s {self.config.horizon_s:g} s is beyond the model\'s '
                                    f'{model.horizon_s:g} s: topic anticipations are skipped until '
                                    f'horizon_s is set within it')

    # ---------------------------------------------------------------- inputs
    def _on_frame(self, msg):
        clock = self.get_clock()
        if clock.ros_time_is_active and clock.now().nanoseconds == 0:
            self.get_logger().warn(
                'use_sim_time is true and no /clock has arrived: skeleton frames are kept, but '
                'anticipations wait for the node clock to run (replay with bag.py play --clock)',
                throttle_duration_sec=5.0)
        stamp, joints, conf = frame_to_arrays(msg)
        with self._lock:
            status, forgotten = self._histories.add(msg.person_id, stamp, joints, conf)
            for pid in forgotten:
                self._frames_of.pop(pid, None)
                self._dirty.discard(pid)
            if status in (ACCEPTED, RESTARTED):
                self._dirty.add(msg.person_id)
                self._frames_of[msg.person_id] = msg.header.frame_id
            else:
                key = (msg.person_id, status)
                self._dropped[key] = self._dropped.get(key, 0) + 1
        if forgotten:
            self.get_logger().warn(f'more than {MAX_PEOPLE} people: forgot {forgotten} (heard '
                                   f'of longest ago)', throttle_duration_sec=5.0)
        if status == RESTARTED:
            self.get_logger().info(f'skeleton stamps of {msg.person_id!r} jumped back in time (a '
                                   f'replay?): its history starts anew', throttle_duration_sec=5.0)
        elif status != ACCEPTED:
            self._report_drops()

    def _report_drops(self, every_s=5.0):
        """Warn, at most every ``every_s`` seconds, how many frames of whom were dropped why.

        One summary instead of a throttled warning per frame, which would hide all people and
        reasons but the first of each period.
        """
        now = time.monotonic()
        with self._lock:
            if not self._dropped or now - self._drops_reported < every_s:
                return
            dropped, self._dropped, self._drops_reported = self._dropped, {}, now
        items = sorted(dropped.items())
        summary = ', '.join(f'{n} of {pid!r} ({reason})' for (pid, reason), n in items[:10])
        if len(items) > 10:
            summary += f' and {sum(n for _, n in items[10:])} more of {len(items) - 10} others'
        self.get_logger().warn(f'skeleton frames dropped: {summary}')

    def _on_object(self, msg):
        if msg.object_class not in KNOWN_OBJECT_CLASSES:
            self.get_logger().warn(f'unknown object class {msg.object_class!r} of '
                                   f'{msg.object_id!r} ignored', throttle_duration_sec=5.0)
            return
        with self._lock:
            self._objects.pop(msg.object_id, None)      # the latest heard of last
            self._objects[msg.object_id] = msg.object_class
        self._forget_objects(self.config.max_objects)

    def _forget_objects(self, limit):
        """Forget the objects heard of longest ago beyond ``limit``, with a throttled warning."""
        with self._lock:
            forgotten = []
            while len(self._objects) > limit:
                oldest = next(iter(self._objects))
                del self._objects[oldest]
                forgotten.append(oldest)
        if forgotten:
            self.get_logger().warn(f'more than max_objects={limit} objects: forgot '
                                   f'{forgotten[:10]}{" ..." if len(forgotten) > 10 else ""} '
                                   f'(heard of longest ago)', throttle_duration_sec=5.0)

    # ---------------------------------------------------------------- periodic anticipation
    def _on_timer(self):
        self._report_drops()
        if self.model is None:
            return
        with self._lock:
            people, self._dirty = self._dirty, set()
            jobs = []
            for pid in people:
                try:
                    poses, roots, stamp = self._histories[pid].resampled(self.config.min_history_s)
                except ValueError:
                    continue
                jobs.append((pid, poses, roots, stamp, self._frames_of.get(pid, '')))
        if jobs:
            with self._job_ready:
                self._job = jobs          # the newest batch replaces a waiting one
                self._job_ready.notify()

    def _work(self):
        while True:
            with self._job_ready:
                while self._job is None and not self._stop:
                    self._job_ready.wait(0.5)
                if self._stop:
                    return
                jobs, self._job = self._job, None
            config = self.config  # one set of parameters per batch
            for pid, poses, roots, stamp, frame in jobs:
                if self._stop:
                    return      # the node is being destroyed: the rest of the batch is dropped
                try:
                    self._anticipate_and_publish(config, pid, poses, roots, stamp, frame)
                except ValueError as e:
                    self.get_logger().warn(f'anticipation of {pid!r} skipped: {e}',
                                           throttle_duration_sec=5.0)
                except Exception:  # a bug: say so loudly, keep anticipating for everyone else
                    self.get_logger().error(f'anticipation of {pid!r} failed:\n{traceback.format_exc()}',
                                            throttle_duration_sec=5.0)

    def _anticipate_and_publish(self, config, pid, poses, roots, stamp, frame):
        """One person's futures on ``anticipations`` (and markers): the worker's unit of work."""
        futures = self.model.anticipate(poses, roots, config.horizon_s, top_k=config.top_k,
                                        random_state=config.seed)
        header = Header(stamp=s_to_stamp(stamp), frame_id=frame)
        with self._lock:
            objects = sorted(self._objects)
        self._pub.publish(futures_to_msg(futures, header, pid, config.horizon_s, objects))
        if self._markers.get_subscription_count() > 0:
            # two periods: at rate_hz below 1 Hz a fixed 1 s left RViz blank in between
            self._markers.publish(futures_to_markers(futures, header, pid,
                                                     lifetime_s=2.0 / config.rate_hz))

    # ---------------------------------------------------------------- service
    def _on_anticipate(self, request, response):
        response.success = False
        if self.model is None:
            response.message = self.model_error
            return response
        horizon = request.horizon_s if request.horizon_s != 0 else self.config.horizon_s
        top_k = int(request.top_k) if request.top_k > 0 else self.config.top_k
        if not MIN_HORIZON_S - 1e-6 <= horizon <= self.model.horizon_s + 1e-6:
            response.message = (f'horizon_s: expected [{MIN_HORIZON_S:.3f}, {self.model.horizon_s:g}] '
                                f'seconds (at least one trajectory step), or 0 for the default '
                                f'{self.config.horizon_s:g} s, got {horizon:g}')
            return response
        if request.seed < 0:
            response.message = f'seed: expected >= 0, got {request.seed}'
            return response
        if not request.history:
            response.message = 'history: expected at least two skeleton frames, got none'
            return response
        if len(request.history) > MAX_REQUEST_FRAMES:
            response.message = (f'history: {len(request.history)} frames, more than the '
                                f'{MAX_REQUEST_FRAMES} accepted; send the last '
                                f'{self.config.history_s:g} s (the history the node uses)')
            return response
        if len(request.objects) > self.config.max_objects:
            response.message = (f'objects: {len(request.objects)} object tracks, more than the '
                                f'{self.config.max_objects} accepted (parameter max_objects)')
            return response
        before_epoch = [i for i, f in enumerate(request.history) if f.header.stamp.sec < 0]
        if before_epoch:
            first = request.history[before_epoch[0]].header.stamp
            response.message = (f'history: {len(before_epoch)} of {len(request.history)} frames '
                                f'stamped before the epoch (first: frame {before_epoch[0]}, '
                                f'sec={first.sec}); stamps are expected >= 0 s')
            return response
        for field, values in (('person_id', {f.person_id for f in request.history}),
                              ('header.frame_id', {f.header.frame_id for f in request.history})):
            if len(values) > 1:     # one person's history, in one frame (the node has no tf)
                response.message = (f'history: frames of {len(values)} different {field} values '
                                    f'({", ".join(sorted(map(repr, values))[:5])}); send one '
                                    f'person\'s frames, all in one frame')
                return response
        # joints and confidence are fixed-size (15) arrays: every frame deserialises to 15 joints
        frames = [frame_to_arrays(f) for f in request.history]
        hist, reasons = history_from_frames(frames, max_history_s=max(self.config.history_s, 1.0))
        unknown = [o.object_class for o in request.objects
                   if o.object_class not in KNOWN_OBJECT_CLASSES]
        try:
            poses, roots, stamp = hist.resampled(self.config.min_history_s)
            futures = self.model.anticipate(poses, roots, horizon, top_k=top_k,
                                            random_state=int(request.seed) or self.config.seed)
        except ValueError as e:
            response.message = f'{e}' + (f' (dropped frames: {reasons})' if reasons else '')
            return response
        pid = request.history[-1].person_id
        header = Header(stamp=s_to_stamp(stamp), frame_id=request.history[-1].header.frame_id)
        known = [o.object_id for o in request.objects if o.object_class in KNOWN_OBJECT_CLASSES]
        response.anticipation = futures_to_msg(futures, header, pid, horizon, known)
        response.success = True
        notes = []
        if len(futures) < top_k:
            notes.append(f'only {len(futures)} of the {top_k} futures requested could be sampled')
        if reasons:
            notes.append(f'dropped frames: {reasons}')
        if unknown:
            notes.append(f'unknown object classes ignored: {sorted(set(unknown))}')
        response.message = 'ok' + ('; ' + '; '.join(notes) if notes else '')
        return response

    def destroy_node(self):
        with self._job_ready:
            self._stop = True
            self._job_ready.notify()
        # let a batch in progress finish before its publishers go (one anticipation < 1 s)
        if self._worker is not threading.current_thread():
            self._worker.join(timeout=5.0)
        return super().destroy_node()


def main(args=None):
    run_node(AnticipationNode, 'anticipation_node', num_threads=2, args=args)


if __name__ == '__main__':
    main()
