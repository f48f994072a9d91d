import numpy as np
import pytest

from perception_node.eigen3 import eigenvector_of, principal_axes, symmetric_eigenvalues


def _random_spd(n, seed=0):
    a = np.random.default_rng(seed).normal(size=(n, 3, 3))
    return a @ a.transpose(0, 2, 1)


def test_eigenvalues_match_numpy():
    cov = _random_spd(500)
    ours = symmetric_eigenvalues(cov)
    ref = np.linalg.eigvalsh(cov)[:, ::-1]
    np.testing.assert_allclose(ours, ref, atol=1e-10)


def test_eigenvector_of_smallest_matches_numpy_up_to_sign():
    cov = _random_spd(500, seed=1)
    lam = symmetric_eigenvalues(cov)
    vec = eigenvector_of(cov, lam[:, 2])
    _, ref = np.linalg.eigh(cov)
    np.testing.assert_allclose(np.abs(np.einsum('ij,ij->i', vec, ref[:, :, 0])), 1.0, atol=1e-8)


def test_principal_axes_are_right_handed_eigenvectors():
    cov = _random_spd(200, seed=2)
    lam, axes = principal_axes(cov)
    np.testing.assert_allclose(np.linalg.det(axes), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum('nij,njk->nik', cov, axes), axes * lam[:, None, :],
                               atol=1e-8)


def test_plane_covariance_gives_its_normal():
    # Points spread in x and y only: the normal is z, eigenvalues (4, 1, 0).
    cov = np.diag([1.0, 4.0, 0.0])[None]
    lam = symmetric_eigenvalues(cov)
    np.testing.assert_allclose(lam, [[4.0, 1.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(np.abs(eigenvector_of(cov, lam[:, 2])), [[0.0, 0.0, 1.0]], atol=1e-12)


def test_repeated_eigenvalues_still_give_unit_orthogonal_vectors():
    cov = np.stack([np.eye(3), np.zeros((3, 3)), np.diag([2.0, 0.0, 0.0])])
    lam = symmetric_eigenvalues(cov)
    vec = eigenvector_of(cov, lam[:, 2])
    np.testing.assert_allclose(np.linalg.norm(vec, axis=1), 1.0)
    # For diag(2, 0, 0) the smallest eigenspace is the y-z plane.
    assert abs(vec[2, 0]) < 1e-12


def test_bad_shapes_raise():
    with pytest.raises(ValueError, match='cov'):
        symmetric_eigenvalues(np.zeros((4, 3)))
    with pytest.raises(ValueError, match='eigenvalue'):
        eigenvector_of(np.zeros((4, 3, 3)), np.zeros(3))
