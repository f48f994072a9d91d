"""Probabilistic PCA (Tipping and Bishop 1999), the linear baseline of PPCA-LCRF (Sec. 6.3).

``h = W x + mu + eps``, ``x ~ N(0, I)``, ``eps ~ N(0, sigma^2 I)``. The maximum-likelihood
solution is closed form: ``W = U_q (Lambda_q - sigma^2 I)^{1/2}``, ``sigma^2`` the mean of the
discarded eigenvalues. It exposes the same interface as ``GPLVM`` (``predict``,
``log_likelihood`` in the form of Eq. 6.4, ``transform``/``transform_and_jacobian`` and
``variance_and_grad``), so the LCRF code swaps one for the other. Its predictive variance is the
same everywhere, which is why it "learns a flat mapping" (Fig. 6.4).
"""
from __future__ import annotations

import numpy as np

from .checks import check_fitted, check_matrix, check_vector
from .gplvm import eq64_log_likelihood

__all__ = ["PPCA"]


class PPCA:
    """Probabilistic PCA.

    Parameters
    ----------
    n_components : int
        Latent dimension q (1 <= q < D).

    Attributes
    ----------
    mean_ : (D,) float, data units, the mean ``mu``
    components_ : (D, q) float, the loadings ``W``
    noise_variance_ : float, data units squared, ``sigma^2``
    projection_ : (q, D) float, the posterior mean map ``M^-1 W^T``, ``M = W^T W + sigma^2 I``
    latent_ : (N, q) float, the training configurations' posterior means
    n_features_in_ : int, D
    """

    def __init__(self, n_components=2):
        self.n_components = n_components

    def fit(self, H, y=None):
        """Closed-form maximum-likelihood fit (Tipping and Bishop 1999).

        Parameters
        ----------
        H : (N, D) float, N >= 2, configurations in data units (e.g. metres)
        y : ignored

        Returns
        -------
        self
        """
        H = check_matrix(H, "H", min_rows=2)
        q = self.n_components
        if not isinstance(q, (int, np.integer)) or not 1 <= q < H.shape[1]:
            raise ValueError(f"n_components: expected int in [1, {H.shape[1] - 1}], got {q!r}")
        self.mean_ = H.mean(axis=0)
        C = np.cov(H - self.mean_, rowvar=False, bias=True)
        lam, U = np.linalg.eigh(C)
        lam, U = lam[::-1], U[:, ::-1]
        self.noise_variance_ = max(float(np.mean(lam[q:])), 1e-12)
        self.components_ = U[:, :q] * np.sqrt(np.maximum(lam[:q] - self.noise_variance_, 0.0))
        M = self.components_.T @ self.components_ + self.noise_variance_ * np.eye(q)
        self.projection_ = np.linalg.solve(M, self.components_.T)
        self.n_features_in_ = H.shape[1]
        self.latent_ = self.transform(H)
        return self

    def transform(self, H):
        """Posterior mean ``E[x | h] = M^-1 W^T (h - mu)``.

        Parameters
        ----------
        H : (n, D) float, data units

        Returns
        -------
        (n, q) float
        """
        check_fitted(self, "projection_")
        H = check_matrix(H, "H", self.n_features_in_)
        return (H - self.mean_) @ self.projection_.T

    def transform_and_jacobian(self, h):
        """``g(h)`` of shape (q,) and its (constant) Jacobian of shape (q, D) for ``h`` (D,)."""
        check_fitted(self, "projection_")
        h = check_vector(h, "h", self.n_features_in_)
        return self.transform(h[None])[0], self.projection_

    def transform_and_vjp_batch(self, H):
        """``g(h)`` (B, q) for the rows of ``H`` (B, D) and ``vjp(GX) = GX @ dg/dh`` (B, D)."""
        return self.transform(H), lambda GX: GX @ self.projection_

    def variance_and_grad_batch(self, X):
        """``sigma^2`` (B,) and zero gradients (B, q) for the rows of ``X`` (B, q)."""
        check_fitted(self, "projection_")
        X = check_matrix(X, "X", self.n_components, finite=False)
        n = len(X)
        return np.full(n, self.noise_variance_), np.zeros((n, self.n_components))

    def predict(self, X):
        """Mean ``W x + mu`` and the constant variance ``sigma^2``.

        Parameters
        ----------
        X : (n, q) float, latent points

        Returns
        -------
        mean : (n, D) float, data units
        var : (n,) float, data units squared
        """
        check_fitted(self, "projection_")
        X = check_matrix(X, "X", self.n_components)
        return self.mean_ + X @ self.components_.T, np.full(len(X), self.noise_variance_)

    def variance_and_grad(self, x):
        """``sigma^2`` and a zero gradient (q,): the linear model's variance is the same."""
        check_fitted(self, "projection_")
        check_vector(x, "x", self.n_components, finite=False)
        return self.noise_variance_, np.zeros(self.n_components)

    def log_likelihood(self, X, H):
        """L(x, h) of Eq. 6.4 with the PPCA mean and variance for each row pair, (n,).

        ``X`` (n, q) latent points, ``H`` (n, D) configurations (:func:`gplvm.eq64_log_likelihood`).
        """
        return eq64_log_likelihood(self, X, H)

    def latent_log_density(self, X):
        """``-D/2 ln sigma^2 - 1/2 ||x||^2`` (n,) of ``X`` (n, q), as pictured in Fig. 6.4."""
        check_fitted(self, "projection_")
        X = check_matrix(X, "X", self.n_components)
        return -0.5 * self.n_features_in_ * np.log(self.noise_variance_) - 0.5 * np.sum(X * X, 1)
