"""Bad input to the placing algorithms is refused where it enters, naming the argument."""

import numpy as np
import pytest

from placing_node import baselines, candidates, cloud_models, features, metrics, ranking, svm
from placing_node.clouds import PlacingInputError, check_poses


def _area():
    g = np.stack(np.meshgrid(np.linspace(0, 0.3, 16), np.linspace(0, 0.3, 16)), -1).reshape(-1, 2)
    return np.column_stack([g, 0.001 * np.random.default_rng(0).standard_normal(len(g))])


def _object():
    return np.random.default_rng(1).uniform(-0.03, 0.03, (120, 3))


def _poses(n=2):
    return np.repeat(np.eye(3)[None], n, axis=0), np.tile([0.15, 0.15, 0.035], (n, 1))


def test_check_poses_refuses_shapes_nan_and_non_rotations():
    rot, trans = _poses()
    out_r, out_t = check_poses(rot, trans)
    assert out_r.dtype == np.float64 and out_t.shape == (2, 3)
    with pytest.raises(PlacingInputError, match=r'rotations: expected \(n, 3, 3\)'):
        check_poses(rot[:, :2], trans)
    with pytest.raises(PlacingInputError, match=r'translations: expected \(2, 3\) float metres'):
        check_poses(rot, trans[:1])
    with pytest.raises(PlacingInputError, match='NaN'):
        check_poses(rot, np.full((2, 3), np.nan))
    with pytest.raises(PlacingInputError, match='proper rotation'):
        check_poses(2.0 * rot, trans)
    with pytest.raises(PlacingInputError, match='proper rotation'):
        check_poses(rot * np.array([1.0, 1.0, -1.0]), trans)  # a reflection
    with pytest.raises(PlacingInputError, match='1 or more placements'):
        check_poses(rot[:0], trans[:0], min_poses=1)


def test_check_poses_names_the_first_bad_placement_and_how_far_off_it_is():
    rot, trans = _poses(3)
    rot[1] *= 1.001
    rot[2] = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(PlacingInputError, match=r'within 1e-05\), got 2 of 3 scaled, sheared or '
                                                r'reflected \(first: placement 1, \|R\^T R - I\| '
                                                r'0.002, det R 1.003'):
        check_poses(rot, trans)


def _float32_matrices(quaternions):
    """The textbook quaternion-to-matrix formula in float32 arithmetic, as a float32 client."""
    x, y, z, w = np.asarray(quaternions, np.float32).T
    one, two = np.float32(1), np.float32(2)
    return np.stack([one - two * (y * y + z * z), two * (x * y - z * w), two * (x * z + y * w),
                     two * (x * y + z * w), one - two * (x * x + z * z), two * (y * z - x * w),
                     two * (x * z - y * w), two * (y * z + x * w), one - two * (x * x + y * y)],
                    axis=-1).reshape(-1, 3, 3)


def test_check_poses_accepts_rotations_that_went_through_float32():
    # at the former tolerance of 1e-6, 23 of these 50,000 were refused (up to 1.3e-6 off), and
    # 60 of their products with a float32 area rotation
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(1)
    axis = rng.normal(size=(50000, 3)).astype(np.float32)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    half = rng.uniform(0, 2 * np.pi, 50000).astype(np.float32) / np.float32(2)
    rot = _float32_matrices(np.column_stack([axis * np.sin(half)[:, None], np.cos(half)]))
    area = _float32_matrices(Rotation.random(50000, random_state=rng).as_quat())
    for r in (rot, np.einsum('nij,njk->nik', area, rot)):
        out, _ = check_poses(r, np.zeros((len(r), 3), np.float32), min_poses=1)
        assert out.dtype == np.float64 and out.shape == r.shape
    with pytest.raises(PlacingInputError, match='proper rotation'):
        check_poses(1.0001 * rot[:5], np.zeros((5, 3)))


def test_features_refuse_no_placement_and_settings_that_divide_by_zero():
    rot, trans = _poses()
    with pytest.raises(PlacingInputError, match='1 or more placements'):
        features.placement_features(_object(), _area(), rot[:0], trans[:0])
    with pytest.raises(ValueError, match='n_rho > 2'):
        features.placement_features(_object(), _area(), rot, trans, features.FeatureSettings(n_rho=2))


def test_svms_refuse_empty_one_class_bad_hyperparameters_and_bad_rows():
    rng = np.random.default_rng(0)
    X = rng.standard_normal((40, 4))
    y = np.where(X[:, 0] > 0, 1, -1)
    with pytest.raises(ValueError, match=r'X: expected \(n, p\)'):
        svm.LinearSVM().fit(np.zeros((0, 4)), np.zeros(0))
    with pytest.raises(ValueError, match='both classes'):
        svm.LinearSVM().fit(X, np.ones(40))
    with pytest.raises(ValueError, match='C, mu'):
        svm.LinearSVM(C=np.nan).fit(X, y)
    with pytest.raises(ValueError, match='tol'):
        svm.IndependentSVMs(tol=-1.0).fit(X, y, np.repeat([0, 1], 20))
    with pytest.raises(ValueError, match='lambda_s, lambda_b'):
        svm.SharedSparsitySVM(lambda_s=np.nan).fit(X, y, np.repeat([0, 1], 20))
    with pytest.raises(RuntimeError, match='fit'):
        svm.LinearSVM().decision_function(X)
    model = svm.LinearSVM(max_iter=300).fit(X, y)
    with pytest.raises(ValueError, match=r'X: expected \(n, 4\)'):
        model.decision_function(X[:, :3])
    with pytest.raises(ValueError, match='NaN'):
        model.decision_function(np.full((2, 4), np.nan))
    with pytest.raises(ValueError, match=r'scores: expected \(n, r\)'):
        svm.vote(np.zeros(3))
    with pytest.raises(ValueError, match='mu'):
        svm.smoothed_hinge(np.zeros(3), 0.0)
    with pytest.raises(ValueError, match='radius'):
        svm.project_l1_columns(np.ones((2, 2)), -1.0)


def test_placement_model_refuses_nan_weights_nan_rows_and_foreign_files(tmp_path):
    with pytest.raises(ValueError, match='NaN'):
        ranking.PlacementModel(np.full((1, 3), np.nan), [0.0], ['a|b'])
    with pytest.raises(ValueError, match=r'coef: expected \(r, p\)'):
        ranking.PlacementModel(np.zeros((1, 2, 3)), [0.0], ['a|b'])
    model = ranking.PlacementModel(np.ones((1, 3)), [0.0], ['a|b'])
    with pytest.raises(ValueError, match='NaN'):
        model.score(np.full((2, 3), np.nan))
    np.savez(tmp_path / 'other.npz', coef=np.zeros((1, 3)))
    with pytest.raises(ValueError, match='not a placing model.*intercept'):
        ranking.PlacementModel.load(tmp_path / 'other.npz')


def test_rank_placements_refuses_a_fractional_top_k_and_a_seed_for_rng():
    model = ranking.PlacementModel(np.zeros((1, 145)), [0.0], ['a|b'])
    settings = ranking.RankSettings(n_candidates=5)
    with pytest.raises(PlacingInputError, match='top_k'):
        ranking.rank_placements(_object(), _area(), model, 2.5, np.random.default_rng(0), settings)
    with pytest.raises(TypeError, match='numpy.random.Generator'):
        ranking.rank_placements(_object(), _area(), model, 2, 0, settings)


def test_candidates_refuse_bad_counts_settings_and_poses():
    rng = np.random.default_rng(0)
    with pytest.raises(TypeError, match='n: expected an int'):
        candidates.sample_candidates(_object(), _area(), 2.5, rng)
    with pytest.raises(ValueError, match='column > 0 m'):
        candidates.sample_candidates(_object(), _area(), 3, rng, candidates.CandidateSettings(column=0.0))
    with pytest.raises(ValueError, match='n: expected >= 0'):
        candidates.sample_rotations(-1, rng)
    with pytest.raises(PlacingInputError, match='area_points'):
        candidates.area_yaw(np.zeros((3, 2)))
    rot, trans = _poses(3)
    index = candidates.ColumnIndex(_area(), 0.005)
    with pytest.raises(PlacingInputError, match='translations'):
        candidates.drop_to_contact(_object(), index, rot, trans[:2], 0.004)


def test_metrics_refuse_empty_sets_minus_one_labels_and_k_zero():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match='n >= 1'):
        metrics.r0([], [], rng)
    # -1/1 labels cast to bool would make every placement valid
    with pytest.raises(ValueError, match='labels: expected bool or 0/1'):
        metrics.auc([0.1, 0.2, 0.3], [-1, 1, -1])
    assert metrics.auc([0.1, 0.2, 0.3], [0, 1, 1]) == 1.0
    with pytest.raises(ValueError, match='k: expected an int >= 1'):
        metrics.precision_at([0.1, 0.2], [True, False], rng, k=0)
    with pytest.raises(ValueError, match='NaN'):
        metrics.ranking([np.nan, 1.0], rng)


def test_baselines_refuse_bad_counts_poses_and_up_vectors():
    rot, trans = _poses(3)
    with pytest.raises(ValueError, match='n: expected an int >= 0'):
        baselines.chance_scores(-1, np.random.default_rng(0))
    with pytest.raises(PlacingInputError, match='translations'):
        baselines.lowest_point_scores(_object(), rot, trans[:2])
    with pytest.raises(ValueError, match='unit vector'):
        baselines.flat_upright_scores(_object(), _area(), rot, trans, up=(0.0, 0.0, 0.0))


def test_cloud_model_helpers_refuse_bad_points_and_mismatched_placements():
    with pytest.raises(PlacingInputError, match=r'points: expected \(1 or more, 3\)'):
        cloud_models.hull_vertices(np.zeros((5, 2)))
    with pytest.raises(PlacingInputError, match='NaN'):
        cloud_models.hull_vertices(np.full((5, 3), np.nan))
    with pytest.raises(PlacingInputError, match=r'vertices: expected \(4 or more, 3\)'):
        cloud_models.convex_mass_properties(np.zeros((3, 3)))
    with pytest.raises(PlacingInputError, match='span no volume'):
        cloud_models.convex_mass_properties(np.zeros((5, 3)))
    with pytest.raises(PlacingInputError, match='points'):
        cloud_models.octree_parts(np.zeros((0, 3)), 0.03, 0.01, 0.005, 0.003, 6, 0.004)
    rot, trans = _poses(3)
    with pytest.raises(ValueError, match='same number of placements'):
        cloud_models.first_stable(None, rot, trans[:2], 1, 3)


def test_the_stability_checker_refuses_nan_and_non_rotations():
    rot, trans = _poses(1)
    with cloud_models.CloudStabilityChecker(_object(), _area()) as checker:
        with pytest.raises(PlacingInputError, match='NaN'):
            checker.check(rot, np.full((1, 3), np.nan))
        with pytest.raises(PlacingInputError, match='proper rotation'):
            checker.colliding(2.0 * rot, trans)
        stable, colliding = checker.check(rot, trans)  # and it still serves a good request
        assert stable.shape == colliding.shape == (1,)


def test_the_feature_groups_table_is_read_only():
    with pytest.raises(TypeError):
        features.GROUPS['contact'] = slice(0, 1)
    assert dict(features.GROUPS, all=slice(None))['caging'] == features.CAGING
