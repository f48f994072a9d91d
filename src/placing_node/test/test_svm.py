"""The three learners of Sec. 7.4.2-7.4.3 and the optimality conditions of their solver."""

import warnings

import numpy as np
import pytest
from scipy.optimize import minimize

from placing_node.svm import (ConvergenceWarning, IndependentSVMs, LinearSVM, SharedSparsitySVM,
                              fista_multitask, fit_tally, project_l1_columns, prox_l1_inf,
                              smoothed_hinge, soft_threshold, vote)


def _tasks(seed=0, r=3, n=60, p=6):
    rng = np.random.default_rng(seed)
    shared = np.zeros(p)
    shared[:2] = (1.5, -1.0)
    Xs, ys = [], []
    for i in range(r):
        own = np.zeros(p)
        own[2 + i % (p - 2)] = 1.0
        X = rng.normal(size=(n, p))
        y = np.where(X @ (shared + own) + 0.3 * rng.normal(size=n) > 0, 1.0, -1.0)
        Xs.append(X)
        ys.append(y)
    return Xs, ys


def test_smoothed_hinge_is_within_mu_over_2_of_the_hinge():
    m = np.linspace(-2, 3, 101)
    loss, grad = smoothed_hinge(m, 0.1)
    hinge = np.maximum(0, 1 - m)
    assert np.all(hinge - loss >= -1e-12) and np.all(hinge - loss <= 0.05 + 1e-12)
    num = (smoothed_hinge(m + 1e-6, 0.1)[0] - smoothed_hinge(m - 1e-6, 0.1)[0]) / 2e-6
    np.testing.assert_allclose(grad, num, atol=1e-4)


def test_l1_ball_projection_and_l1_inf_prox():
    rng = np.random.default_rng(1)
    v = rng.normal(size=(5, 7))
    proj = project_l1_columns(v, 1.0)
    assert np.all(np.abs(proj).sum(axis=0) <= 1.0 + 1e-9)
    # each column is the closest point of the ball: (v - p) . (q - p) <= 0 for every q in
    # the ball, i.e. for its 2 r vertices +-e_i
    vertices = np.concatenate([np.eye(5), -np.eye(5)])
    for j in range(7):
        assert np.max((vertices - proj[:, j]) @ (v[:, j] - proj[:, j])) <= 1e-9
    small = 0.01 * v
    np.testing.assert_allclose(project_l1_columns(small, 1.0), small)
    # prox of t ||.||_inf: zero when ||v||_1 <= t, otherwise the largest entries are clipped
    assert np.allclose(prox_l1_inf(small, 10.0), 0.0)
    out = prox_l1_inf(np.array([[3.0], [1.0], [-0.5]]), 1.0)
    np.testing.assert_allclose(out[:, 0], [2.0, 1.0, -0.5])
    np.testing.assert_allclose(soft_threshold(np.array([-2.0, 0.5, 3.0]), 1.0), [-1.0, 0.0, 2.0])


def _objective_gradient(Xs, ys, ws, S, B, b, mu):
    gS = np.zeros_like(S)
    gb = np.zeros_like(b)
    for i in range(len(Xs)):
        th = S[i] + B[i]
        _, dl = smoothed_hinge(ys[i] * (Xs[i] @ th + b[i]), mu)
        coef = ws[i] * dl * ys[i]
        gS[i] = th + Xs[i].T @ coef
        gb[i] = coef.sum()
    return gS, gb


def test_shared_sparsity_solution_meets_the_optimality_conditions():
    Xs, ys = _tasks()
    ws = [np.full(len(y), 0.5) for y in ys]
    ls, lb, mu = 0.8, 2.0, 0.1
    info = {}
    S, B, b, n_iter, _ = fista_multitask(Xs, ys, ws, ls, lb, mu, max_iter=20000, tol=1e-12, info=info)
    # the proximal-gradient mapping the solver reports vanishes at the solution
    assert info['converged'] and info['residual'] < 1e-6
    g, gb = _objective_gradient(Xs, ys, ws, S, B, b, mu)
    np.testing.assert_allclose(gb, 0.0, atol=1e-6)
    # S: 0 in grad + lambda_S d||S||_1
    on = np.abs(S) > 1e-9
    np.testing.assert_allclose(g[on], -ls * np.sign(S[on]), atol=1e-5)
    assert np.all(np.abs(g[~on]) <= ls + 1e-5)
    # B, column by column: 0 in grad + lambda_B d||B_j||_inf
    for j in range(B.shape[1]):
        col, gj = B[:, j], -g[:, j]
        if np.abs(col).max() < 1e-9:
            assert np.abs(gj).sum() <= lb + 1e-5
        else:
            top = np.abs(col) >= np.abs(col).max() - 1e-6
            assert np.abs(gj).sum() == pytest.approx(lb, abs=1e-5)
            np.testing.assert_allclose(gj[~top], 0.0, atol=1e-5)
            assert np.all(gj[top] * np.sign(col[top]) >= -1e-6)
    # the penalties did their work: some shared rows are exactly zero, and not all are
    zero_cols = np.abs(B).max(axis=0) < 1e-9
    assert 0 < zero_cols.sum() < B.shape[1]


def test_fista_matches_a_generic_solver_on_the_smooth_svm():
    Xs, ys = _tasks(r=1, n=80, p=4)
    ws = [np.full(80, 1.0)]
    mu = 0.2
    S, _, b, _, obj = fista_multitask(Xs, ys, ws, 0.0, 0.0, mu, max_iter=20000, tol=1e-12, shared=False)

    def f(w):
        loss, _ = smoothed_hinge(ys[0] * (Xs[0] @ w[:-1] + w[-1]), mu)
        return 0.5 * w[:-1] @ w[:-1] + loss.sum()

    ref = minimize(f, np.zeros(5), method='BFGS', options={'gtol': 1e-10})
    assert obj == pytest.approx(ref.fun, rel=1e-6)
    np.testing.assert_allclose(np.append(S[0], b[0]), ref.x, atol=1e-4)


def test_linear_svm_separates_and_is_deterministic():
    Xs, ys = _tasks(r=1, n=200)
    svm = LinearSVM(C=1.0).fit(Xs[0], ys[0])
    acc = np.mean(np.sign(svm.decision_function(Xs[0])) == ys[0])
    assert acc > 0.9
    again = LinearSVM(C=1.0).fit(Xs[0], ys[0])
    np.testing.assert_array_equal(svm.coef_, again.coef_)
    assert svm.C == 1.0 and svm.class_weight == 'balanced'  # hyperparameters kept as given


def test_independent_and_shared_learn_one_model_per_task_and_vote():
    Xs, ys = _tasks(r=3, n=120)
    X, y = np.concatenate(Xs), np.concatenate(ys)
    tasks = np.repeat(np.arange(3), 120)
    ind = IndependentSVMs(C=1.0).fit(X, y, tasks)
    sh = SharedSparsitySVM(C=1.0, lambda_s=0.05, lambda_b=0.05).fit(X, y, tasks)
    for model in (ind, sh):
        s = model.task_scores(X)
        assert s.shape == (360, 3)
        for i in range(3):
            assert np.mean(np.sign(s[tasks == i, i]) == y[tasks == i]) > 0.85
    # the two shared features carry most of the shared weight
    assert np.all(np.abs(sh.B_[:, :2]).max(axis=0) > np.abs(sh.B_[:, 2:]).max(axis=0).max())
    assert sh.coef_.shape == (3, 6)


def test_vote_counts_models_and_breaks_ties_by_mean_margin():
    v = vote(np.array([[1.0, 1.0, -1.0], [0.5, 0.2, -3.0], [-1.0, -1.0, -1.0], [2.0, 2.0, -0.1]]))
    assert np.argsort(-v).tolist() == [3, 0, 1, 2]


@pytest.mark.parametrize('X, y, match', [
    (np.zeros((3, 2, 1)), np.zeros(3), 'X'),
    (np.zeros((3, 2)), np.zeros(4), 'y'),
    (np.full((3, 2), np.nan), np.array([1, -1, 1]), 'NaN'),
    (np.zeros((3, 2)), np.array([2, 1, 0]), 'labels'),
])
def test_bad_training_data_raise(X, y, match):
    with pytest.raises(ValueError, match=match):
        LinearSVM().fit(X, y)


def test_bad_hyperparameters_and_tasks_raise():
    Xs, ys = _tasks(r=2, n=30)
    X, y = np.concatenate(Xs), np.concatenate(ys)
    with pytest.raises(ValueError, match='C, mu'):
        LinearSVM(C=0.0).fit(X, y)
    with pytest.raises(ValueError, match='class_weight'):
        LinearSVM(class_weight='auto').fit(X, y)
    with pytest.raises(ValueError, match='lambda'):
        SharedSparsitySVM(lambda_s=-1.0).fit(X, y, np.repeat([0, 1], 30))
    with pytest.raises(ValueError, match='max_iter: expected an int >= 1, got 0'):
        LinearSVM(max_iter=0).fit(X, y)
    with pytest.raises(ValueError, match='tasks'):
        SharedSparsitySVM().fit(X, y, np.zeros(5))
    one_class = y.copy()
    one_class[:30] = 1.0
    with pytest.raises(ValueError, match='one class'):
        IndependentSVMs().fit(X, one_class, np.repeat([0, 1], 30))


@pytest.mark.parametrize('make, tasks', [(lambda **kw: LinearSVM(**kw), False),
                                         (lambda **kw: SharedSparsitySVM(**kw), True)])
def test_a_fit_stopped_at_max_iter_warns_once_and_a_converged_one_does_not(make, tasks):
    Xs, ys = _tasks(r=2, n=30)
    X, y = np.concatenate(Xs), np.concatenate(ys)
    args = (X, y, np.repeat([0, 1], 30)) if tasks else (X, y)
    with pytest.warns(ConvergenceWarning) as caught:
        capped = make(max_iter=2).fit(*args)
    assert len(caught) == 1 and not capped.solver_info_['converged'] and capped.n_iter_ == 2
    message = str(caught[0].message)
    name = 'SharedSparsitySVM' if tasks else 'LinearSVM'
    step = capped.solver_info_['step']
    assert message.startswith(f'{name}: FISTA stopped at max_iter=2 iterations with a relative step '
                              f'of {step:.3g}, above tol=1e-06')
    assert step > 1e-6 and caught[0].filename == __file__
    with warnings.catch_warnings():
        warnings.simplefilter('error', ConvergenceWarning)
        done = make(C=1.0, max_iter=20000, tol=1e-4).fit(*args)
    assert done.solver_info_['converged'] and done.solver_info_['step'] <= 1e-4 and done.n_iter_ < 20000


def test_fit_tally_counts_fits_and_capped_ones_without_showing_their_warnings():
    Xs, ys = _tasks(r=2, n=30)
    X, y, tasks = np.concatenate(Xs), np.concatenate(ys), np.repeat([0, 1], 30)
    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter('always')
        with fit_tally() as outer:
            IndependentSVMs(C=1.0, max_iter=2).fit(X, y, tasks)  # two fits, one per task, both capped
            with fit_tally() as inner:
                LinearSVM(C=1.0, max_iter=20000, tol=1e-4).fit(X, y)
            warnings.warn('not a convergence warning', UserWarning)
        LinearSVM(max_iter=2).fit(X, y)                       # after the block: shown again
    assert (outer.fits, outer.capped, inner.fits, inner.capped) == (3, 2, 1, 0)
    assert outer.summary() == 'SVM fits: 2 of 3 stopped at max_iter short of tol (ConvergenceWarning)'
    assert [w.category for w in shown] == [UserWarning, ConvergenceWarning]
