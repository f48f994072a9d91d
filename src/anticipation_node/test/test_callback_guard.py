"""An unexpected exception in anticipate is answered, one in the skeleton_frames callback drops
that frame, and the node keeps running.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import sys
import time
from pathlib import Path

import pytest

from synthetic import arm_swing_sequence

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('anticipation_node.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import raise_once, serve  # noqa: E402


def test_an_unexpected_error_is_answered_and_the_next_request_served(monkeypatch):
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    request = Anticipate.Request(history=[arrays_to_frame(a, b) for a, b in zip(t, joints)],
                                 horizon_s=3.0, top_k=2, seed=0)
    with serve(node_module.AnticipationNode) as served:   # the shipped model
        deadline = time.monotonic() + 30   # it loads on a worker thread
        while served.node.model is None and time.monotonic() < deadline:
            time.sleep(0.1)
        assert served.node.model is not None, served.node.model_error
        good = served.call(Anticipate, 'anticipate', request)
        assert good.success and len(good.anticipation.futures) == 2, good.message
        monkeypatch.setattr(node_module, 'history_from_frames',
                            raise_once(node_module.history_from_frames))
        bad = served.call(Anticipate, 'anticipate', request)
        assert not bad.success and not bad.anticipation.futures
        assert bad.message.startswith('internal error in anticipate: RuntimeError: injected bug')
        again = served.call(Anticipate, 'anticipate', request)
    assert again.success, again.message
    assert again.anticipation.futures == good.anticipation.futures   # same seed, same futures


def test_an_unexpected_error_in_the_frame_callback_drops_that_frame_only(monkeypatch):
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.msg import ActivityAnticipation, SkeletonFrame

    from anticipation_node.anticipation_conversion import arrays_to_frame
    _, joints = arm_swing_sequence(seconds=2.0, seed=5)
    convert = raise_once(node_module.frame_to_arrays)
    monkeypatch.setattr(node_module, 'frame_to_arrays', convert)
    with serve(node_module.AnticipationNode, 'rate_hz:=10.0') as served:
        publisher = served.caller.create_publisher(SkeletonFrame, 'skeleton_frames',
                                                   qos_profile_sensor_data)
        sent = []

        def publish():   # the next frame of the swing, 30 Hz stamps
            k = len(sent)
            sent.append(1)
            publisher.publish(arrays_to_frame(10.0 + k / 30.0, joints[k % len(joints)],
                                              person_id='p1'))
        out = served.wait_for_message(ActivityAnticipation, 'anticipations', publish=publish,
                                      every_s=0.03)
    assert len(convert.calls) >= 2       # the first frame heard raised; later ones were kept
    assert out.person_id == 'p1' and len(out.futures) == 3, out   # top_k 3


def test_a_corrupt_model_file_is_reported_not_loading_for_ever(tmp_path):
    """np.load raises zipfile.BadZipFile (not an OSError) on a broken archive."""
    from scene_interfaces.srv import Anticipate

    from anticipation_node.anticipation_conversion import arrays_to_frame
    bad = tmp_path / 'broken.npz'
    bad.write_bytes(b'PK\x03\x04' + bytes(40))
    t, joints = arm_swing_sequence(seconds=2.0, seed=5)
    request = Anticipate.Request(history=[arrays_to_frame(a, b) for a, b in zip(t, joints)],
                                 horizon_s=3.0, top_k=2, seed=0)
    with serve(node_module.AnticipationNode, f'model_path:={bad}') as served:
        deadline = time.monotonic() + 30
        while served.node.model_error.startswith('model still loading') and time.monotonic() < deadline:
            time.sleep(0.1)
        answer = served.call(Anticipate, 'anticipate', request)
    assert not answer.success and served.node.model is None
    assert answer.message.startswith('no model: BadZipFile: '), answer.message
