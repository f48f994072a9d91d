"""Learning experiments of thesis Sec. 7.5.5: analogues of Tables 7.1 and 7.2.

Every object-area pair has a training and a test split (Sec. 7.5.1).  For
each pair, models are scored on its test split:

* SESO: trained on the training split of the same pair;
* NENO: trained on the training splits of the pairs that share neither the
  test object nor the test area (one task per pair for the independent and
  shared-sparsity SVMs, all pooled for the joint SVM).

No hyperparameter is tuned on test splits.  The SVM cost C of the NENO
independent and shared-sparsity SVMs is chosen for each test pair by an inner
NENO cross-validation on its training tasks alone (:func:`inner_neno_C`); the
other hyperparameters are fixed below, chosen before any test split was
scored.  Averages are over the pairs whose test split holds at least one
positive (R0 and AUC are undefined otherwise).

    python -m placing_node.evaluation.learning --data out/placing/dataset.npz --seed 0
"""

import argparse
import json
import time

import numpy as np

from placing_node import catalog
from placing_node.baselines import chance_scores, flat_upright_scores, lowest_point_scores
from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset
from placing_node.features import GROUPS
from placing_node.metrics import auc, evaluate
from placing_node.svm import IndependentSVMs, LinearSVM, SharedSparsitySVM, fit_tally, vote

#: ``lambda_s`` / ``lambda_b`` (the ||S||_1,1 and ||B||_1,inf weights of Eq. 7.3) were chosen on
#: the DEVELOPMENT data set (``build_dataset --seed 1 --per-split 300``, never the seed-0 or seed-2
#: test data), by the highest mean NENO AUC over the grid {0.01, 0.1, 1}^2 at C = 1
#: (docs/results/placing.md, "Learning"); the other values are fixed, C is chosen per test pair by
#: ``inner_neno_C``.
HYPER = {'C': 0.01, 'lambda_s': 1.0, 'lambda_b': 0.01, 'mu': 0.05, 'class_weight': 'balanced',
         'C_grid': [0.001, 0.01, 0.1, 1.0]}
METRICS = ('R0', 'P@5', 'AUC')


def make_learner(kind, max_iter, C=None, **overrides):
    """A learner with the fixed hyperparameters of ``HYPER``; ``C`` (and any other
    ``overrides`` of ``HYPER``, e.g. ``class_weight=None``) replace them."""
    h = dict(HYPER, **overrides)
    C = h['C'] if C is None else C
    if kind in ('joint', 'seso'):
        return LinearSVM(C=C, mu=h['mu'], class_weight=h['class_weight'], max_iter=max_iter)
    if kind == 'indep':
        return IndependentSVMs(C=C, mu=h['mu'], class_weight=h['class_weight'], max_iter=max_iter)
    if kind == 'shared':
        return SharedSparsitySVM(C=C, lambda_s=h['lambda_s'], lambda_b=h['lambda_b'], mu=h['mu'],
                                 class_weight=h['class_weight'], max_iter=max_iter)
    raise ValueError(f'kind: unknown learner {kind!r}')


def _both_classes(y):
    return y.any() and (~y).any()


def _disjoint(names, i, j):
    (o1, a1), (o2, a2) = names[i].split('|'), names[j].split('|')
    return o1 != o2 and a1 != a2


def neno_training_rows(data, pair_index):
    """Training rows of NENO for a test pair: other objects and other areas only."""
    names = list(data['pair_names'])
    ok_pairs = [i for i in range(len(names)) if _disjoint(names, i, pair_index)]
    return (data['split'] == 0) & np.isin(data['pair'], ok_pairs)


def training_tasks(data, pair_index=None):
    """Pairs whose training split holds both classes; for a NENO test pair, only those
    sharing neither its object nor its area (``pair_index=None``: all of them)."""
    names = list(data['pair_names'])
    out = []
    for q in range(len(names)):
        if pair_index is not None and not _disjoint(names, q, pair_index):
            continue
        if _both_classes(data['y'][(data['pair'] == q) & (data['split'] == 0)]):
            out.append(q)
    return out


class TaskModels:
    """Single SVMs (Eq. 7.2) of each pair's training split, fitted once per C and cached.

    An independent-SVM model (Table 7.2 "indep.") of any set of training tasks is a
    selection of these, so the inner cross-validation and the NENO runs share them.
    """

    def __init__(self, data, columns, max_iter):
        self.data, self.columns, self.max_iter = data, columns, max_iter
        self._cache = {}

    def get(self, pair, C):
        if (pair, C) not in self._cache:
            rows = (self.data['pair'] == pair) & (self.data['split'] == 0)
            self._cache[pair, C] = make_learner('seso', self.max_iter, C=C).fit(
                self.data['X'][rows][:, self.columns], self.data['y'][rows])
        return self._cache[pair, C]

    def independent(self, tasks, C):
        """The fitted :class:`IndependentSVMs` of ``tasks`` (pair indices) at cost C."""
        est = make_learner('indep', self.max_iter, C=C)
        est.tasks_ = np.asarray(tasks)
        est.models_ = [self.get(q, C) for q in tasks]
        return est


def inner_neno_C(data, tasks, models, grid=None):
    """Choose the SVM cost C by an inner NENO cross-validation over training tasks only.

    Each training task ``v`` in turn is held out; the single SVMs of the other
    training tasks that share neither ``v``'s object nor its area vote
    (Sec. 7.4.3) on ``v``'s *training* split, as NENO does on a test split.  The
    C of the grid with the best mean AUC over the held-out tasks wins (ties go
    to the smaller C).  No test split is read.  Without any held-out task that
    has such voters the fixed ``HYPER['C']`` is returned.

    Parameters
    ----------
    data : dict from :func:`placing_node.dataset.load_dataset`
    tasks : list of int, the training tasks (pair indices), e.g. :func:`training_tasks`
    models : TaskModels
    grid : sequence of float, candidate C values (default ``HYPER['C_grid']``)

    Returns
    -------
    C : float;  mean_auc : dict {C: mean inner AUC}
    """
    grid = HYPER['C_grid'] if grid is None else grid
    names = list(data['pair_names'])
    X = data['X'][:, models.columns]
    mean_auc = {}
    for C in grid:
        aucs = []
        for v in tasks:
            voters = [q for q in tasks if _disjoint(names, q, v)]
            if not voters:
                continue
            rows = (data['pair'] == v) & (data['split'] == 0)
            s = vote(np.column_stack([models.get(q, C).decision_function(X[rows]) for q in voters]))
            aucs.append(auc(s, data['y'][rows]))
        mean_auc[C] = float(np.mean(aucs)) if aucs else np.nan
    if all(np.isnan(v) for v in mean_auc.values()):
        return HYPER['C'], mean_auc  # no held-out task has a disjoint voter: the fixed C
    best = max(grid, key=lambda c: (np.nan_to_num(mean_auc[c], nan=-1.0), -c))
    return best, mean_auc


def fit_neno(kind, data, pair_index, columns, max_iter, C=None, models=None, **overrides):
    """A NENO learner of a test pair; ``models`` (TaskModels) lets 'indep' reuse cached SVMs
    (only without ``overrides``, which go to :func:`make_learner`)."""
    rows = neno_training_rows(data, pair_index)
    X, y, tasks = data['X'][rows][:, columns], data['y'][rows], data['pair'][rows]
    if kind == 'joint':
        return make_learner(kind, max_iter, C=C, **overrides).fit(X, y)
    good = training_tasks(data, pair_index)
    if kind == 'indep' and models is not None and not overrides:
        return models.independent(good, HYPER['C'] if C is None else C)
    m = np.isin(tasks, good)
    return make_learner(kind, max_iter, C=C, **overrides).fit(X[m], y[m], tasks[m])


def choose_neno_C(data, pair_index, models):
    """C of a NENO test pair by :func:`inner_neno_C` on its training tasks."""
    return inner_neno_C(data, training_tasks(data, pair_index), models)


def baseline_scores(data, pair_index, rows, rng):
    o, a = data['pair_names'][pair_index].split('|')
    obj_cloud, area_cloud = data[f'cloud_{o}'], data[f'cloud_{a}']
    rot, trans = data['rotations'][rows], data['translations'][rows]
    up = catalog.build_object(o).up
    return {'flat-up': flat_upright_scores(obj_cloud, area_cloud, rot, trans, up=up),
            'lowest': lowest_point_scores(obj_cloud, rot, trans)}


def run(data, seed, pairs=None, max_iter=3000, ablation=True, log=print):
    """Per-pair metrics of every method and the NENO cost chosen for each pair.

    Returns
    -------
    results : {method: {pair_name: {metric: value}}}
    chosen : {pair_name: {'C', 'inner_auc', and the shared-sparsity solver's 'n_iter',
        'converged', 'residual'}}
    """
    rng = np.random.default_rng(seed)
    names = list(data['pair_names'])
    pairs = range(len(names)) if pairs is None else pairs
    results = {}
    chosen = {}

    def put(method, name, m):
        results.setdefault(method, {})[name] = m

    all_cols = np.arange(data['X'].shape[1])
    models = TaskModels(data, all_cols, max_iter)
    for p in pairs:
        t0 = time.time()
        name = names[p]
        test = (data['pair'] == p) & (data['split'] == 1)
        Xt, yt = data['X'][test], data['y'][test]
        if not yt.any():
            log(f'{name}: no positive in the test split, skipped')
            continue
        # chance: averaged over 100 random rankings
        ch = [evaluate(chance_scores(len(yt), rng), yt, rng) for _ in range(100)]
        put('chance', name, {k: float(np.nanmean([c[k] for c in ch])) for k in METRICS})
        for method, s in baseline_scores(data, p, test, rng).items():
            put(method, name, evaluate(s, yt, rng))
        train = (data['pair'] == p) & (data['split'] == 0)
        if _both_classes(data['y'][train]):
            groups = dict(GROUPS, all=slice(None)) if ablation else {'all': slice(None)}
            for gname, cols in groups.items():
                cols = all_cols[cols]
                model = make_learner('seso', max_iter).fit(data['X'][train][:, cols], data['y'][train])
                put('SESO' if gname == 'all' else f'SESO-{gname}', name,
                    evaluate(model.decision_function(Xt[:, cols]), yt, rng))
        C, inner = choose_neno_C(data, p, models)
        chosen[name] = {'C': C, 'inner_auc': {str(k): v for k, v in inner.items()}}
        for kind in ('joint', 'indep', 'shared'):
            # the joint SVM keeps the fixed C: it is one model on pooled data, not the
            # lambda -> 0 limit of Eq. 7.3 that the independent SVMs are
            model = fit_neno(kind, data, p, all_cols, max_iter, C=None if kind == 'joint' else C,
                             models=models)
            put(f'NENO-{kind}', name, evaluate(model.decision_function(Xt), yt, rng))
            if kind == 'shared':
                chosen[name].update(n_iter=model.n_iter_, **model.solver_info_)
        row = ' '.join(f'{m}={results[m][name]["R0"]:.1f}/{results[m][name]["AUC"]:.2f}'
                       for m in results if name in results[m])
        log(f'{name} ({yt.sum()} of {len(yt)} positive, {time.time() - t0:.0f} s, C={C:g}): {row}')
    return results, chosen


def average(per_pair, keep=None):
    vals = [v for k, v in per_pair.items() if keep is None or keep(k)]
    if not vals:
        return {k: np.nan for k in METRICS}
    return {k: float(np.nanmean([v[k] for v in vals])) for k in METRICS}


def markdown_tables(results, data):
    lines = []
    order = [m for m in ('chance', 'flat-up', 'lowest', 'SESO', 'NENO-joint', 'NENO-indep', 'NENO-shared')
             if m in results]
    lines.append('### Table 7.1 analogue: features, SESO\n')
    lines.append('| features | R0 | P@5 | AUC | pairs |')
    lines.append('|---|---|---|---|---|')
    for m, label in (('chance', 'chance'), ('SESO-contact', 'contact'), ('SESO-caging', 'caging'),
                     ('SESO-histogram', 'histogram'), ('SESO', 'all')):
        if m in results:
            a = average(results[m])
            lines.append(f'| {label} | {a["R0"]:.1f} | {a["P@5"]:.2f} | {a["AUC"]:.2f} | {len(results[m])} |')
    for title, index in (('object', 0), ('area', 1)):
        keys = sorted({k.split('|')[index] for k in results['chance']})
        lines.append(f'\n### Table 7.2 analogue: per {title} (R0 / P@5 / AUC)\n')
        lines.append('| method | ' + ' | '.join(keys) + ' | average |')
        lines.append('|---' * (len(keys) + 2) + '|')
        for m in order:
            cells = []
            for key in keys:
                a = average(results[m], keep=lambda k: k.split('|')[index] == key)
                cells.append(f'{a["R0"]:.1f} / {a["P@5"]:.2f} / {a["AUC"]:.2f}')
            a = average(results[m])
            lines.append(f'| {m} | ' + ' | '.join(cells) + f' | {a["R0"]:.1f} / {a["P@5"]:.2f} / {a["AUC"]:.2f} |')
    return '\n'.join(lines) + '\n'


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/dataset.npz', help='data set from build_dataset')
    parser.add_argument('--seed', type=int, default=0, help='seed of tie-breaking and chance rankings')
    parser.add_argument('--quick', action='store_true', help='6 pairs, 500 solver iterations, no ablation')
    parser.add_argument('--max-iter', type=int, default=3000)
    parser.add_argument('--out', default='out/placing/learning.json', help='per-pair results (JSON)')
    parser.add_argument('--markdown', default=None, help='write the tables to this Markdown file')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data)
    prepare_output(parser, '--out', args.out)
    prepare_output(parser, '--markdown', args.markdown)
    data = load_dataset(args.data)
    pairs = [0, 4, 8, 16, 18, 23] if args.quick else None
    with fit_tally() as fits:  # one line for the fits that stop at max_iter, not a warning each
        results, chosen = run(data, args.seed, pairs=pairs, max_iter=500 if args.quick else args.max_iter,
                              ablation=not args.quick)
    with open(args.out, 'w') as f:
        json.dump({'hyperparameters': HYPER, 'seed': args.seed, 'results': results, 'neno_C': chosen},
                  f, indent=1)
    tables = markdown_tables(results, data)
    print(tables)
    print(fits.summary())
    if args.markdown:
        with open(args.markdown, 'w') as f:
            f.write(tables)


if __name__ == '__main__':
    main()
