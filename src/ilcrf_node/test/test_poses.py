import numpy as np
import pytest

from ilcrf_node.poses import (KIND_SITTING, KIND_STANDING, PoseLibrary, bone_points,
                              derive_pose_types, place_poses)
from ilcrf_node.skeleton import BONES, JOINT


def test_default_library_has_six_types_with_a_sitting_pose():
    lib = PoseLibrary.default()
    assert lib.n_types == 6
    assert KIND_SITTING in lib.kind and KIND_STANDING in lib.kind
    sit = lib.kind == KIND_SITTING
    assert np.all((lib.seat_height[sit] > 0.3) & (lib.seat_height[sit] < 0.6))
    assert np.all(np.isnan(lib.seat_height[~sit]))


def test_kmeans_finds_planted_clusters_and_is_deterministic():
    lib = PoseLibrary.default()
    rng = np.random.default_rng(3)
    poses = np.concatenate([lib.joints[t] + rng.normal(0, 0.01, (40, 15, 3)) for t in range(6)])
    a = derive_pose_types(poses, n_types=6, random_state=1)
    b = derive_pose_types(poses, n_types=6, random_state=1)
    assert np.array_equal(a.joints, b.joints)
    assert sorted(a.counts.tolist()) == [40] * 6
    dist = np.linalg.norm(a.joints[:, None] - lib.joints[None], axis=-1).mean(-1)
    assert np.all(dist.min(axis=1) < 0.02)


def test_derive_rejects_bad_input():
    with pytest.raises(ValueError, match='poses'):
        derive_pose_types(np.zeros((10, 20, 3)))
    with pytest.raises(ValueError, match='n_types'):
        derive_pose_types(np.zeros((3, 15, 3)), n_types=5)


def test_place_poses_rotates_about_the_pelvis():
    lib = PoseLibrary.default()
    out = place_poses(lib, np.array([0, 0]), np.array([[1.0, 2.0], [1.0, 2.0]]),
                      np.array([0.0, np.pi / 2]))
    head0 = out[0, JOINT['head']] - [1.0, 2.0, 0.0]
    head1 = out[1, JOINT['head']] - [1.0, 2.0, 0.0]
    assert head1[0] == pytest.approx(-head0[1], abs=1e-9)
    assert head1[1] == pytest.approx(head0[0], abs=1e-9)
    assert head1[2] == pytest.approx(head0[2])
    with pytest.raises(ValueError, match='xy, yaw'):
        place_poses(lib, np.array([0]), np.zeros((1, 3)), np.zeros(1))


def test_bone_points_count_and_roundtrip(tmp_path):
    lib = PoseLibrary.default()
    pts = bone_points(lib.joints[:2], per_bone=3)
    assert pts.shape == (2, 15 + 3 * len(BONES), 3)
    lib.save(tmp_path / 'p.npz')
    again = PoseLibrary.load(tmp_path / 'p.npz')
    assert np.array_equal(again.joints, lib.joints) and np.array_equal(again.kind, lib.kind)
