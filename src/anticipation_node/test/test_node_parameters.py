"""Parameters set at run time take effect, or are refused with the reason (no silent ignore)."""
import os
import time

import pytest

node_module = pytest.importorskip('anticipation_node.node',
                                  reason='rclpy / scene_interfaces not importable: '
                                         'source ros2_ws/env.sh')

from synthetic import arm_swing_sequence  # noqa: E402


@pytest.fixture
def anticipation():
    import rclpy
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(domain_id=50 + os.getpid() % 50)
    node = node_module.AnticipationNode()
    yield node
    node.destroy_node()
    rclpy.shutdown()


def _set(node, name, value):
    from rclpy.parameter import Parameter
    return node.set_parameters([Parameter(name, value=value)])[0]


def test_run_time_parameters_reach_the_config_and_the_timer(anticipation):
    assert anticipation.config.top_k == 3
    for name, value in (('top_k', 5), ('horizon_s', 2.0), ('seed', 7), ('min_history_s', 1.0),
                        ('rate_hz', 4.0)):
        assert _set(anticipation, name, value).successful
        assert getattr(anticipation.config, name) == value
    assert anticipation._timer.timer_period_ns == 250_000_000


@pytest.mark.parametrize('name, value', [('model_path', '/tmp/other.npz'), ('data_dir', '/tmp'),
                                         ('history_s', 5.0)])
def test_start_up_only_parameters_are_refused_with_the_reason(anticipation, name, value):
    before = anticipation.get_parameter(name).value
    result = _set(anticipation, name, value)
    # read-only parameters: rclpy refuses the change before the node's callback
    assert not result.successful
    assert result.reason == f'Trying to set a read-only parameter: {name}.'
    assert anticipation.get_parameter(name).value == before


def test_a_bad_value_is_refused_and_the_config_is_kept(anticipation):
    result = _set(anticipation, 'top_k', 0)
    assert not result.successful and 'top_k' in result.reason
    assert anticipation.config.top_k == 3


def test_the_service_answers_with_the_new_default_top_k(anticipation):
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame

    deadline = time.monotonic() + 30.0   # the shipped model loads on a worker thread
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert anticipation.model is not None, anticipation.model_error
    assert _set(anticipation, 'top_k', 2).successful
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    request = Anticipate.Request(history=[arrays_to_frame(a, b) for a, b in zip(t, joints)],
                                 horizon_s=1.0, top_k=0, seed=0)
    response = anticipation._on_anticipate(request, Anticipate.Response())
    assert response.success, response.message
    assert len(response.anticipation.futures) == 2


def test_a_request_seed_of_0_takes_the_seed_parameter(anticipation):
    """As horizon_s and top_k of 0, and as arrange_objects' seed of 0."""
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame

    deadline = time.monotonic() + 30.0
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert anticipation.model is not None, anticipation.model_error
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    history = [arrays_to_frame(a, b) for a, b in zip(t, joints)]

    def hands(seed):
        request = Anticipate.Request(history=history, horizon_s=1.0, top_k=3, seed=seed)
        response = anticipation._on_anticipate(request, Anticipate.Response())
        assert response.success, response.message
        return [[(p.x, p.y, p.z) for p in f.hand_trajectory] for f in response.anticipation.futures]

    seed0, seed4 = hands(0), hands(4)
    assert seed0 != seed4
    assert _set(anticipation, 'seed', 4).successful
    assert hands(0) == seed4 and hands(4) == seed4


class _FailingModel:
    """Stands in for a model with a bug: every anticipation raises."""

    def anticipate(self, *args, **kwargs):
        raise RuntimeError('a bug in the model')


def test_a_failing_topic_anticipation_is_logged_and_the_worker_goes_on(anticipation):
    deadline = time.monotonic() + 30.0
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    anticipation.model = _FailingModel()
    for _ in range(2):   # two batches: the worker survives the first
        with anticipation._job_ready:
            anticipation._job = [('p1', None, None, 1.0, 'world')]
            anticipation._job_ready.notify()
        deadline = time.monotonic() + 5.0
        while anticipation._job is not None and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.1)
        assert anticipation._job is None and anticipation._worker.is_alive()


def test_a_horizon_beyond_the_loaded_model_is_refused(anticipation):
    deadline = time.monotonic() + 30.0
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    anticipation.model.horizon_s = limit = 2.0   # as if the model had been fitted for 2 s
    result = _set(anticipation, 'horizon_s', limit + 1.0)
    assert not result.successful and "beyond the loaded model's" in result.reason
    assert anticipation.config.horizon_s == 3.0   # kept
    assert _set(anticipation, 'horizon_s', limit).successful


# outside a declared range (seed, horizon_s): refused by rclpy, before the node's own check
@pytest.mark.parametrize('name, value, words', [
    ('seed', -1, 'Parameter seed out of range. Min: 0'),    # numpy refuses it at every tick
    ('min_history_s', 3.0, 'below history_s'),              # no history is ever that long
    ('min_history_s', float('nan'), 'min_history_s'),
    ('horizon_s', 0.01, 'Parameter horizon_s out of range Min: 0.0666'),  # no point in it
    ('horizon_s', float('nan'), 'horizon_s')])
def test_values_that_would_silence_the_topic_are_refused(anticipation, name, value, words):
    before = getattr(anticipation.config, name)
    result = _set(anticipation, name, value)
    assert not result.successful and words in result.reason, result.reason
    assert getattr(anticipation.config, name) == before


def _request(**kwargs):
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    frames = [arrays_to_frame(a, b, person_id='p1') for a, b in zip(t, joints)]
    return Anticipate.Request(history=frames, **kwargs), Anticipate.Response()


def test_the_service_refuses_mixed_people_frames_and_a_pointless_horizon(anticipation):
    deadline = time.monotonic() + 30.0
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    mixed, answer = _request(horizon_s=1.0)
    mixed.history[0].person_id = 'p2'
    response = anticipation._on_anticipate(mixed, answer)
    assert not response.success and "2 different person_id values ('p1', 'p2')" in response.message
    framed, answer = _request(horizon_s=1.0)
    framed.history[3].header.frame_id = 'map'
    response = anticipation._on_anticipate(framed, answer)
    assert not response.success and 'header.frame_id' in response.message, response.message
    tiny, answer = _request(horizon_s=0.01)
    response = anticipation._on_anticipate(tiny, answer)
    assert not response.success and 'one trajectory step' in response.message, response.message
    one_step, answer = _request(horizon_s=0.07)
    response = anticipation._on_anticipate(one_step, answer)
    assert response.success, response.message
    assert all(len(f.hand_trajectory) == 1 and f.trajectory_dt > 0.06
               for f in response.anticipation.futures)


def test_a_replayed_stream_is_anticipated_again(anticipation):
    from anticipation_node.anticipation_conversion import arrays_to_frame
    t, joints = arm_swing_sequence(seconds=5.0, seed=5)
    for _ in range(2):      # the same stamps twice, as a bag played twice
        for a, b in zip(t, joints):
            anticipation._on_frame(arrays_to_frame(a, b, person_id='p1'))
        assert anticipation._histories['p1'].last_stamp == pytest.approx(t[-1])
        assert 'p1' in anticipation._dirty and not anticipation._dropped
        anticipation._dirty.clear()


def test_markers_live_two_periods_of_rate_hz(anticipation, monkeypatch):
    """At 0.5 Hz the markers' fixed 1 s lifetime left RViz without them half of the time."""
    deadline = time.monotonic() + 30.0
    while anticipation.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _set(anticipation, 'rate_hz', 0.5).successful
    history = anticipation._histories
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    for a, b in zip(t, joints):
        history.add('p1', a, b)
    poses, roots, stamp = history['p1'].resampled()
    sent = []
    monkeypatch.setattr(anticipation._markers, 'get_subscription_count', lambda: 1)
    monkeypatch.setattr(anticipation._markers, 'publish', sent.append)
    with anticipation._job_ready:
        anticipation._job = [('p1', poses, roots, stamp, 'world')]
        anticipation._job_ready.notify()
    deadline = time.monotonic() + 10.0
    while not sent and time.monotonic() < deadline:
        time.sleep(0.01)
    assert sent and all(m.lifetime.sec == 4 and m.lifetime.nanosec == 0 for m in sent[0].markers)


def _wait_for_model(node):
    deadline = time.monotonic() + 30.0   # the shipped model loads on a worker thread
    while node.model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert node.model is not None, node.model_error


@pytest.mark.parametrize('value', [0, -3])
def test_a_max_objects_below_one_is_refused(anticipation, value):
    result = _set(anticipation, 'max_objects', value)
    assert not result.successful, result.reason
    assert result.reason.startswith('Parameter max_objects out of range. Min: 1,'), result.reason
    assert anticipation.config.max_objects == 64


def test_a_request_with_more_objects_than_max_objects_is_refused_and_the_next_served(
        anticipation):
    """20,000 object tracks were accepted (0.5 s of the service's thread) and listed."""
    from scene_interfaces.msg import ObjectTrack
    _wait_for_model(anticipation)
    assert _set(anticipation, 'max_objects', 3).successful
    many, answer = _request(horizon_s=1.0)
    many.objects = [ObjectTrack(object_id=f'o{k}', object_class='cup') for k in range(4)]
    response = anticipation._on_anticipate(many, answer)
    assert not response.success
    assert response.message == ('objects: 4 object tracks, more than the 3 accepted '
                                '(parameter max_objects)'), response.message
    few, answer = _request(horizon_s=1.0)
    few.objects = many.objects[:3]
    response = anticipation._on_anticipate(few, answer)
    assert response.success, response.message
    assert response.anticipation.futures[0].object_ids == ['o0', 'o1', 'o2']


def test_the_topic_remembers_max_objects_and_warns_of_the_forgotten(anticipation, monkeypatch):
    from scene_interfaces.msg import ObjectTrack
    warnings = []
    monkeypatch.setattr(anticipation, 'get_logger', lambda: _Recorder(warnings))
    assert _set(anticipation, 'max_objects', 2).successful
    for k in range(3):
        anticipation._on_object(ObjectTrack(object_id=f'o{k}', object_class='cup'))
    assert list(anticipation._objects) == ['o1', 'o2']
    assert any("more than max_objects=2 objects: forgot ['o0']" in w for w in warnings), warnings
    assert _set(anticipation, 'max_objects', 1).successful      # a lower limit applies at once
    assert list(anticipation._objects) == ['o2']


class _Recorder:
    """A logger that keeps the warnings."""

    def __init__(self, out):
        self.out = out

    def warn(self, message, **kwargs):
        self.out.append(message)

    def info(self, message, **kwargs):
        pass


def test_frames_stamped_before_the_epoch_are_dropped_and_counted(anticipation, monkeypatch):
    """They were accepted and their stamp echoed back in the anticipations."""
    from anticipation_node.anticipation_conversion import arrays_to_frame
    warnings = []
    monkeypatch.setattr(anticipation, 'get_logger', lambda: _Recorder(warnings))
    t, joints = arm_swing_sequence(seconds=1.0, seed=5)
    for a, b in zip(t, joints):
        frame = arrays_to_frame(a, b, person_id='p1')
        frame.header.stamp.sec = -5
        anticipation._on_frame(frame)
    assert warnings == ["skeleton frames dropped: 1 of 'p1' (negative_stamp)"]  # then throttled
    assert anticipation._dropped == {('p1', 'negative_stamp'): len(t) - 1}
    assert 'p1' not in anticipation._dirty and len(anticipation._histories['p1']) == 0


def test_a_request_with_a_frame_stamped_before_the_epoch_is_refused(anticipation):
    _wait_for_model(anticipation)
    request, answer = _request(horizon_s=1.0)
    request.history[4].header.stamp.sec = -1
    response = anticipation._on_anticipate(request, answer)
    assert not response.success
    assert response.message.startswith('history: 1 of 30 frames stamped before the epoch '
                                       '(first: frame 4, sec=-1)'), response.message
    request, answer = _request(horizon_s=1.0)
    response = anticipation._on_anticipate(request, answer)
    assert response.success and response.anticipation.header.stamp.sec >= 0, response.message
