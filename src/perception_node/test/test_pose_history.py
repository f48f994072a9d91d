"""PoseHistory: each cloud takes the camera pose of its own stamp."""
import threading
import time

import numpy as np
import pytest

from perception_node.pose_history import PoseHistory

S = 1_000_000_000  # nanoseconds per second


def _history(*stamps_s, frame='world'):
    history = PoseHistory()
    for t in stamps_s:
        history.add(frame, int(t * S), [t, 0.0, 1.6])
    return history


def test_a_cloud_takes_the_pose_of_its_stamp_not_the_latest():
    match = _history(1.0, 1.1, 1.2, 1.3).lookup('world', int(1.1 * S))
    assert match.position.tolist() == [1.1, 0.0, 1.6] and match.offset_s == 0.0


def test_the_nearest_pose_when_none_has_the_stamp():
    match = _history(1.0, 2.0).lookup('world', int(1.9 * S), wait_s=0.0)
    assert match.position[0] == 2.0 and match.offset_s == pytest.approx(0.1)


def test_poses_of_another_frame_do_not_count():
    history = _history(1.0)
    history.add('map', 2 * S, [9.0, 9.0, 9.0])
    assert history.lookup('world', 2 * S, wait_s=0.0).position[0] == 1.0
    assert history.lookup('odom', 2 * S) is None


def test_a_zero_stamp_takes_the_latest_pose():
    assert _history(2.0, 1.0).lookup('world', 0).position[0] == 1.0   # arrival order


def test_a_cloud_waits_for_its_pose_still_on_its_way():
    history = _history(1.0)
    later = threading.Timer(0.05, history.add, ('world', 2 * S, [2.0, 0.0, 1.6]))
    later.start()
    started = time.monotonic()
    match = history.lookup('world', 2 * S, wait_s=5.0)
    later.join()
    assert match.position[0] == 2.0 and time.monotonic() - started < 4.0


def test_the_wait_is_bounded_and_gives_the_nearest():
    started = time.monotonic()
    match = _history(1.0).lookup('world', 2 * S, wait_s=0.1)
    assert 0.09 <= time.monotonic() - started < 2.0
    assert match.position[0] == 1.0 and match.offset_s == pytest.approx(-1.0)


def test_no_wait_when_a_newer_pose_has_arrived():
    started = time.monotonic()
    match = _history(1.0, 3.0).lookup('world', 2 * S, wait_s=5.0)
    assert time.monotonic() - started < 1.0 and match.position[0] in (1.0, 3.0)


def test_only_the_last_poses_are_kept():
    history = PoseHistory(length=2)
    for t in (1, 2, 3):
        history.add('world', t * S, [t, 0.0, 0.0])
    assert history.lookup('world', 1 * S, wait_s=0.0).position[0] == 2.0
    with pytest.raises(ValueError, match='length'):
        PoseHistory(length=0)
    assert np.isfinite(history.lookup('world', 0).position).all()


def test_a_pose_stamped_zero_holds_for_every_cloud_without_a_wait():
    # a fixed camera's pose published by hand (ros2 topic pub stamps 0): every cloud waited
    # the whole wait_s for a newer pose, and was told the pose was 1.8e9 s off its stamp
    history = _history(1.0)
    history.add('world', 0, [5.0, 0.0, 1.6])
    started = time.monotonic()
    match = history.lookup('world', 1_800_000_000 * S, wait_s=5.0)
    assert time.monotonic() - started < 1.0
    assert match.position[0] == 5.0 and match.offset_s == 0.0
    # a newer stamped pose supersedes it, and the stamp-0 one is no candidate of the nearest
    history.add('world', 3 * S, [3.0, 0.0, 1.6])
    match = history.lookup('world', int(0.1 * S), wait_s=0.0)
    assert match.position[0] == 1.0 and match.offset_s == pytest.approx(0.9)
