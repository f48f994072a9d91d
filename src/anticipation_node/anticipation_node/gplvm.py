"""Gaussian-process latent variable model with back-constraints (thesis Sec. 6.2.1-6.2.3).

The model (Eq. 6.1): each centred output dimension ``H_k`` of the N training configurations is a
sample of ``N(0, K)`` with the RBF kernel

    K_ij = alpha * exp(-gamma / 2 * ||x_i - x_j||^2) + delta_ij / beta.

Learning minimises the negative log-posterior of Sec. 6.2.3,

    D/2 ln|K| + 1/2 sum_k H_k^T K^-1 H_k + 1/2 sum_i ||x_i||^2 + ln alpha + ln beta + ln gamma,

(priors ``P(x) = N(0, I)``, ``P(alpha, beta, gamma) ~ 1/(alpha beta gamma)``) with L-BFGS on the
analytic gradient, over ``ln alpha, ln beta, ln gamma`` and the latent points.

Back-constraints (Lawrence and Quinonero-Candela 2006, the thesis's ref. [83]) make the latent
points a smooth function of the data, ``x = g(h) = sum_j A_j k_bc(h, h_j)`` (kernel-based
regression with an RBF of width ``bc_width``), so the inverse mapping ``g`` used by Eq. 6.9 is
available in closed form, with its Jacobian. The parameters ``A`` are learned instead of ``X``.

Scale: the GP is learned on an *active set* of at most ``n_active`` configurations drawn by
k-means++ seeding in the (standardised) data space (default; farthest-point sampling and uniform
sampling are options). D^2 sampling covers the spread of the data while still drawing most points
where the data are dense, so the subset keeps the shape of the distribution; pure farthest-point
sampling picks the extremes first and starves the common poses. The cost per L-BFGS iteration is
``O(n_active^3)``, independent of N; every one of the N frames is still embedded, through ``g``.
This subsampling is in the spirit of the informative-vector-machine active sets of the sparse
GPLVM (Lawrence 2005).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import minimize

from .checks import check_fitted, check_matrix, check_vector

__all__ = ["GPLVM", "eq64_log_likelihood", "farthest_point_indices", "kmeanspp_indices", "rbf"]

_JITTER = 1e-8


def rbf(a: np.ndarray, b: np.ndarray, gamma: float) -> tuple:
    """The RBF kernel of Eq. 6.1 without its scale and noise terms.

    Parameters
    ----------
    a : (n, d) float;  b : (m, d) float, same units
    gamma : float, inverse squared width, 1 / units^2

    Returns
    -------
    E : (n, m) float, ``exp(-gamma/2 ||a_i - b_j||^2)``
    d2 : (n, m) float, the squared distances ``||a_i - b_j||^2``
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError(f"a, b: expected (n, d) and (m, d) float arrays, got shapes {a.shape}, "
                         f"{b.shape}")
    d2 = (np.sum(a * a, axis=1)[:, None] + np.sum(b * b, axis=1)[None, :] - 2.0 * a @ b.T)
    np.maximum(d2, 0.0, out=d2)
    return np.exp(-0.5 * gamma * d2), d2


def _check_sample(data, n):
    data = check_matrix(data, "data", min_rows=1)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected an int >= 1 rows, got {n!r}")
    return data


def farthest_point_indices(data: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Greedy farthest-point sample of ``n`` rows of ``data`` (first row drawn from ``rng``).

    Parameters
    ----------
    data : (N, D) float, N >= 1
    n : int >= 1
    rng : numpy.random.Generator

    Returns
    -------
    (min(n, N),) int64, sorted
    """
    data = _check_sample(data, n)
    N = data.shape[0]
    if n >= N:
        return np.arange(N)
    chosen = np.empty(n, dtype=np.int64)
    chosen[0] = rng.integers(N)
    dist = np.sum((data - data[chosen[0]]) ** 2, axis=1)
    for i in range(1, n):
        chosen[i] = int(np.argmax(dist))
        dist = np.minimum(dist, np.sum((data - data[chosen[i]]) ** 2, axis=1))
    return np.sort(chosen)


def kmeanspp_indices(data: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Rows drawn by k-means++ seeding (Arthur and Vassilvitskii 2007).

    Each row after the first is drawn with probability proportional to its squared distance
    to the rows already drawn, so no row is drawn twice while any distance is positive.
    Arguments as for :func:`farthest_point_indices`; returns sorted distinct indices (m,),
    m <= min(n, N) (fewer only when the data have fewer than n distinct rows).
    """
    data = _check_sample(data, n)
    N = data.shape[0]
    if n >= N:
        return np.arange(N)
    chosen = [int(rng.integers(N))]
    dist = np.sum((data - data[chosen[0]]) ** 2, axis=1)
    for _ in range(1, n):
        p = dist / dist.sum() if dist.sum() > 0 else None
        i = int(rng.choice(N, p=p))
        chosen.append(i)
        dist = np.minimum(dist, np.sum((data - data[i]) ** 2, axis=1))
    return np.sort(np.unique(chosen))


def eq64_log_likelihood(model, X, H) -> np.ndarray:
    """L(x, h) of Eq. 6.4 for each row pair, under a fitted GPLVM or PPCA.

    ``L = -||h - f(x)||^2 / (2 sigma^2(x)) - D/2 ln sigma^2(x) - 1/2 ||x||^2`` with the model's
    predictive mean ``f`` and variance ``sigma^2`` (``model.predict``).

    Parameters
    ----------
    model : fitted GPLVM or PPCA
    X : (n, q) float, latent points
    H : (n, D) float, configurations, data units

    Returns
    -------
    (n,) float
    """
    mean, var = model.predict(X)
    X = np.asarray(X, dtype=np.float64)
    H = check_matrix(H, "H", model.n_features_in_)
    if len(X) != len(H):
        raise ValueError(f"X, H: expected the same number of rows, got {len(X)} and {len(H)}")
    D = H.shape[1]
    return (-np.sum((H - mean) ** 2, axis=1) / (2 * var) - 0.5 * D * np.log(var)
            - 0.5 * np.sum(X * X, axis=1))


class GPLVM:
    """GPLVM with RBF kernel (Eq. 6.1), priors of Sec. 6.2.3 and kernel back-constraints.

    Parameters
    ----------
    n_components : int
        Latent dimension q (the thesis uses 1..5, Fig. 6.5).
    n_active : int
        Size of the active set the GP is learned on.
    active_selection : {"kmeans++", "fps", "random"}
        How the active set is drawn: k-means++ seeding (D^2 sampling: covers the data like
        farthest-point sampling but in proportion to where the data are, so dense regions of
        common poses are not starved), farthest-point sampling, or uniform random.
    back_constraint : {"kbr", None}
        ``"kbr"``: latent points are kernel regressions of the data (closed-form ``g(h)``).
        ``None``: latent points are free parameters; ``transform`` then optimises ``x`` by
        maximising Eq. 6.4 from the nearest training point.
    bc_width : float or None
        Length scale of the back-constraint kernel in data units; ``None`` sets it to the
        median distance between active points.
    max_iter : int
        L-BFGS iterations.
    random_state : int or None
        Seed for the active-set selection.

    Attributes
    ----------
    mean_ : (D,) float, data units, the mean ``mu`` of the training data
    active_ : (m,) int, rows of the training data in the active set
    Y_ : (m, D) float, the centred active configurations (``H_k`` of Eq. 6.1, by column)
    H_active_ : (m, D) float, the active configurations
    latent_ : (m, q) float, their latent points
    alpha_, beta_, gamma_ : float, kernel scale, inverse noise variance and inverse width
    bc_width_, bc_params_, Kbc_ : back-constraint width (data units), weights ``A`` (m, q) and
        kernel matrix (m, m); None without back-constraints
    chol_ : Cholesky factor of ``K`` (``scipy.linalg.cho_factor`` pair)
    KiY_ : (m, D) float, ``K^-1 Y``
    Kinv_ : (m, m) float, ``K^-1``
    nll_ : float, the negative log-posterior at the optimum;  n_iter_ : int, L-BFGS iterations
    n_features_in_ : int, D
    """

    def __init__(self, n_components=2, n_active=300, active_selection="kmeans++",
                 back_constraint="kbr", bc_width=None, max_iter=300, random_state=None):
        self.n_components = n_components
        self.n_active = n_active
        self.active_selection = active_selection
        self.back_constraint = back_constraint
        self.bc_width = bc_width
        self.max_iter = max_iter
        self.random_state = random_state

    # ------------------------------------------------------------------ learning
    def _check_params(self):
        if not isinstance(self.n_components, (int, np.integer)) or self.n_components < 1:
            raise ValueError(f"n_components: expected int >= 1, got {self.n_components!r}")
        if not isinstance(self.n_active, (int, np.integer)) or self.n_active < 2:
            raise ValueError(f"n_active: expected int >= 2, got {self.n_active!r}")
        if self.active_selection not in ("kmeans++", "fps", "random"):
            raise ValueError(f"active_selection: expected 'kmeans++', 'fps' or 'random', got "
                             f"{self.active_selection!r}")
        if self.back_constraint not in ("kbr", None):
            raise ValueError(f"back_constraint: expected 'kbr' or None, got "
                             f"{self.back_constraint!r}")
        if not isinstance(self.max_iter, (int, np.integer)) or self.max_iter < 0:
            raise ValueError(f"max_iter: expected int >= 0 L-BFGS iterations, got "
                             f"{self.max_iter!r}")
        if self.bc_width is not None and not (np.isfinite(self.bc_width) and self.bc_width > 0):
            raise ValueError(f"bc_width: expected None or a finite length > 0 in data units, got "
                             f"{self.bc_width!r}")

    def _unpack(self, theta: np.ndarray):
        m, q = self.Y_.shape[0], self.n_components
        la, lb, lg = theta[:3]
        P = theta[3:].reshape(m, q)
        X = self.Kbc_ @ P if self.back_constraint == "kbr" else P
        return la, lb, lg, P, X

    def objective(self, theta: np.ndarray) -> tuple:
        """Negative log-posterior of Sec. 6.2.3 and its gradient w.r.t. ``theta``.

        Parameters
        ----------
        theta : (3 + m q,) float, ``[ln alpha, ln beta, ln gamma, vec(A or X)]`` on the active set

        Returns
        -------
        f : float (inf where ``K`` is not positive definite)
        grad : (3 + m q,) float
        """
        la, lb, lg, P, X = self._unpack(theta)
        alpha, beta, gamma = np.exp(la), np.exp(lb), np.exp(lg)
        Y = self.Y_
        m, D = Y.shape
        E, d2 = rbf(X, X, gamma)
        Kf = alpha * E
        K = Kf + (1.0 / beta + _JITTER) * np.eye(m)
        try:
            c = cho_factor(K, lower=True)
        except np.linalg.LinAlgError:
            return np.inf, np.zeros_like(theta)
        logdet = 2.0 * np.sum(np.log(np.diag(c[0])))
        KiY = cho_solve(c, Y)
        Ki = cho_solve(c, np.eye(m))
        f = (0.5 * D * logdet + 0.5 * np.sum(Y * KiY) + 0.5 * np.sum(X * X) + la + lb + lg)
        G = 0.5 * (D * Ki - KiY @ KiY.T)          # dE/dK
        M = G * Kf
        g_la = np.sum(M) + 1.0
        g_lg = np.sum(M * (-0.5 * gamma * d2)) + 1.0
        g_lb = -np.trace(G) / beta + 1.0
        gX = -2.0 * gamma * (M.sum(axis=1)[:, None] * X - M @ X) + X
        gP = self.Kbc_.T @ gX if self.back_constraint == "kbr" else gX
        return f, np.concatenate([[g_la, g_lb, g_lg], gP.ravel()])

    def fit(self, H, y=None):
        """Learn the latent points and kernel parameters from configurations ``H``.

        Parameters
        ----------
        H : (N, D) float, N >= 3
            High-dimensional configurations (e.g. the 14 torso-relative joints x 3 = 42
            coordinates of ``skeleton.pose_vectors``, metres).

        Returns
        -------
        self
        """
        self._check_params()
        H = check_matrix(H, "H")
        if H.shape[0] < 3:
            raise ValueError(f"H: expected at least 3 rows, got {H.shape[0]}")
        rng = np.random.default_rng(self.random_state)
        self.mean_ = H.mean(axis=0)
        scale = H.std(axis=0)
        scale[scale < 1e-12] = 1.0
        Z = (H - self.mean_) / scale
        if self.active_selection == "fps":
            self.active_ = farthest_point_indices(Z, self.n_active, rng)
        elif self.active_selection == "kmeans++":
            self.active_ = kmeanspp_indices(Z, self.n_active, rng)
        else:
            self.active_ = np.sort(rng.choice(len(H), size=min(self.n_active, len(H)),
                                              replace=False))
        Ya = H[self.active_] - self.mean_
        self.Y_ = Ya
        self.H_active_ = H[self.active_]
        q = self.n_components
        # PCA initialisation, latent scaled to unit variance (matches the N(0, I) prior)
        U, S, _ = np.linalg.svd(Ya, full_matrices=False)
        X0 = U[:, :q] * np.sqrt(Ya.shape[0])
        if X0.shape[1] < q:
            X0 = np.hstack([X0, 1e-3 * rng.standard_normal((Ya.shape[0], q - X0.shape[1]))])
        if self.back_constraint == "kbr":
            if self.bc_width is None:
                dd = np.sqrt(rbf(Ya, Ya, 1.0)[1])
                width = float(np.median(dd[np.triu_indices_from(dd, 1)]))
                width = width if width > 0 else 1.0
            else:
                width = float(self.bc_width)
            self.bc_width_ = width
            self.Kbc_ = rbf(Ya, Ya, 1.0 / width ** 2)[0]
            P0 = np.linalg.solve(self.Kbc_ + 1e-3 * np.eye(len(Ya)), X0)
        else:
            self.bc_width_ = None
            self.Kbc_ = None
            P0 = X0
        var = float(np.mean(np.var(Ya, axis=0)))
        var = var if var > 0 else 1.0
        theta0 = np.concatenate([[np.log(var), np.log(100.0 / var), np.log(1.0)], P0.ravel()])
        res = minimize(self.objective, theta0, jac=True, method="L-BFGS-B",
                       options={"maxiter": int(self.max_iter)})
        la, lb, lg, P, X = self._unpack(res.x)
        self.alpha_, self.beta_, self.gamma_ = float(np.exp(la)), float(np.exp(lb)), float(np.exp(lg))
        self.bc_params_ = P if self.back_constraint == "kbr" else None
        self.latent_ = X
        self.nll_ = float(res.fun)
        self.n_iter_ = int(res.nit)
        K = self.alpha_ * rbf(X, X, self.gamma_)[0] + (1.0 / self.beta_ + _JITTER) * np.eye(len(X))
        self.chol_ = cho_factor(K, lower=True)
        self.KiY_ = cho_solve(self.chol_, self.Y_)
        self.Kinv_ = cho_solve(self.chol_, np.eye(len(self.latent_)))
        self.n_features_in_ = H.shape[1]
        return self

    # ------------------------------------------------------------------ prediction
    def _check_fitted(self):
        check_fitted(self, "latent_")

    def predict(self, X):
        """Predictive mean ``f(x)`` and variance ``sigma^2(x)`` of Eq. 6.4.

        Parameters
        ----------
        X : (n, q) float, latent points

        Returns
        -------
        mean : (n, D) float, data units
        var : (n,) float, data units squared (the same for every output dimension)
        """
        self._check_fitted()
        X = check_matrix(X, "X", self.n_components)
        k = self.alpha_ * rbf(X, self.latent_, self.gamma_)[0]
        mean = self.mean_ + k @ self.KiY_
        v = cho_solve(self.chol_, k.T)
        var = self.alpha_ + 1.0 / self.beta_ - np.sum(k.T * v, axis=0)
        return mean, np.maximum(var, 1e-12)

    def variance_and_grad(self, x):
        """``sigma^2(x)`` (data units squared) and its gradient (q,) at latent point ``x`` (q,)."""
        self._check_fitted()
        x = check_vector(x, "x", self.n_components)[None]
        k = self.alpha_ * rbf(x, self.latent_, self.gamma_)[0][0]
        w = cho_solve(self.chol_, k)
        var = self.alpha_ + 1.0 / self.beta_ - k @ w
        # d sigma^2 / dx = -2 w^T dk/dx, dk_j/dx = -gamma (x - x_j) k_j
        grad = 2.0 * self.gamma_ * ((w * k) @ (x[0] - self.latent_))
        return max(float(var), 1e-12), grad

    def log_likelihood(self, X, H):
        """L(x, h) of Eq. 6.4 for each row pair (:func:`eq64_log_likelihood`), (n,)."""
        self._check_fitted()
        return eq64_log_likelihood(self, X, H)

    def latent_log_density(self, X):
        """``-D/2 ln sigma^2(x) - 1/2 ||x||^2`` (n,) of ``X`` (n, q): the intensity of Fig. 6.2."""
        _, var = self.predict(X)
        X = np.asarray(X, dtype=np.float64)
        return -0.5 * self.n_features_in_ * np.log(var) - 0.5 * np.sum(X * X, axis=1)

    def transform(self, H):
        """The inverse mapping ``x = g(h)`` of each row of ``H`` (n, D), data units: (n, q).

        With back-constraints ``g`` is the kernel regression; without, each ``x`` maximises
        Eq. 6.4 by L-BFGS from the latent point of the nearest active configuration.
        """
        self._check_fitted()
        H = check_matrix(H, "H", self.n_features_in_)
        if self.back_constraint == "kbr":
            k = rbf(H - self.mean_, self.Y_, 1.0 / self.bc_width_ ** 2)[0]
            return k @ self.bc_params_
        out = np.empty((len(H), self.n_components))
        for i, h in enumerate(H):
            d = np.sum((self.H_active_ - h) ** 2, axis=1)
            x0 = self.latent_[int(np.argmin(d))]
            res = minimize(lambda x: -self.log_likelihood(x[None], h[None])[0], x0,
                           method="L-BFGS-B", options={"maxiter": 50})
            out[i] = res.x
        return out

    def variance_and_grad_batch(self, X):
        """``sigma^2(x)`` and its gradient for every row of ``X``.

        Parameters
        ----------
        X : (B, q) float, latent points

        Returns
        -------
        var : (B,) float, data units squared
        grad : (B, q) float, d sigma^2 / dx
        """
        self._check_fitted()
        # shapes only: this is the inner loop of batch_lbfgs, whose line search handles
        # non-finite values itself
        X = check_matrix(X, "X", self.n_components, finite=False)
        k = self.alpha_ * rbf(X, self.latent_, self.gamma_)[0]           # (B, m)
        wk = (k @ self.Kinv_) * k
        var = self.alpha_ + 1.0 / self.beta_ - np.sum(wk, axis=1)
        grad = 2.0 * self.gamma_ * (X * wk.sum(axis=1)[:, None] - wk @ self.latent_)
        return np.maximum(var, 1e-12), grad

    def transform_and_vjp_batch(self, H):
        """``x = g(h)`` for every row of ``H`` and the vector-Jacobian product of ``g``.

        Parameters
        ----------
        H : (B, D) float, configurations

        Returns
        -------
        X : (B, q) float
        vjp : callable
            ``vjp(GX)`` maps gradients ``GX`` (B, q) with respect to ``x`` to gradients
            (B, D) with respect to ``h``: row ``b`` is ``GX_b^T dg/dh (h_b)``.
        """
        self._check_fitted()
        if self.back_constraint != "kbr":
            raise RuntimeError("transform_and_vjp_batch needs back_constraint='kbr'")
        Hc = check_matrix(H, "H", self.n_features_in_, finite=False) - self.mean_
        w2 = self.bc_width_ ** 2
        k = rbf(Hc, self.Y_, 1.0 / w2)[0]                                # (B, m)
        X = k @ self.bc_params_

        def vjp(GX):
            # dg/dh_b = -(P^T diag(k_b)) (1 (h_b - mu)^T - Y) / w^2
            u = k * (GX @ self.bc_params_.T)                             # (B, m)
            return (u @ self.Y_ - np.sum(GX * X, axis=1)[:, None] * Hc) / w2

        return X, vjp

    def transform_and_jacobian(self, h):
        """``g(h)`` of shape (q,) and ``dg/dh`` of shape (q, D) for one configuration ``h`` (D,)."""
        self._check_fitted()
        if self.back_constraint != "kbr":
            raise RuntimeError("transform_and_jacobian needs back_constraint='kbr'")
        h = check_vector(h, "h", self.n_features_in_, finite=False)[None]
        diff = (h - self.mean_) - self.Y_                      # (m, D)
        k = rbf(h - self.mean_, self.Y_, 1.0 / self.bc_width_ ** 2)[0][0]
        x = k @ self.bc_params_
        J = -(self.bc_params_.T * k) @ diff / self.bc_width_ ** 2
        return x, J

    def to_npz_dict(self) -> dict:
        """Learned state as plain arrays (for ``np.savez``; no pickles)."""
        self._check_fitted()
        if self.back_constraint != "kbr":
            raise RuntimeError("to_npz_dict: only back-constrained models are saved")
        return {"mean": self.mean_, "latent": self.latent_, "Y": self.Y_,
                "kernel": np.array([self.alpha_, self.beta_, self.gamma_]),
                "bc_params": self.bc_params_, "bc_width": np.array(self.bc_width_)}

    @classmethod
    def from_npz_dict(cls, d) -> "GPLVM":
        """Rebuild a fitted back-constrained model from ``to_npz_dict`` arrays.

        Raises
        ------
        ValueError
            Arrays whose shapes do not fit together, or non-finite or non-positive kernel
            parameters (a corrupt or foreign file).
        """
        latent = check_matrix(d["latent"], "latent", min_rows=1)
        Y = check_matrix(d["Y"], "Y", min_rows=len(latent))
        if len(Y) != len(latent):
            raise ValueError(f"Y: expected {len(latent)} rows as latent, got {len(Y)}")
        check_vector(d["mean"], "mean", Y.shape[1])
        if np.shape(d["bc_params"]) != latent.shape:
            raise ValueError(f"bc_params: expected shape {latent.shape} as latent, got "
                             f"{np.shape(d['bc_params'])}")
        kernel = check_vector(d["kernel"], "kernel", 3)
        bc_width = np.asarray(d["bc_width"], dtype=np.float64)
        # a (k,) bc_width raised numpy's "truth value of an array is ambiguous"; inf passed
        if not (np.all(kernel > 0) and bc_width.shape == () and 0 < bc_width < np.inf):
            raise ValueError(f"kernel, bc_width: expected alpha, beta, gamma > 0 and one finite "
                             f"bc_width > 0 (latent units), got kernel {kernel.tolist()}, "
                             f"bc_width {bc_width.tolist()}")
        m = cls(n_components=int(latent.shape[1]), back_constraint="kbr")
        m.mean_ = np.asarray(d["mean"], float)
        m.latent_ = latent
        m.Y_ = Y
        m.H_active_ = m.Y_ + m.mean_
        m.alpha_, m.beta_, m.gamma_ = (float(v) for v in np.asarray(d["kernel"]))
        m.bc_params_ = np.asarray(d["bc_params"], float)
        m.bc_width_ = float(bc_width)
        m.n_features_in_ = m.Y_.shape[1]
        K = m.alpha_ * rbf(m.latent_, m.latent_, m.gamma_)[0] + (1.0 / m.beta_ + _JITTER) * np.eye(
            len(m.latent_))
        m.chol_ = cho_factor(K, lower=True)
        m.KiY_ = cho_solve(m.chol_, m.Y_)
        m.Kinv_ = cho_solve(m.chol_, np.eye(len(m.latent_)))
        return m
