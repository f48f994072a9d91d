"""The inner NENO cross-validation that chooses the SVM cost C (no test split is read)."""

import re
import warnings

import numpy as np

from placing_node.evaluation import train_model
from placing_node.evaluation.learning import (HYPER, TaskModels, choose_neno_C, fit_neno, inner_neno_C,
                                              neno_training_rows, training_tasks)


def _data(seed=0, n=60, p=5):
    """Nine pairs of 3 objects x 3 areas; the label depends on the first feature."""
    rng = np.random.default_rng(seed)
    names = [f'{o}|{a}' for o in ('o1', 'o2', 'o3') for a in ('a1', 'a2', 'a3')]
    X, y, pair, split = [], [], [], []
    for q in range(len(names)):
        for s in (0, 1):
            x = rng.normal(size=(n, p))
            X.append(x)
            y.append(x[:, 0] + 0.5 * rng.normal(size=n) > 0.8)
            pair.append(np.full(n, q))
            split.append(np.full(n, s))
    return {'pair_names': np.array(names), 'X': np.concatenate(X), 'y': np.concatenate(y),
            'pair': np.concatenate(pair), 'split': np.concatenate(split)}


def test_neno_training_tasks_share_neither_object_nor_area():
    data = _data()
    assert training_tasks(data, 0) == [4, 5, 7, 8]  # o1|a1 -> o2|a2, o2|a3, o3|a2, o3|a3
    rows = neno_training_rows(data, 0)
    assert set(np.unique(data['pair'][rows])) == {4, 5, 7, 8} and not data['split'][rows].any()
    assert training_tasks(data) == list(range(9))


def test_inner_cross_validation_reads_training_splits_only():
    data = _data()
    cols = np.arange(5)
    C, scores = inner_neno_C(data, training_tasks(data), TaskModels(data, cols, 500), grid=(0.01, 1.0))
    # poisoning every test split changes nothing: it is never read
    poisoned = dict(data, X=np.where(data['split'][:, None] == 1, np.nan, data['X']))
    C2, scores2 = inner_neno_C(poisoned, training_tasks(poisoned), TaskModels(poisoned, cols, 500),
                               grid=(0.01, 1.0))
    assert C == C2 and scores == scores2
    assert C in (0.01, 1.0) and all(0.5 < a <= 1.0 for a in scores.values())
    # per test pair: o1|a1 holds out o2|a2 (voter o3|a3), o2|a3 (o3|a2), ...
    best, inner = choose_neno_C(data, 0, TaskModels(data, cols, 500))
    assert best in inner and not np.isnan(inner[best])
    # no held-out task with a disjoint voter: the fixed C
    C3, inner3 = inner_neno_C(data, [4, 5], TaskModels(data, cols, 500))
    assert C3 == HYPER['C'] and all(np.isnan(v) for v in inner3.values())


def test_a_program_counts_the_fits_stopped_at_max_iter_in_one_line(tmp_path, capsys):
    path = tmp_path / 'ds.npz'
    np.savez(path, **_data())
    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter('always')
        train_model.main(['--data', str(path), '--max-iter', '2', '--out', str(tmp_path / 'model.npz')])
    assert not shown  # no ConvergenceWarning of its own per fit
    lines = capsys.readouterr().out.strip().splitlines()
    # the inner cross-validation's single SVMs (9 tasks x 4 costs) and the shared-sparsity fit
    summary = re.fullmatch(r'SVM fits: (\d+) of 37 stopped at max_iter short of tol \(ConvergenceWarning\)',
                           lines[-1])
    assert summary and 1 <= int(summary.group(1)) <= 37
    assert 'converged False' in lines[-2]  # what train_model printed before is kept


def test_cached_independent_svms_equal_a_fresh_fit():
    data = _data()
    cols = np.arange(5)
    models = TaskModels(data, cols, 500)
    cached = fit_neno('indep', data, 0, cols, 500, C=0.1, models=models)
    fresh = fit_neno('indep', data, 0, cols, 500, C=0.1)
    Xt = data['X'][(data['pair'] == 0) & (data['split'] == 1)]
    np.testing.assert_allclose(cached.decision_function(Xt), fresh.decision_function(Xt))


def test_neno_diagnosis_transfer_and_options_on_a_small_problem():
    from placing_node.evaluation.neno_diagnosis import options, per_task_standardised, transfer
    data = _data()
    data['stable'] = data['y'] | (data['X'][:, 1] > 1.0)
    data['preferred'] = data['y'].copy()
    t = transfer(data)
    assert set(t) == {'stable', 'y'} and 0.5 < t['y']['y'] <= 1.0
    rows = options(data, [('indep', {'class_weight': None}, False), ('shared', {'C': 0.1}, True)],
                   max_iter=300, log=lambda m: None)
    assert rows[0]['class_weight'] is None and rows[1]['per_task_scaling']
    assert all(0.5 < r['AUC'] <= 1.0 for r in rows)
    z = per_task_standardised(data)['X'][(data['pair'] == 2) & (data['split'] == 1)]
    np.testing.assert_allclose(z.mean(axis=0), 0.0, atol=1e-12)


def test_neno_diagnosis_regimes_vote_with_the_tasks_each_regime_allows():
    from placing_node.evaluation.neno_diagnosis import REGIMES, regimes
    data = _data()
    data['stable'] = data['y'] | (data['X'][:, 1] > 1.0)
    names = list(data['pair_names'])
    voters = {k: [q for q in range(9) if rule(names, q, 0)] for k, rule in REGIMES.items()}
    assert voters == {'SESO (own task)': [0], 'same object, other areas': [1, 2],
                      'other objects, same area': [3, 6], 'every other task': list(range(1, 9)),
                      'NENO': [4, 5, 7, 8]}
    out = regimes(data)
    assert out['pairs'] == names and [r['regime'] for r in out['rows']] == list(REGIMES)
    # the label depends on the same feature in every task, so every regime transfers
    assert all(0.7 < r['AUC'] <= 1.0 and 0.5 < r['AUC stable (stability-trained)'] <= 1.0
               for r in out['rows'])


def test_extent_normalised_caging_divides_heights_and_gaps_by_the_extent():
    from placing_node.evaluation.neno_diagnosis import extent_normalised_caging
    rng = np.random.default_rng(3)
    box = np.array([[x, y, z] for x in (0, 0.2) for y in (0, 0.1) for z in (0, 0.05)])
    rot = np.stack([np.eye(3), np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])])  # yaw 90 degrees
    X = rng.uniform(0.01, 1, size=(2, 145))
    data = {'pair_names': np.array(['box|flat']), 'pair': np.zeros(2, int), 'X': X,
            'rotations': rot, 'cloud_box': box}
    Z = extent_normalised_caging(data)['X']
    np.testing.assert_allclose(Z[:, :12], X[:, :12])
    np.testing.assert_allclose(Z[:, 33:], X[:, 33:])
    np.testing.assert_allclose(Z[:, 12:21], X[:, 12:21] / 0.05)
    gaps, raw = Z[:, 21:33].reshape(2, 3, 4), X[:, 21:33].reshape(2, 3, 4)
    np.testing.assert_allclose(gaps[0, :, :2], raw[0, :, :2] / 0.2)   # x gaps / x width
    np.testing.assert_allclose(gaps[0, :, 2:], raw[0, :, 2:] / 0.1)
    np.testing.assert_allclose(gaps[1, :, :2], raw[1, :, :2] / 0.1)   # rotated: x width 0.1
    np.testing.assert_allclose(gaps[1, :, 2:], raw[1, :, 2:] / 0.2)


def test_cloud_check_summary_counts_the_stable_placements_the_collision_filter_drops():
    from placing_node.evaluation.cloud_check import summarise
    row = {'true_stable': [True, True, True, False, True], 'true_colliding': [False, False, False, False, True],
           'v': {'stable': [True, False, True, False, False], 'colliding': [False, True, True, True, True],
                 'check_s': 0.01, 'build_s': 0.1}}
    s = summarise([row], 'v')
    assert s['n'] == 4 and s['true_stable'] == 3                  # the truly colliding one is not counted
    assert s['stable_dropped_by_filter'] == 2 / 3                 # rows 1 and 2 start in the cloud model
    assert s['agreement'] == 2 / 4 and s['missed_stable_rate'] == 2 / 3
