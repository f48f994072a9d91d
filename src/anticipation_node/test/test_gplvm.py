import numpy as np
import pytest
from scipy.optimize import approx_fprime
from scipy.stats import spearmanr

from anticipation_node.gplvm import GPLVM, farthest_point_indices
from anticipation_node.ppca import PPCA


def _manifold(n=120, D=45, seed=0, noise=0.01):
    """A 1-D curve (a helix-like closed-open arc) embedded non-linearly in D dimensions."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 1.0, n))
    freqs = rng.uniform(0.5, 2.0, D)
    phases = rng.uniform(0, 2 * np.pi, D)
    H = np.sin(np.pi * freqs[None] * t[:, None] + phases[None])
    return t, H + noise * rng.standard_normal(H.shape)


def _setup(bc):
    _, H = _manifold(n=25, D=6, seed=1)
    m = GPLVM(n_components=2, n_active=25, back_constraint=bc, max_iter=1, random_state=0)
    m.fit(H)
    rng = np.random.default_rng(2)
    theta = np.concatenate([[0.1, 2.0, -0.3], 0.3 * rng.standard_normal(25 * 2)])
    return m, theta


@pytest.mark.parametrize("bc", ["kbr", None])
def test_objective_gradient_matches_finite_differences(bc):
    m, theta = _setup(bc)
    f, g = m.objective(theta)
    num = approx_fprime(theta, lambda t: m.objective(t)[0], 1e-6)
    assert np.isfinite(f)
    np.testing.assert_allclose(g, num, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(num).max()))


def test_variance_and_back_constraint_jacobians():
    _, H = _manifold(n=40, D=8, seed=3)
    m = GPLVM(n_components=2, n_active=40, max_iter=50, random_state=0).fit(H)
    x = np.array([0.3, -0.2])
    v, gv = m.variance_and_grad(x)
    num = approx_fprime(x, lambda z: m.variance_and_grad(z)[0], 1e-7)
    np.testing.assert_allclose(gv, num, rtol=1e-4, atol=1e-8)
    h = H[5] + 0.05
    xg, J = m.transform_and_jacobian(h)
    np.testing.assert_allclose(xg, m.transform(h[None])[0])
    numJ = np.stack([approx_fprime(h, lambda z: m.transform_and_jacobian(z)[0][i], 1e-7)
                     for i in range(2)])
    np.testing.assert_allclose(J, numJ, rtol=1e-4, atol=1e-7)


def test_recovers_1d_manifold_in_45d():
    t, H = _manifold(n=150, D=45, seed=0)
    m = GPLVM(n_components=1, n_active=150, max_iter=300, random_state=0).fit(H)
    x = m.transform(H)[:, 0]
    rho = abs(spearmanr(x, t).statistic)
    assert rho > 0.95
    # the GP maps the latent points back onto the data
    mean, var = m.predict(m.latent_)
    resid = np.sqrt(np.mean((mean - H[m.active_]) ** 2))
    assert resid < 0.1


def test_gplvm_beats_ppca_on_nonlinear_manifold():
    t, H = _manifold(n=150, D=45, seed=4)
    g = GPLVM(n_components=1, n_active=150, max_iter=300, random_state=0).fit(H)
    p = PPCA(n_components=1).fit(H)
    rho_g = abs(spearmanr(g.transform(H)[:, 0], t).statistic)
    rho_p = abs(spearmanr(p.transform(H)[:, 0], t).statistic)
    assert rho_g > rho_p


def test_likelihood_prefers_data_and_is_seeded():
    _, H = _manifold(n=80, D=10, seed=5)
    a = GPLVM(n_components=2, n_active=30, max_iter=80, random_state=7).fit(H)
    b = GPLVM(n_components=2, n_active=30, max_iter=80, random_state=7).fit(H)
    np.testing.assert_array_equal(a.latent_, b.latent_)
    x = a.transform(H[:5])
    on = a.log_likelihood(x, H[:5])
    off = a.log_likelihood(x, H[:5] + 1.0)
    assert np.all(on > off)
    # the latent density is higher on the data than far away
    assert a.latent_log_density(a.latent_).mean() > a.latent_log_density(a.latent_ + 10).mean()


def test_subsampling_active_set():
    rng = np.random.default_rng(0)
    data = rng.standard_normal((500, 3))
    idx = farthest_point_indices(data, 40, rng)
    assert len(idx) == 40 and len(np.unique(idx)) == 40
    _, H = _manifold(n=400, D=12, seed=6)
    m = GPLVM(n_components=2, n_active=50, max_iter=30, random_state=0).fit(H)
    assert m.latent_.shape == (50, 2)
    assert m.transform(H).shape == (400, 2)


def test_input_checks():
    with pytest.raises(ValueError, match="H: expected"):
        GPLVM().fit(np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        GPLVM().fit(np.full((5, 3), np.nan))
    with pytest.raises(ValueError, match="n_components"):
        GPLVM(n_components=0).fit(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="back_constraint"):
        GPLVM(back_constraint="mlp").fit(np.zeros((5, 3)))
    _, H = _manifold(n=20, D=5)
    m = GPLVM(n_components=2, n_active=20, max_iter=5).fit(H)
    with pytest.raises(ValueError, match=r"X: expected \(n, 2\)"):
        m.predict(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="same number of rows"):
        m.log_likelihood(np.zeros((2, 2)), np.zeros((3, 5)))
    with pytest.raises(RuntimeError, match="fit"):
        GPLVM().predict(np.zeros((1, 2)))


def test_ppca_closed_form():
    rng = np.random.default_rng(0)
    W = rng.standard_normal((6, 2))
    X = rng.standard_normal((2000, 2))
    H = X @ W.T + 0.05 * rng.standard_normal((2000, 6)) + 3.0
    p = PPCA(n_components=2).fit(H)
    assert abs(p.noise_variance_ - 0.0025) < 0.001
    np.testing.assert_allclose(p.components_ @ p.components_.T, W @ W.T, atol=0.15)
    mean, var = p.predict(p.transform(H[:10]))
    assert np.sqrt(np.mean((mean - H[:10]) ** 2)) < 0.1
    with pytest.raises(ValueError, match="n_components"):
        PPCA(n_components=6).fit(H)
