import numpy as np
import pytest

from anticipation_node.skeleton_history import (ACCEPTED, RESTARTED, PersonHistories,
                                                 SkeletonHistory, history_from_frames)

from synthetic import arm_swing_sequence


def _frames(seconds=2.0):
    t, J = arm_swing_sequence(seconds=seconds, walk=0.2)
    return t, J


def test_accepts_and_resamples():
    t, J = _frames()
    h = SkeletonHistory(max_history_s=5.0)
    for ti, ji in zip(t, J):
        assert h.add(ti, ji) == ACCEPTED
    poses, roots, stamp = h.resampled(min_history_s=1.0)
    assert poses.shape[1] == 42 and roots.shape == (len(poses), 3)
    assert stamp == pytest.approx(t[-1])
    np.testing.assert_allclose(roots[-1], J[-1, 2])


def test_out_of_order_and_missing_joints():
    t, J = _frames()
    h = SkeletonHistory()
    assert h.add(t[0], J[0]) == ACCEPTED
    assert h.add(t[1], J[1]) == ACCEPTED
    assert h.add(t[0], J[0]) == "out_of_order"
    assert h.add(t[1], J[1]) == "out_of_order"
    bad = J[2].copy()
    bad[12] = np.nan            # the right hand: needed
    assert h.add(t[2], bad) == "missing_required"
    lost_head = J[2].copy()
    lost_head[0] = np.nan       # filled from the last frame, relative to the torso
    assert h.add(t[2], lost_head) == ACCEPTED
    assert np.all(np.isfinite(h._frames[-1][1]))
    np.testing.assert_allclose(h._frames[-1][1][0] - h._frames[-1][1][2], J[1][0] - J[1][2])
    many = J[3].copy()
    many[[0, 1, 3, 4, 7]] = np.nan
    assert h.add(t[3], many) == "too_many_missing"
    conf = np.ones(15)
    conf[12] = 0.0
    assert h.add(t[3], J[3], conf) == "missing_required"
    assert h.add(float("nan"), J[3]) == "bad_stamp"
    with pytest.raises(ValueError, match="joints"):
        h.add(t[4], np.zeros((20, 3)))


def test_frames_that_are_no_skeleton_in_metres_are_implausible():
    t, J = _frames()
    h = SkeletonHistory()
    assert h.add(t[0], J[0] * 1000.0) == "implausible"        # millimetres
    assert h.add(t[0], J[0] * 1e300) == "implausible"         # overflows in the model
    assert h.add(t[0], J[0] + 2e4) == "implausible"
    far_hand = J[0].copy()
    far_hand[12] = far_hand[2] + (0.0, 0.0, 3.1)
    assert h.add(t[0], far_hand) == "implausible"
    assert len(h) == 0
    assert h.add(t[0], J[0] + 5e3) == ACCEPTED                # far from the origin, still a body


def test_first_frame_with_lost_joint_rejected():
    t, J = _frames()
    j = J[0].copy()
    j[0] = np.nan
    assert SkeletonHistory().add(t[0], j) == "too_many_missing"


def test_too_short_and_window():
    t, J = _frames(seconds=4.0)
    h = SkeletonHistory(max_history_s=1.0)
    h.add(t[0], J[0])
    with pytest.raises(ValueError, match="too short"):
        h.resampled()
    for ti, ji in zip(t[1:], J[1:]):
        h.add(ti, ji)
    assert h.duration_s <= 1.0 + 1e-9


def test_history_from_unsorted_frames():
    t, J = _frames()
    frames = [(ti, ji, None) for ti, ji in zip(t, J)]
    rng = np.random.default_rng(0)
    shuffled = [frames[i] for i in rng.permutation(len(frames))] + [frames[3]]
    h, reasons = history_from_frames(shuffled)
    assert len(h) == len(frames) and reasons == {"out_of_order": 1}


def test_a_stream_of_new_people_forgets_the_one_seen_longest_ago():
    t, J = _frames()
    people = PersonHistories(max_people=3)
    for k, pid in enumerate(["a", "b", "c"]):
        assert people.add(pid, t[k], J[k]) == (ACCEPTED, [])
    assert people.add("a", t[3], J[3]) == (ACCEPTED, [])       # a was seen again: b is oldest
    assert people.add("d", t[4], J[4]) == (ACCEPTED, ["b"])
    status, forgotten = people.add("e", t[5], J[5] * 1000.0)    # a rejected frame still counts
    assert status == "implausible" and forgotten == ["c"]
    assert len(people) == 3 and "b" not in people and "a" in people
    assert len(people["a"]) == 2 and len(people["e"]) == 0
    for k in range(100):
        people.add(f"x{k}", t[6], J[6])
    assert len(people) == 3 and "x99" in people


def test_a_jump_back_beyond_the_history_starts_it_anew():
    """A bag played again (or looped) sends its stamps once more: the second pass is no late
    frame but a new timeline, and was dropped frame by frame as out_of_order for ever."""
    t, J = _frames(seconds=4.0)
    h = SkeletonHistory(max_history_s=1.0)
    for ti, ji in zip(t, J):
        assert h.add(ti, ji) == ACCEPTED
    assert h.add(t[-1] - 0.5, J[0]) == "out_of_order"          # late, within the history
    assert h.add(t[0], J[0]) == RESTARTED                      # 4 s back: a replay
    assert len(h) == 1 and h.last_stamp == t[0]
    for ti, ji in zip(t[1:20], J[1:20]):
        assert h.add(ti, ji) == ACCEPTED
    poses, _, stamp = h.resampled()
    assert stamp == t[19] and len(poses) > 1
    lost = J[0].copy()
    lost[0] = np.nan            # a filled joint would come from the other timeline
    assert h.add(t[0], lost) == "too_many_missing" and len(h) == 0


def test_a_frame_stamped_before_the_epoch_is_rejected():
    """A negative stamp (sec < 0) was accepted, and in a replay even started a new history."""
    t, J = _frames(seconds=4.0)
    h = SkeletonHistory(max_history_s=1.0)
    assert h.add(-0.5, J[0]) == "negative_stamp" and len(h) == 0
    for ti, ji in zip(t, J):
        assert h.add(ti, ji) == ACCEPTED
    assert h.add(-10.0, J[0]) == "negative_stamp"              # not a jump back: no restart
    assert h.last_stamp == t[-1] and len(h) > 1
    frames = [(ti - 0.05, ji, None) for ti, ji in zip(t[:5], J[:5])]
    hist, reasons = history_from_frames(frames)
    assert reasons == {"negative_stamp": 1} and len(hist) == 4     # only t[0] - 0.05 < 0
