"""Max-margin learners for placing (thesis Sec. 7.4.2-7.4.3).

* :class:`LinearSVM` - the soft-margin SVM of Eq. 7.2; used as the *joint*
  SVM when fitted on all tasks together.
* :class:`IndependentSVMs` - one :class:`LinearSVM` per task (object-area
  pair); their scores are combined by voting.
* :class:`SharedSparsitySVM` - Eq. 7.3: per-task weights ``theta_i = S_i + B_i``
  with the penalties ``lambda_S ||S||_{1,1} + lambda_B ||B||_{1,inf}``
  (Jalali et al., NIPS 2010, "A dirty model for multi-task learning"),
  combined by voting.

All three are solved in the primal by FISTA, the accelerated proximal
gradient method of Beck and Teboulle (SIAM J. Imaging Sci. 2009), with the
adaptive gradient restart of O'Donoghue and Candes (Found. Comput. Math.
2015).  The hinge loss ``max(0, 1 - m)`` is replaced by its Nesterov
smoothing (Math. Program. 2005) with parameter ``mu``, which differs from
it by at most ``mu / 2`` and has a ``1 / mu``-Lipschitz derivative.  The
proximal operator of ``||.||_{1,1}`` is soft thresholding; that of
``||.||_{1,inf}`` (column-wise ``lambda ||v||_inf``) is ``v`` minus its
projection onto the l1 ball of radius ``lambda`` (Moreau decomposition),
computed by the sort-based projection of Duchi et al. (ICML 2008).
Biases are not penalised.

A fit that stops at ``max_iter`` before its relative step falls below ``tol``
warns with :class:`ConvergenceWarning`, as scikit-learn's solvers do; inside a
:func:`fit_tally` block the warnings are counted instead of shown, so that a
program fitting hundreds of models can report them in one line.
"""

import contextlib
import contextvars
import warnings
from dataclasses import dataclass

import numpy as np


class ConvergenceWarning(UserWarning):
    """A FISTA fit stopped at ``max_iter`` before its relative step fell below ``tol``.

    Named after scikit-learn's ``sklearn.exceptions.ConvergenceWarning``
    (scikit-learn is not a dependency of this package).
    """


@dataclass
class FitTally:
    """Fits counted by :func:`fit_tally`: ``fits`` in all, ``capped`` of them stopped at ``max_iter``."""

    fits: int = 0
    capped: int = 0

    def summary(self):
        """One line for a program's output."""
        return (f'SVM fits: {self.capped} of {self.fits} stopped at max_iter short of tol '
                f'(ConvergenceWarning)')


# The tallies of the fit_tally blocks that enclose the running code.  A context variable
# holding a tuple that each block rebinds and restores: no state outlives its block, and
# each thread sees only its own blocks.
_OPEN_TALLIES = contextvars.ContextVar('placing_node_svm_open_tallies', default=())


@contextlib.contextmanager
def fit_tally():
    """Count the fits of a block, and those that stopped at the cap, instead of warning for each.

    Every :class:`LinearSVM` and :class:`SharedSparsitySVM` fit inside the
    block (an :class:`IndependentSVMs` fit is one per task) adds one to
    ``fits``; one that stops at ``max_iter`` short of ``tol`` adds one to
    ``capped`` and its :class:`ConvergenceWarning` is not shown.  Other
    warnings are shown as usual.

    Yields
    ------
    FitTally
    """
    tally = FitTally()
    token = _OPEN_TALLIES.set(_OPEN_TALLIES.get() + (tally,))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', ConvergenceWarning)
            yield tally
    finally:
        _OPEN_TALLIES.reset(token)


def _report_fit(estimator):
    """Count a finished fit in the open tallies; warn if FISTA stopped at ``max_iter`` short of ``tol``."""
    capped = not estimator.solver_info_['converged']
    for tally in _OPEN_TALLIES.get():
        tally.fits += 1
        tally.capped += capped
    if capped:
        # stacklevel 3: the line that called fit
        warnings.warn(f'{type(estimator).__name__}: FISTA stopped at max_iter={estimator.max_iter} '
                      f'iterations with a relative step of {estimator.solver_info_["step"]:.3g}, above '
                      f'tol={estimator.tol:g}; raise max_iter (or tol)', ConvergenceWarning, stacklevel=3)


def smoothed_hinge(margins, mu):
    """Nesterov-smoothed hinge loss and its derivative with respect to the margin.

    ``h(m) = 0`` for ``m >= 1``, ``(1 - m)^2 / (2 mu)`` for ``1 - mu < m < 1``,
    ``1 - m - mu / 2`` otherwise.

    Parameters
    ----------
    margins : (n,) float, ``y (theta . phi + b)``
    mu : float > 0, smoothing

    Returns
    -------
    loss, grad : (n,) float
    """
    if not mu > 0:
        raise ValueError(f'mu: expected > 0, got {mu}')
    z = 1.0 - np.asarray(margins, dtype=float)
    loss = np.where(z <= 0, 0.0, np.where(z < mu, z * z / (2 * mu), z - mu / 2))
    grad = -np.clip(z / mu, 0.0, 1.0)
    return loss, grad


def soft_threshold(v, t):
    """Proximal operator of ``t ||v||_1``: ``v`` (any shape) shrunk towards 0 by ``t >= 0``."""
    return np.sign(v) * np.maximum(np.abs(v) - t, 0.0)


def project_l1_columns(v, radius):
    """Project each column of ``v`` (r, p) onto the l1 ball of the given radius (Duchi et al. 2008).

    Returns the (r, p) projection; ``radius`` must be >= 0.
    """
    if not radius >= 0:
        raise ValueError(f'radius: expected >= 0, got {radius}')
    a = np.abs(v)
    inside = a.sum(axis=0) <= radius
    u = -np.sort(-a, axis=0)
    css = np.cumsum(u, axis=0)
    k = np.arange(1, v.shape[0] + 1)[:, None]
    cond = u - (css - radius) / k > 0
    rho = v.shape[0] - 1 - np.argmax(cond[::-1], axis=0)
    tau = (css[rho, np.arange(v.shape[1])] - radius) / (rho + 1)
    out = np.sign(v) * np.maximum(a - np.maximum(tau, 0.0), 0.0)
    return np.where(inside, v, out)


def prox_l1_inf(v, t):
    """Proximal operator of ``t sum_j max_i |v_ij|`` (the ||.||_{1,inf} norm of Eq. 7.3) at ``v`` (r, p)."""
    return v - project_l1_columns(v, t)


def _check_xy(X, y, tasks=None):
    X = np.asarray(X, dtype=float)
    y = np.asarray(y)
    if X.ndim != 2 or X.shape[0] < 1 or X.shape[1] < 1:
        raise ValueError(f'X: expected (n, p) float features with n, p >= 1, got shape {X.shape}')
    if y.shape != (len(X),):
        raise ValueError(f'y: expected ({len(X)},) labels in {{-1, 1}} or {{0, 1}}, got shape {y.shape}')
    if not np.all(np.isfinite(X)):
        raise ValueError('X: contains NaN or infinite values')
    labels = set(np.unique(y).tolist())
    if not labels <= {-1, 0, 1, False, True}:
        raise ValueError(f'y: expected labels in {{-1, 1}} or {{0, 1}}, got {sorted(labels)}')
    y = np.where(y > 0, 1.0, -1.0)
    if tasks is None:
        return X, y
    tasks = np.asarray(tasks)
    if tasks.shape != (len(X),):
        raise ValueError(f'tasks: expected ({len(X)},) task ids, got shape {tasks.shape}')
    return X, y, tasks


def _check_hyper(estimator):
    """Refuse hyperparameters FISTA cannot run with (called by ``fit``, not ``__init__``)."""
    if not (np.isfinite(estimator.C) and estimator.C > 0 and np.isfinite(estimator.mu) and estimator.mu > 0):
        raise ValueError(f'C, mu: expected finite > 0, got {estimator.C}, {estimator.mu}')
    if not estimator.tol >= 0:
        raise ValueError(f'tol: expected >= 0, got {estimator.tol}')


def _check_features(X, scaler):
    """Feature rows ``X`` as a finite (n, p) float array for a model fitted on p features."""
    if not hasattr(scaler, 'mean_'):
        raise RuntimeError('call fit before scoring')
    X = np.asarray(X, dtype=float)
    p = len(scaler.mean_)
    if X.ndim != 2 or X.shape[1] != p:
        raise ValueError(f'X: expected (n, {p}) float features, got shape {X.shape}')
    if not np.all(np.isfinite(X)):
        raise ValueError('X: contains NaN or infinite values')
    return X


class _Standardiser:
    def fit(self, X):
        self.mean_ = X.mean(axis=0)
        self.scale_ = np.where(X.std(axis=0) > 1e-12, X.std(axis=0), 1.0)
        return self

    def transform(self, X):
        return (X - self.mean_) / self.scale_


def fista_multitask(Xs, ys, weights, lambda_s, lambda_b, mu, max_iter, tol, shared=True, info=None):
    """Minimise Eq. 7.3 (with the smoothed hinge) by FISTA with backtracking and adaptive restart.

    The step is ``1 / L`` with ``L`` found by the backtracking rule of Beck and
    Teboulle (2009, Sec. 4, FISTA with backtracking): start from a small ``L``
    and double it until the quadratic upper bound holds at the new point.  ``L``
    never decreases and never exceeds the global Lipschitz bound, so the
    O(1/k^2) rate holds, but steps follow the local curvature of the smoothed
    hinge (only the margins within ``mu`` of 1 have any), which is far below the
    global bound when C is large.

    Parameters
    ----------
    Xs, ys, weights : lists of per-task arrays (n_i, p), (n_i,) in {-1, 1}, (n_i,) costs C_ij
    lambda_s, lambda_b : float, penalty weights of ||S||_{1,1} and ||B||_{1,inf}
    mu : float, hinge smoothing
    max_iter : int;  tol : float, relative step size ``||x_k - x_{k-1}|| / max(1, ||x_k||)``
        at which the iterations stop
    shared : bool, if False B is fixed at 0 and lambda_s is used as a plain l1 weight
    info : dict or None, if given it receives ``converged`` (bool, the relative step fell
        below ``tol``), ``step`` (the relative step of the last iteration), ``L`` (the final
        backtracking constant) and ``residual``, the norm
        of the proximal-gradient mapping ``(x - prox(x - grad f(x) / L)) L`` at the
        solution, which is zero exactly at a minimiser of the (smoothed) objective
        (Beck and Teboulle 2009, Sec. 2), and ``residual0``, the same at the start (x = 0)

    Returns
    -------
    S, B : (r, p) float;  b : (r,) float;  n_iter : int;  objective : float
    """
    if max_iter < 1:
        raise ValueError(f'max_iter: expected an int >= 1, got {max_iter}')
    r, p = len(Xs), Xs[0].shape[1]
    # the loss Hessian of task i is [X_i 1]^T diag(w_i h'') [X_i 1] with h'' <= 1/mu, so
    # ||diag(sqrt(w_i)) [X_i 1]||_2^2 / mu bounds its Lipschitz constant (tighter than
    # max(w_i) ||[X_i 1]||_2^2 when rare positives carry large balanced weights)
    lips = [np.linalg.norm(np.column_stack([X, np.ones(len(X))]) * np.sqrt(w)[:, None], 2) ** 2
            for X, w in zip(Xs, weights)]
    L_max = (2.0 if shared else 1.0) * (1.0 + max(lips) / mu)
    L = min(L_max, 2.0 if shared else 1.0)  # the quadratic term alone; backtracking raises it

    def grad(S, B, b):
        gS = np.empty((r, p))
        gb = np.empty(r)
        value = 0.0
        for i in range(r):
            theta = S[i] + B[i]
            m = ys[i] * (Xs[i] @ theta + b[i])
            loss, dl = smoothed_hinge(m, mu)
            coef = weights[i] * dl * ys[i]
            gS[i] = theta + Xs[i].T @ coef
            gb[i] = coef.sum()
            value += 0.5 * theta @ theta + weights[i] @ loss
        return value, gS, gb

    def penalty(S, B):
        return lambda_s * np.abs(S).sum() + lambda_b * np.abs(B).max(axis=0).sum()

    def prox_step(z, g, L):
        """The proximal-gradient step from z with step 1 / L (B shares S's gradient)."""
        S = z[0] - g[0] / L
        S = soft_threshold(S, lambda_s / L) if lambda_s > 0 else S
        B = z[1]
        if shared:
            B = z[1] - g[0] / L
            B = prox_l1_inf(B, lambda_b / L) if lambda_b > 0 else B
        return (S, B, z[2] - g[1] / L)

    def mapping_norm(z, g, L):
        x_new = prox_step(z, g, L)
        return float(L * np.sqrt(sum(np.vdot(a - c, a - c) for a, c in zip(x_new, z))))

    x = (np.zeros((r, p)), np.zeros((r, p)), np.zeros(r))
    z = x
    t = 1.0
    converged = False
    if info is not None:
        _, gS, gb = grad(*x)
        info['residual0'] = mapping_norm(x, (gS, gb), L_max)
    for n_iter in range(1, max_iter + 1):
        value_z, gS, gb = grad(*z)
        while True:
            x_new = prox_step(z, (gS, gb), L)
            d = [a - c for a, c in zip(x_new, z)]
            # <grad, x_new - z>: B moves with the same gradient as S
            lin = np.vdot(gS, d[0]) + (np.vdot(gS, d[1]) if shared else 0.0) + np.vdot(gb, d[2])
            quad = 0.5 * L * sum(np.vdot(e, e) for e in d)
            if L >= L_max or grad(*x_new)[0] <= value_z + lin + quad + 1e-12 * max(1.0, abs(value_z)):
                break
            L = min(2.0 * L, L_max)
        diff = [a - c for a, c in zip(x_new, x)]
        # adaptive restart when the momentum points uphill
        if sum(np.vdot(zz - xn, dd) for zz, xn, dd in zip(z, x_new, diff)) > 0:
            t = 1.0
        t_new = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
        beta = (t - 1.0) / t_new
        z = tuple(xn + beta * dd for xn, dd in zip(x_new, diff))
        change = np.sqrt(sum(np.vdot(dd, dd) for dd in diff))
        size = np.sqrt(sum(np.vdot(a, a) for a in x_new))
        x, t = x_new, t_new
        step = change / max(1.0, size)
        if step <= tol:
            converged = True
            break
    value, gS, gb = grad(*x)
    if info is not None:
        info.update(converged=converged, step=float(step), L=float(L),
                    residual=mapping_norm(x, (gS, gb), L_max))
    return x[0], x[1], x[2], n_iter, value + penalty(x[0], x[1])


def _costs(y, C, class_weight):
    if class_weight is None:
        return np.full(len(y), float(C))
    if class_weight == 'balanced':
        n_pos, n_neg = max((y > 0).sum(), 1), max((y < 0).sum(), 1)
        return np.where(y > 0, C * len(y) / (2.0 * n_pos), C * len(y) / (2.0 * n_neg))
    raise ValueError(f"class_weight: expected None or 'balanced', got {class_weight!r}")


class LinearSVM:
    """Soft-margin linear SVM of Eq. 7.2, ``min 1/2 ||theta||^2 + C sum xi``.

    The margin is ``y (theta . phi + b)``: the thesis writes ``theta . phi - b``, the same
    model with the bias negated.

    Parameters
    ----------
    C : float, cost of a unit of slack
    mu : float, smoothing of the hinge (the loss is within mu/2 of the hinge)
    class_weight : None or 'balanced', per-class scaling of C
    max_iter : int;  tol : float, relative step size at which FISTA stops
    """

    def __init__(self, C=0.01, mu=0.05, class_weight='balanced', max_iter=3000, tol=1e-6):
        self.C = C
        self.mu = mu
        self.class_weight = class_weight
        self.max_iter = max_iter
        self.tol = tol

    def fit(self, X, y):
        """Fit Eq. 7.2 on standardised features.

        Parameters
        ----------
        X : (n, p) float, features (``placing_node.features``)
        y : (n,) labels in {-1, 1} or {0, 1} (1: a good placement)

        Returns
        -------
        self
        """
        X, y = _check_xy(X, y)
        _check_hyper(self)
        if len(np.unique(y)) < 2:
            raise ValueError('y: expected both classes (good and bad placements), got one')
        self.scaler_ = _Standardiser().fit(X)
        Z = self.scaler_.transform(X)
        self.solver_info_ = {}
        S, _, b, self.n_iter_, self.objective_ = fista_multitask(
            [Z], [y], [_costs(y, self.C, self.class_weight)], 0.0, 0.0, self.mu, self.max_iter,
            self.tol, shared=False, info=self.solver_info_)
        self.coef_, self.intercept_ = S[0], b[0]
        _report_fit(self)
        return self

    def decision_function(self, X):
        """Signed margins (n,) of feature rows X (n, p)."""
        X = _check_features(X, getattr(self, 'scaler_', None))
        return self.scaler_.transform(X) @ self.coef_ + self.intercept_


def vote(scores):
    """Combine per-model scores by voting (Eq. 7.3: "different models vote").

    The number of models that accept a placement, ties broken by the mean
    margin squashed into (0, 1).

    Parameters
    ----------
    scores : (n, r) float, margins of r >= 1 models

    Returns
    -------
    (n,) float
    """
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or scores.shape[1] < 1:
        raise ValueError(f'scores: expected (n, r) float margins with r >= 1, got shape {scores.shape}')
    if not np.all(np.isfinite(scores)):
        raise ValueError('scores: contains NaN or infinite values')
    return (scores > 0).sum(axis=1) + 1.0 / (1.0 + np.exp(-scores.mean(axis=1)))


class IndependentSVMs:
    """One soft-margin SVM per task, combined by :func:`vote` (Table 7.2, "indep.").

    Parameters
    ----------
    C, mu, class_weight, max_iter, tol : as in :class:`LinearSVM`
    """

    def __init__(self, C=0.01, mu=0.05, class_weight='balanced', max_iter=3000, tol=1e-6):
        self.C = C
        self.mu = mu
        self.class_weight = class_weight
        self.max_iter = max_iter
        self.tol = tol

    def fit(self, X, y, tasks):
        """Fit one :class:`LinearSVM` (Eq. 7.2) per task.

        Parameters
        ----------
        X : (n, p) float, features
        y : (n,) labels in {-1, 1} or {0, 1}
        tasks : (n,) task ids (object-area pairs); every task needs both classes

        Returns
        -------
        self
        """
        X, y, tasks = _check_xy(X, y, tasks)
        _check_hyper(self)
        self.tasks_ = np.unique(tasks)
        self.models_ = []
        for task in self.tasks_:
            m = tasks == task
            if len(np.unique(y[m])) < 2:
                raise ValueError(f'tasks: task {task!r} has only one class; every task needs both')
            self.models_.append(LinearSVM(C=self.C, mu=self.mu, class_weight=self.class_weight,
                                          max_iter=self.max_iter, tol=self.tol).fit(X[m], y[m]))
        return self

    def task_scores(self, X):
        """Per-task margins (n, r) of feature rows X (n, p)."""
        if not hasattr(self, 'models_'):
            raise RuntimeError('call fit before scoring')
        return np.column_stack([m.decision_function(X) for m in self.models_])

    def decision_function(self, X):
        """Voted scores (n,) of feature rows X (n, p) (:func:`vote`)."""
        return vote(self.task_scores(X))


class SharedSparsitySVM:
    """Shared-sparsity SVM of Eq. 7.3, combined by :func:`vote` (Table 7.2, "shared").

    Parameters
    ----------
    C : float, slack cost
    lambda_s : float, weight of ||S||_{1,1} (self-owned features), as a fraction of
        the smallest weight that makes S = 0 at theta = 0 (``lambda_s_`` holds the absolute value)
    lambda_b : float, weight of ||B||_{1,inf} (shared features), likewise (``lambda_b_``)
    mu, class_weight, max_iter, tol : as in :class:`LinearSVM`
    """

    def __init__(self, C=0.01, lambda_s=0.1, lambda_b=0.1, mu=0.05, class_weight='balanced',
                 max_iter=3000, tol=1e-6):
        self.C = C
        self.lambda_s = lambda_s
        self.lambda_b = lambda_b
        self.mu = mu
        self.class_weight = class_weight
        self.max_iter = max_iter
        self.tol = tol

    def fit(self, X, y, tasks):
        """Fit Eq. 7.3 on standardised features, one weight vector per task.

        Parameters
        ----------
        X : (n, p) float, features
        y : (n,) labels in {-1, 1} or {0, 1}
        tasks : (n,) task ids (object-area pairs)

        Returns
        -------
        self
        """
        X, y, tasks = _check_xy(X, y, tasks)
        _check_hyper(self)
        if not (self.lambda_s >= 0 and self.lambda_b >= 0):
            raise ValueError(f'lambda_s, lambda_b: expected >= 0, got {self.lambda_s}, {self.lambda_b}')
        self.scaler_ = _Standardiser().fit(X)
        Z = self.scaler_.transform(X)
        self.tasks_ = np.unique(tasks)
        Xs, ys, ws = [], [], []
        for task in self.tasks_:
            m = tasks == task
            Xs.append(Z[m])
            ys.append(y[m])
            ws.append(_costs(y[m], self.C, self.class_weight))
        # penalties relative to the smallest weights that zero S (resp. B) at theta = 0
        grad0 = np.array([X.T @ (w * smoothed_hinge(np.zeros(len(yy)), self.mu)[1] * yy)
                          for X, yy, w in zip(Xs, ys, ws)])
        self.lambda_s_ = self.lambda_s * np.abs(grad0).max()
        self.lambda_b_ = self.lambda_b * np.abs(grad0).sum(axis=0).max()
        self.solver_info_ = {}
        self.S_, self.B_, self.intercept_, self.n_iter_, self.objective_ = fista_multitask(
            Xs, ys, ws, self.lambda_s_, self.lambda_b_, self.mu, self.max_iter, self.tol, shared=True,
            info=self.solver_info_)
        _report_fit(self)
        return self

    @property
    def coef_(self):
        """Per-task weights theta_i = S_i + B_i, (r, p)."""
        return self.S_ + self.B_

    def task_scores(self, X):
        """Per-task margins (n, r) of feature rows X (n, p)."""
        X = _check_features(X, getattr(self, 'scaler_', None))
        return self.scaler_.transform(X) @ self.coef_.T + self.intercept_

    def decision_function(self, X):
        """Voted scores (n,) of feature rows X (n, p) (:func:`vote`)."""
        return vote(self.task_scores(X))
