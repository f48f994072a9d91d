import numpy as np
import pytest

from anticipation_node.hand_anticipation import (HandTrajectoryAnticipator,
                                                 NearestNeighbourFuture, softmax)
from anticipation_node.motion_library import RATE_HZ, MotionLibrary, to_uniform
from anticipation_node.trajectory import modified_hausdorff

from synthetic import arm_swing_sequence, uniform


@pytest.fixture(scope="module")
def train():
    return [uniform(seconds=16.0, group=g, phase=0.7 * g, seed=g) for g in range(3)]


def _fit(train, model, **kw):
    kw.setdefault("n_calibration", 6)
    return HandTrajectoryAnticipator(human_model=model, n_components=1, n_candidates=6,
                                     n_active=40, max_iter=40, pose_iter=8, horizon_s=2.0,
                                     random_state=0, **kw).fit(train)


@pytest.mark.parametrize("model", ["none", "highdim", "ppca", "gplvm"])
def test_distribution_sums_to_one_and_beats_chance(train, model):
    a = _fit(train, model)
    test = uniform(seconds=12.0, group=9, phase=2.0, seed=11)
    i = 60
    fut = a.anticipate(test.poses[: i + 1], test.roots[: i + 1], horizon_s=2.0, top_k=3,
                       random_state=1)
    assert len(fut) == 3
    assert sum(f.probability for f in fut) == pytest.approx(1.0)
    assert all(fut[j].probability >= fut[j + 1].probability for j in range(2))
    nf = int(2.0 * RATE_HZ)
    assert fut[0].hand.shape == (nf, 3)
    true = test.hands[i + 1: i + 1 + nf]
    err = modified_hausdorff(fut[0].hand, true)
    static = modified_hausdorff(np.repeat(test.hands[i][None], nf, axis=0), true)
    assert err < static       # the periodic swing is anticipated better than standing still


def test_same_seed_same_output(train):
    a = _fit(train, "ppca", model_weight=0.01)
    test = uniform(seconds=8.0, group=9, phase=1.0, seed=3)
    f1 = a.anticipate(test.poses[:40], test.roots[:40], 1.0, random_state=5)
    f2 = a.anticipate(test.poses[:40], test.roots[:40], 1.0, random_state=5)
    np.testing.assert_array_equal(f1[0].hand, f2[0].hand)


def test_bad_input(train):
    a = _fit(train, "none")
    test = uniform(seconds=8.0, group=9)
    with pytest.raises(ValueError, match="too short"):
        a.anticipate(test.poses[:3], test.roots[:3])
    bad = test.poses[:40].copy()
    bad[5, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        a.anticipate(bad, test.roots[:40])
    with pytest.raises(ValueError, match="horizon_s"):
        a.anticipate(test.poses[:40], test.roots[:40], horizon_s=50.0)
    with pytest.raises(ValueError, match="top_k"):
        a.anticipate(test.poses[:40], test.roots[:40], top_k=0)
    with pytest.raises(ValueError, match="poses: expected"):
        a.anticipate(test.poses[:40, :10], test.roots[:40])
    with pytest.raises(ValueError, match="human_model"):
        HandTrajectoryAnticipator(human_model="lstm").fit(train)
    with pytest.raises(RuntimeError, match="fit"):
        HandTrajectoryAnticipator().anticipate(test.poses, test.roots)


def test_nearest_neighbour_future_copies_motion(train):
    nn = NearestNeighbourFuture(horizon_s=2.0).fit(train)
    test = uniform(seconds=8.0, group=9, phase=0.7, seed=0)   # same phase as group 1
    pred = nn.predict(test.poses[:31], test.roots[:31], 2.0)
    assert pred.shape == (30, 3)
    assert modified_hausdorff(pred, test.hands[31:61]) < 0.05


def test_library_and_uniform_checks():
    with pytest.raises(ValueError, match="times"):
        to_uniform(np.array([0.0, 0.0, 1.0]), np.zeros((3, 15, 3)))
    t, J = arm_swing_sequence(seconds=1.0)
    short = to_uniform(t, J)
    with pytest.raises(ValueError, match="no sequence"):
        MotionLibrary(history_s=0.5, horizon_s=3.0).fit([short])


def test_softmax():
    p = softmax([0.0, np.log(3.0)])
    np.testing.assert_allclose(p, [0.25, 0.75])
    np.testing.assert_allclose(softmax([-np.inf, -np.inf]), [0.5, 0.5])
    with pytest.raises(ValueError, match="scores"):
        softmax([])


def test_save_load_round_trip(train, tmp_path):
    a = _fit(train, "gplvm", model_weight=0.01)
    path = tmp_path / "model.npz"
    a.save(path)
    b = HandTrajectoryAnticipator.load(path)
    test = uniform(seconds=8.0, group=9, phase=1.0, seed=3)
    fa = a.anticipate(test.poses[:40], test.roots[:40], 1.0, random_state=2)
    fb = b.anticipate(test.poses[:40], test.roots[:40], 1.0, random_state=2)
    np.testing.assert_allclose(fa[0].hand, fb[0].hand, atol=1e-9)
    assert fa[0].action_now == 0
    with pytest.raises(RuntimeError, match="save"):
        _fit(train, "none").save(path)
