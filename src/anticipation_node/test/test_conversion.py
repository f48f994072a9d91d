"""Round trips of the ROS conversion layer (skipped where the messages are not importable)."""
import numpy as np
import pytest

pytest.importorskip("scene_interfaces.msg", reason="scene_interfaces not built: source ros2_ws/env.sh")

from anticipation_node.anticipation_conversion import (  # noqa: E402
    arrays_to_frame, frame_to_arrays, futures_to_markers, futures_to_msg, s_to_stamp, stamp_to_s)
from anticipation_node.hand_anticipation import HandFuture  # noqa: E402


def test_frame_round_trip_keeps_nan_and_confidence():
    rng = np.random.default_rng(0)
    j = rng.normal(size=(15, 3))
    j[4] = np.nan
    msg = arrays_to_frame(12.25, j, person_id="p")
    t, j2, c = frame_to_arrays(msg)
    assert t == pytest.approx(12.25)
    np.testing.assert_array_equal(np.isnan(j2), np.isnan(j))
    np.testing.assert_allclose(j2[~np.isnan(j)], j[~np.isnan(j)])
    assert c[4] == 0.0 and c[0] == 1.0
    assert stamp_to_s(s_to_stamp(3.999999999)) == pytest.approx(3.999999999, abs=1e-9)


def test_frames_of_the_wrong_shape_are_refused_before_they_reach_a_message():
    with pytest.raises(ValueError, match=r"joints: expected \(15, 3\) metres, got \(14, 3\)"):
        arrays_to_frame(0.0, np.zeros((14, 3)))
    with pytest.raises(ValueError, match=r"joints: expected \(15, 3\) metres, got \(45,\)"):
        arrays_to_frame(0.0, np.zeros(45))
    with pytest.raises(ValueError, match=r"confidence: expected \(15,\)"):
        arrays_to_frame(0.0, np.zeros((15, 3)), confidence=np.ones(16))


def test_futures_to_msg_and_markers():
    from std_msgs.msg import Header
    fut = [HandFuture(probability=p, times=np.arange(1, 4) / 15.0, hand=np.full((3, 3), p),
                      key_times=np.array([0.2]), key_poses=np.zeros((1, 42)),
                      key_roots=np.zeros((1, 3)), action_now=3, action_next=4)
           for p in (0.7, 0.3)]
    msg = futures_to_msg(fut, Header(frame_id="kinect"), "p", 0.2, objects=["cup1"])
    assert msg.current_sub_activity == "pickUp" and msg.futures[0].sub_activity == "carry"
    assert [f.probability for f in msg.futures] == pytest.approx([0.7, 0.3])
    assert msg.futures[0].hand_trajectory[2].x == pytest.approx(0.7)
    assert msg.futures[0].trajectory_dt == pytest.approx(1 / 15.0)
    assert msg.futures[0].object_ids == ["cup1"]
    ma = futures_to_markers(fut, Header(frame_id="kinect"))
    assert len(ma.markers) == 3 and len(ma.markers[2].points) == 28


def test_a_single_point_future_says_when_its_point_is():
    from std_msgs.msg import Header
    one = HandFuture(probability=1.0, times=np.array([1 / 15.0]), hand=np.zeros((1, 3)),
                     key_times=np.array([1 / 15.0]), key_poses=np.zeros((1, 42)),
                     key_roots=np.zeros((1, 3)), action_now=0, action_next=0)
    msg = futures_to_msg([one], Header(frame_id="kinect"), "p", 0.1)
    assert msg.futures[0].trajectory_dt == pytest.approx(1 / 15.0)   # was 0.0
