"""anticipation_node as a separate process, over DDS: topic, markers, service, bad input."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from synthetic import arm_swing_sequence, uniform

pytestmark = pytest.mark.integration

PKG = Path(__file__).resolve().parents[1]
CONFIG = PKG / 'config' / 'anticipation_node.yaml'


def _ros_or_skip():
    try:
        import rclpy  # noqa: F401
        from scene_interfaces.msg import SkeletonFrame  # noqa: F401
    except ImportError as exc:
        pytest.skip(f'ROS 2 or scene_interfaces not importable ({exc}): source ros2_ws/env.sh')


def _launch(tmp_path, *params):
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(50 + os.getpid() % 50))
    env['PYTHONPATH'] = str(PKG) + os.pathsep + env.get('PYTHONPATH', '')
    log = open(tmp_path / 'node.log', 'wb')
    args = [a for p in params for a in ('-p', p)]
    proc = subprocess.Popen(
        [sys.executable, '-c', 'from anticipation_node.node import main; main()',
         '--ros-args', '--params-file', str(CONFIG), *args],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    return proc, log


def _stop(proc, log):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    log.close()


N_CANDIDATES = 6      # futures the test model samples


@pytest.fixture(scope='module')
def node_process(tmp_path_factory):
    """One node with a small model, shared by the tests of this module."""
    _ros_or_skip()
    from anticipation_node.hand_anticipation import HandTrajectoryAnticipator
    tmp_path = tmp_path_factory.mktemp('anticipation')
    train = [uniform(seconds=16.0, group=g, phase=0.7 * g, seed=g) for g in range(3)]
    model = HandTrajectoryAnticipator(human_model='gplvm', n_components=1,
                                      n_candidates=N_CANDIDATES, n_active=40, max_iter=30,
                                      pose_iter=8, horizon_s=3.0, model_weight=0.01,
                                      random_state=0).fit(train)
    model.save(tmp_path / 'model.npz')
    proc, log = _launch(tmp_path, f'model_path:={tmp_path / "model.npz"}', 'rate_hz:=4.0')
    yield proc, tmp_path / 'node.log'
    _stop(proc, log)


def _first_answer(client, executor, request, timeout=60.0, resend_s=10.0):
    """The first answer that is not 'model still loading' (the model loads on a worker thread).

    A request sent right after discovery is sent again when no answer came within
    ``resend_s``: its reply can be lost to the discovery race (the server not yet matched to
    the client's reply reader), which failed this test once in a fresh-clone CI under load.
    """
    from anticipation_node.client_node import spin_until
    deadline = time.monotonic() + timeout
    while True:
        fut = client.call_async(request)
        if not spin_until(fut.done, executor, resend_s):
            client.remove_pending_request(fut)
            assert time.monotonic() < deadline, f'anticipate did not answer within {timeout} s'
            continue
        res = fut.result()
        if res.success or 'loading' not in res.message or time.monotonic() > deadline:
            return res
        time.sleep(0.1)


def test_node_answers_with_the_shipped_model(tmp_path):
    """The package's parameter file (model_path: default) loads the shipped 10 s model."""
    _ros_or_skip()
    import rclpy
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    from anticipation_node.client_node import anticipate_client, spin_until

    proc, log = _launch(tmp_path)
    t, J = arm_swing_sequence(seconds=2.0, seed=5)
    rclpy.init()
    try:
        _, executor, client = anticipate_client('anticipation_default_model_client')
        assert spin_until(client.service_is_ready, executor, 30.0)
        req = Anticipate.Request(history=[arrays_to_frame(a, b) for a, b in zip(t, J)],
                                 horizon_s=10.0, top_k=2, seed=0)
        res = _first_answer(client, executor, req, timeout=30.0)
        assert res.success, res.message + (tmp_path / 'node.log').read_text()
        assert len(res.anticipation.futures) == 2
        assert len(res.anticipation.futures[0].hand_trajectory) == 150      # 10 s at 15 Hz
    finally:
        rclpy.shutdown()
        _stop(proc, log)


@pytest.fixture(scope='module')
def client(node_process):
    """(node, executor, anticipate client) of a test client, once the model has loaded."""
    import rclpy

    from anticipation_node.client_node import anticipate_client, spin_until
    _, log = node_process
    rclpy.init()
    node, executor, client = anticipate_client('anticipation_test_client')
    assert spin_until(client.service_is_ready, executor, 30.0), log.read_text()
    yield node, executor, client
    node.destroy_node()
    rclpy.try_shutdown()


def _good_request(t, J):
    from scene_interfaces.msg import ObjectTrack
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    good = Anticipate.Request(history=[arrays_to_frame(a, b, person_id='p1')
                                       for a, b in zip(t, J)], horizon_s=2.0, top_k=3, seed=1)
    good.objects = [ObjectTrack(object_id='o1', object_class='cup'),
                    ObjectTrack(object_id='o2', object_class='spaceship')]
    return good


def _assert_same_good_answer(res, reference):
    """3 futures of 2 s, probabilities summing to 1, exactly those of ``reference``."""
    assert res.success, res.message
    probs = [f.probability for f in res.anticipation.futures]
    assert len(probs) == 3 and abs(sum(probs) - 1.0) < 1e-5
    assert len(res.anticipation.futures[0].hand_trajectory) == 30      # 2 s at 15 Hz
    assert "unknown object classes ignored: ['spaceship']" in res.message, res.message
    assert res.anticipation.futures[0].object_ids == ['o1']
    assert probs == [f.probability for f in reference.anticipation.futures]
    assert res.anticipation.futures[0].hand_trajectory == \
        reference.anticipation.futures[0].hand_trajectory


def test_bad_requests_are_answered_and_a_good_one_follows(client, node_process):
    from scene_interfaces.msg import SkeletonFrame
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    from anticipation_node.client_node import spin_until
    from anticipation_node.node import MAX_REQUEST_FRAMES

    _, executor, anticipate = client
    proc, log = node_process
    t, J = arm_swing_sequence(seconds=4.0, seed=5)
    good = _good_request(t, J)
    reference = _first_answer(anticipate, executor, good)
    assert reference.success, reference.message + log.read_text()

    def call(req):
        fut = anticipate.call_async(req)
        assert spin_until(fut.done, executor, 30.0), log.read_text()
        return fut.result()

    def frames(joints, stamps=t, confidence=None):
        return [arrays_to_frame(a, b, confidence) for a, b in zip(stamps, joints)]

    def lost(joint, every):
        out = J.copy()
        out[::every, joint] = np.nan
        return out

    long_history = [SkeletonFrame(header=good.history[k % len(t)].header,
                                  joints=good.history[k % len(t)].joints)
                    for k in range(MAX_REQUEST_FRAMES + 1)]
    refused = (
        (Anticipate.Request(), 'history: expected at least two skeleton frames, got none'),
        (Anticipate.Request(history=good.history[:3]), 'history too short'),
        (Anticipate.Request(history=frames(np.full_like(J, np.nan))), "'missing_required': 60"),
        (Anticipate.Request(history=frames(J, confidence=np.zeros(15))), "'missing_required': 60"),
        (Anticipate.Request(history=frames(J, stamps=np.ones(len(t)))), "'out_of_order': 59"),
        (Anticipate.Request(history=frames(J * 1000.0)), "'implausible': 60"),     # millimetres
        (Anticipate.Request(history=frames(J * 1e300)), "'implausible': 60"),
        (Anticipate.Request(history=good.history, horizon_s=60.0),
         'horizon_s: expected [0.067, 3] seconds (at least one trajectory step), or 0 for the '
         'default 3 s, got 60'),
        (Anticipate.Request(history=good.history, horizon_s=float('nan')), 'got nan'),
        (Anticipate.Request(history=good.history, horizon_s=-1.0), 'got -1'),
        (Anticipate.Request(history=good.history, seed=-1), 'seed: expected >= 0, got -1'),
        (Anticipate.Request(history=long_history),
         f'history: {MAX_REQUEST_FRAMES + 1} frames, more than the {MAX_REQUEST_FRAMES} accepted'),
    )
    for request, words in refused:
        res = call(request)
        assert not res.success and words in res.message, (words, res.message)
        assert proc.poll() is None, log.read_text()
        _assert_same_good_answer(call(good), reference)          # nothing lost

    accepted = (
        (Anticipate.Request(history=list(reversed(good.history))), 'ok'),      # sorted by stamp
        (Anticipate.Request(history=good.history + good.history), "'out_of_order': 60"),
        (Anticipate.Request(history=frames(lost(12, 5))),
         "dropped frames: {'missing_required': 12}"),
        (Anticipate.Request(history=frames(lost(13, 2))), 'ok'),       # left foot: filled
        (Anticipate.Request(history=good.history, top_k=2 ** 32 - 1),
         f'only {N_CANDIDATES} of the {2 ** 32 - 1} futures requested could be sampled'),
    )
    for request, words in accepted:
        res = call(request)
        assert res.success and words in res.message, (words, res.message)
        assert abs(sum(f.probability for f in res.anticipation.futures) - 1.0) < 1e-5
        _assert_same_good_answer(call(good), reference)
    assert len(call(accepted[-1][0]).anticipation.futures) == N_CANDIDATES
    # a message with the wrong number of joints cannot be sent: refused before it is built
    with pytest.raises(ValueError, match='joints: expected'):
        arrays_to_frame(0.0, J[0, :14])


def test_node_anticipates_over_dds_and_survives_bad_input(client, node_process):
    from geometry_msgs.msg import Point
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.msg import ActivityAnticipation, ObjectTrack, SkeletonFrame
    from visualization_msgs.msg import MarkerArray

    from anticipation_node.anticipation_conversion import arrays_to_frame
    from anticipation_node.client_node import spin_until
    from anticipation_node.node import MAX_PEOPLE

    node, executor, anticipate = client
    proc, log = node_process
    t, J = arm_swing_sequence(seconds=4.0, seed=5)
    got, markers = [], []
    node.create_subscription(ActivityAnticipation, 'anticipations', got.append, 10)
    node.create_subscription(MarkerArray, 'anticipation_markers', markers.append, 1)
    pub = node.create_publisher(SkeletonFrame, 'skeleton_frames', qos_profile_sensor_data)
    objs = node.create_publisher(ObjectTrack, 'object_tracks', 10)
    assert spin_until(lambda: pub.get_subscription_count() and objs.get_subscription_count(),
                      executor, 30.0)

    # object tracks: an unknown class, and a known one with 10^5 observations
    objs.publish(ObjectTrack(object_id='x', object_class='spaceship'))
    many = [Point(x=0.01 * k) for k in range(100_000)]
    objs.publish(ObjectTrack(object_id='big_cup', object_class='cup', positions=many))
    # frames: too short a history (p_short), millimetres (p_mm), and p2 with NaN joints and
    # late stamps among good frames
    # late stamps among good frames, after a crowd of more people than the node remembers,
    # at about a tracker's 30 Hz
    # (twice as many as it remembers, two frames each: best effort may lose many of them)
    crowd = [(f'crowd{k}', J[:2]) for k in range(2 * MAX_PEOPLE)]
    for name, skeletons in crowd + [('p_short', J[:3]), ('p_mm', 1000.0 * J[:20])]:
        for a, b in zip(t, skeletons):
            pub.publish(arrays_to_frame(a, b, person_id=name))
            spin_until(lambda: False, executor, 1 / 30, step_s=0.01)
    for k, (a, b) in enumerate(zip(t, J)):
        if k % 7 == 3:
            bad = b.copy()
            bad[12] = np.nan
            pub.publish(arrays_to_frame(a, bad, person_id='p2'))
        if k % 11 == 5:
            pub.publish(arrays_to_frame(a - 1.0, b, person_id='p2'))
        pub.publish(arrays_to_frame(a, b, person_id='p2'))
        spin_until(lambda: False, executor, 1 / 30, step_s=0.01)

    def of_p2():
        return [m for m in got if m.person_id == 'p2']

    def with_big_cup():   # the 2.4 MB track may be stored after the first anticipation
        return [m for m in of_p2() if m.futures and m.futures[0].object_ids == ['big_cup']]

    assert spin_until(lambda: with_big_cup() and markers, executor, 30.0), \
        ([m.futures[0].object_ids for m in of_p2() if m.futures], len(markers), log.read_text())
    msg = with_big_cup()[-1]
    assert abs(sum(f.probability for f in msg.futures) - 1) < 1e-5
    assert any(m.type == m.LINE_STRIP for m in markers[-1].markers)
    assert {m.person_id for m in got} == {'p2'}      # the others: too short or no skeleton
    assert proc.poll() is None, log.read_text()
    # dropped frames are counted per person and reason in a warning (one every 5 s at most);
    # best effort may lose a few of p2's bad frames, but not all of them
    words = ("skeleton frames dropped: ", "of 'p2' (", "of 'p_mm' (implausible)",
             "unknown object class 'spaceship'", f'more than {MAX_PEOPLE} people: forgot')

    def all_said():
        return all(w in log.read_text() for w in words)

    # under load, best effort may deliver fewer than MAX_PEOPLE of the crowd: until the node
    # says it forgot someone, a new crowd of two frames each follows (at most three more)
    for extra in range(1, 4):
        if spin_until(all_said, executor, 6.0):
            break
        for k in range(2 * MAX_PEOPLE):
            for a, b in zip(t[:2], J[:2]):
                pub.publish(arrays_to_frame(a, b, person_id=f'crowd{extra}_{k}'))
            spin_until(lambda: False, executor, 1 / 30, step_s=0.01)
    assert spin_until(all_said, executor, 15.0), log.read_text()
