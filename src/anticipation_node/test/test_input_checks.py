"""Bad input to the anticipation algorithms is refused where it enters, naming the argument."""
import re

import numpy as np
import pytest

from anticipation_node import cad_features, motion_library, pose_synthesis, skeleton, trajectory
from anticipation_node.activity_anticipation import ActivityAnticipator, frame_label_distribution
from anticipation_node.gplvm import GPLVM, farthest_point_indices, kmeanspp_indices, rbf
from anticipation_node.hand_anticipation import (HandTrajectoryAnticipator, NearestNeighbourFuture,
                                                 softmax)
from anticipation_node.ppca import PPCA
from anticipation_node.skeleton import D_POSE
from anticipation_node.temporal_crf import TemporalCRF
from synthetic import arm_swing_sequence, uniform


@pytest.fixture(scope="module")
def data():
    return np.random.default_rng(0).standard_normal((30, 6))


@pytest.fixture(scope="module")
def models(data):
    return {"gplvm": GPLVM(n_components=2, n_active=30, max_iter=5, random_state=0).fit(data),
            "ppca": PPCA(n_components=2).fit(data)}


@pytest.mark.parametrize("name", ["gplvm", "ppca"])
def test_latent_models_refuse_wrong_widths_and_nan(models, name):
    m = models[name]
    with pytest.raises(ValueError, match="H: contains NaN"):
        m.transform(np.full((2, 6), np.nan))
    with pytest.raises(ValueError, match="X: contains NaN"):
        m.predict(np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match=r"H: expected \(n, 6\)"):
        m.log_likelihood(np.zeros((2, 2)), np.zeros((2, 5)))
    with pytest.raises(ValueError, match="same number of rows"):
        m.log_likelihood(np.zeros((2, 2)), np.zeros((3, 6)))
    with pytest.raises(ValueError, match=r"X: expected \(n, 2\)"):
        m.latent_log_density(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"x: expected \(2,\)"):
        m.variance_and_grad(np.zeros(3))
    with pytest.raises(ValueError, match=r"X: expected \(n, 2\)"):
        m.variance_and_grad_batch(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"h: expected \(6,\)"):
        m.transform_and_jacobian(np.zeros(5))
    with pytest.raises(ValueError, match=r"H: expected \(n, 6\)"):
        m.transform_and_vjp_batch(np.zeros((2, 5)))


def test_unfitted_ppca_and_gplvm_hyperparameters_are_refused(data):
    with pytest.raises(RuntimeError, match="PPCA: call fit"):
        PPCA().transform(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="bc_width"):
        GPLVM(bc_width=0.0, n_active=30).fit(data)
    with pytest.raises(ValueError, match="max_iter"):
        GPLVM(max_iter=-1, n_active=30).fit(data)
    with pytest.raises(ValueError, match="n: expected an int >= 1"):
        farthest_point_indices(data, 0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="n: expected an int >= 1"):
        kmeanspp_indices(data, 0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="a, b"):
        rbf(np.zeros((2, 3)), np.zeros((2, 4)), 1.0)


def test_gplvm_from_npz_dict_refuses_arrays_that_do_not_fit(models):
    d = models["gplvm"].to_npz_dict()
    GPLVM.from_npz_dict(d)
    with pytest.raises(ValueError, match="bc_params"):
        GPLVM.from_npz_dict({**d, "bc_params": d["bc_params"][:-1]})
    with pytest.raises(ValueError, match="kernel"):
        GPLVM.from_npz_dict({**d, "kernel": -d["kernel"]})
    # the message says what was read; a vector or an infinite width is refused the same way
    for width in (np.array([1.0, 2.0]), np.array(np.inf), np.array(0.0)):
        with pytest.raises(ValueError, match=r"one finite bc_width > 0 \(latent units\), got "
                                             r"kernel \[.*\], bc_width "
                                             + re.escape(str(width.tolist()))):
            GPLVM.from_npz_dict({**d, "bc_width": width})


@pytest.fixture(scope="module")
def crf():
    rng = np.random.default_rng(0)
    seqs = [(rng.standard_normal((5, 4)), rng.integers(0, 3, 5), rng.integers(0, 2, 5))
            for _ in range(6)]
    return seqs, TemporalCRF(n_sub_activities=3, n_affordances=2, n_epochs=3, history_order=2,
                             random_state=0).fit(seqs)


def test_crf_refuses_bad_hyperparameters_labels_and_features(crf):
    seqs, model = crf
    with pytest.raises(ValueError, match="n_epochs"):   # zero epochs gave NaN weights
        TemporalCRF(n_sub_activities=3, n_affordances=2, n_epochs=0).fit(seqs)
    with pytest.raises(ValueError, match="C: expected"):
        TemporalCRF(n_sub_activities=3, n_affordances=2, C=-1.0).fit(seqs)
    with pytest.raises(ValueError, match="phi contains NaN"):
        TemporalCRF(n_sub_activities=3, n_affordances=2).fit(
            [(np.full((5, 4), np.nan), seqs[0][1], seqs[0][2])])
    with pytest.raises(ValueError, match="integer labels"):
        TemporalCRF(n_sub_activities=3, n_affordances=2).fit(
            [(seqs[0][0], seqs[0][1] + 0.5, seqs[0][2])])
    with pytest.raises(ValueError, match="n >= 1"):
        model.forward(np.zeros((0, 4)))
    with pytest.raises(ValueError, match="phi: contains NaN"):
        model.predict(np.full((2, 4), np.nan))
    S = len(model.states_)
    with pytest.raises(ValueError, match=rf"log_belief: expected \({S},\)"):
        model.next_state_prior(np.zeros(S + 1))
    with pytest.raises(ValueError, match=r"phi_last: expected \(4,\)"):
        model.next_state_prior(np.zeros(S), np.zeros(3))
    with pytest.raises(RuntimeError, match="fit"):
        TemporalCRF().predict(np.zeros((2, 4)))


def test_activity_anticipator_refuses_an_infinite_horizon_and_no_futures():
    from test_activity import _video
    rng = np.random.default_rng(0)
    videos = [_video(rng, k) for k in range(4)]
    m = ActivityAnticipator(variant="atcrf", crf_epochs=3, random_state=0).fit(videos)
    with pytest.raises(ValueError, match="horizon_s: expected a finite"):   # rolled out for ever
        m.anticipate(videos[0].segments[:2], np.inf)
    with pytest.raises(ValueError, match="n_beams"):
        ActivityAnticipator(variant="atcrf", n_beams=0).fit(videos)
    with pytest.raises(ValueError, match="latent_weight"):
        ActivityAnticipator(variant="ppca", latent_weight=np.nan).fit(videos)
    with pytest.raises(ValueError, match="futures"):
        frame_label_distribution([], [0.5])
    futures = m.anticipate(videos[0].segments[:2], 1.0, random_state=0)
    with pytest.raises(ValueError, match="times_s"):
        frame_label_distribution(futures, [np.nan])


def test_hand_anticipation_refuses_bad_hyperparameters_horizons_and_nan_scores():
    train = [uniform(seconds=12.0, group=g, seed=g, phase=g) for g in range(2)]
    with pytest.raises(ValueError, match="n_candidates"):
        HandTrajectoryAnticipator(human_model="none", n_candidates=0, horizon_s=1.0).fit(train)
    with pytest.raises(ValueError, match="keyframe_s"):
        HandTrajectoryAnticipator(human_model="none", keyframe_s=0.01, horizon_s=1.0).fit(train)
    nn = NearestNeighbourFuture(horizon_s=1.0).fit(train)
    u = train[0]
    assert nn.predict(u.poses, u.roots, 0.5).shape == (8, 3)
    for bad in (0.0, -1.0, np.nan, 2.0):   # 0 used to mean the fitted horizon, silently
        with pytest.raises(ValueError, match="horizon_s"):
            nn.predict(u.poses, u.roots, horizon_s=bad)
    with pytest.raises(RuntimeError, match="fit"):
        NearestNeighbourFuture().predict(u.poses, u.roots)
    # NaN or +inf counted as -inf would give the best candidate probability 0
    with pytest.raises(ValueError, match=r"NaN or \+inf"):
        softmax([np.nan, 1.0])
    with pytest.raises(ValueError, match=r"NaN or \+inf"):
        softmax([np.inf, 1.0])
    np.testing.assert_allclose(softmax([-np.inf, 0.0]), [0.0, 1.0])


def test_pose_synthesis_refuses_bad_configurations_targets_and_solver_settings(models):
    t, J = arm_swing_sequence(seconds=1.0)
    h = skeleton.pose_vectors(J)[0]
    with pytest.raises(ValueError, match=r"H: expected \(n, 42\) float array metres"):
        pose_synthesis.bone_lengths(np.zeros(41))
    with pytest.raises(ValueError, match="target: contains NaN"):
        pose_synthesis.ik_pose(h[0], np.full(3, np.nan))
    with pytest.raises(ValueError, match="h: expected a"):
        pose_synthesis.ik_pose(h[0][:30], np.zeros(3))
    with pytest.raises(ValueError, match=r"H_start: expected \(n, 6\)"):
        pose_synthesis.synthesize_poses(models["gplvm"], np.zeros((2, 5)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="lengths"):
        pose_synthesis.synthesize_poses(models["gplvm"], np.zeros((2, 6)), np.zeros((2, 3)),
                                        hand=slice(0, 3), lengths=np.ones(3))
    with pytest.raises(ValueError, match="X0"):
        pose_synthesis.batch_lbfgs(lambda X, r: (np.sum(X ** 2, 1), 2 * X), np.zeros(3))
    with pytest.raises(ValueError, match="memory"):
        pose_synthesis.batch_lbfgs(lambda X, r: (np.sum(X ** 2, 1), 2 * X), np.zeros((2, 3)),
                                   memory=0)


def test_trajectory_features_and_skeleton_helpers_refuse_nan_and_mismatches():
    with pytest.raises(ValueError, match="NaN"):
        trajectory.modified_hausdorff(np.full((3, 3), np.nan), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="future_times"):
        trajectory.constant_velocity(np.arange(3.0), np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="times, values"):
        trajectory.resample(np.arange(3.0), np.zeros((4, 2)), np.arange(2.0))
    with pytest.raises(ValueError, match="strictly increasing"):
        trajectory.resample(np.array([0.0, 2.0, 1.0]), np.zeros((3, 2)), np.arange(2.0))
    box = np.tile([0.1, 0.1, 0.3, 0.5], (5, 1))
    with pytest.raises(ValueError, match="NaN"):
        cad_features.segment_features(np.full((5, 4), np.nan), box, 1.0)
    with pytest.raises(ValueError, match="duration_s"):
        cad_features.segment_features(box, box, np.inf)
    with pytest.raises(ValueError, match="NaN"):
        cad_features.human_configuration(np.full((5, 4), np.nan))
    with pytest.raises(ValueError, match="h, root"):
        skeleton.joints_from_pose(np.zeros((2, D_POSE - 1)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="same number of rows"):
        skeleton.joints_from_pose(np.zeros((2, D_POSE)), np.zeros((3, 3)))


def test_motion_library_refuses_mismatched_skeletons_nan_and_bad_anchors():
    t, J = arm_swing_sequence(seconds=6.0)
    with pytest.raises(ValueError, match="one skeleton per time"):
        motion_library.to_uniform(t[:-3], J)
    with pytest.raises(ValueError, match="NaN"):
        motion_library.to_uniform(t, np.full_like(J, np.nan))
    u = motion_library.to_uniform(t, J)
    with pytest.raises(ValueError, match="stride"):
        motion_library.MotionLibrary(stride=0).fit([u])
    with pytest.raises(ValueError, match="more than n_hist"):
        motion_library.history_descriptor(u.poses[:3], 7)
    with pytest.raises(ValueError, match="anchors"):   # index 2 - 7 wrapped round silently
        motion_library.history_descriptors(u.poses, [2], 7)
    lib = motion_library.MotionLibrary(horizon_s=1.0).fit([u])
    with pytest.raises(ValueError, match="descriptor"):
        lib.distances(np.zeros(5))
