"""Learning experiments of thesis Sec. 7.5.5: analogues of Tables 7.1 and 7.2.

Every object-area pair has a training and a test split (Sec. 7.5.1).  For
each pair, models are scored on its test split:

* SESO: trained on the training split of the same pair;
* NENO: trained on the training splits of the pairs that share neither the
  test object nor the test area (one task per pair for the independent and
  shared-sparsity SVMs, all pooled for the joint SVM).

No hyperparameter is tuned on test splits: they are fixed below, chosen
before the test splits were scored.  Averages are over the pairs whose test
split holds at least one positive (R0 and AUC are undefined otherwise).

    python -m placing_node.evaluation.learning --data out/placing/dataset.npz --seed 0
"""

import argparse
import json
import os
import time

import numpy as np

from placing_node import catalog
from placing_node.baselines import chance_scores, flat_upright_scores, lowest_point_scores
from placing_node.dataset import load_dataset
from placing_node.features import GROUPS
from placing_node.metrics import evaluate
from placing_node.svm import IndependentSVMs, LinearSVM, SharedSparsitySVM

HYPER = {'C': 0.01, 'lambda_s': 0.1, 'lambda_b': 0.1, 'mu': 0.05, 'class_weight': 'balanced'}
METRICS = ('R0', 'P@5', 'AUC')


def make_learner(kind, max_iter):
    h = HYPER
    if kind in ('joint', 'seso'):
        return LinearSVM(C=h['C'], mu=h['mu'], class_weight=h['class_weight'], max_iter=max_iter)
    if kind == 'indep':
        return IndependentSVMs(C=h['C'], mu=h['mu'], class_weight=h['class_weight'], max_iter=max_iter)
    if kind == 'shared':
        return SharedSparsitySVM(C=h['C'], lambda_s=h['lambda_s'], lambda_b=h['lambda_b'], mu=h['mu'],
                                 class_weight=h['class_weight'], max_iter=max_iter)
    raise ValueError(f'kind: unknown learner {kind!r}')


def _both_classes(y):
    return y.any() and (~y).any()


def neno_training_rows(data, pair_index):
    """Training rows of NENO for a test pair: other objects and other areas only."""
    names = [n.split('|') for n in data['pair_names']]
    o, a = names[pair_index]
    ok_pairs = [i for i, (oo, aa) in enumerate(names) if oo != o and aa != a]
    return (data['split'] == 0) & np.isin(data['pair'], ok_pairs)


def fit_neno(kind, data, pair_index, columns, max_iter):
    rows = neno_training_rows(data, pair_index)
    X, y, tasks = data['X'][rows][:, columns], data['y'][rows], data['pair'][rows]
    if kind == 'joint':
        return make_learner(kind, max_iter).fit(X, y)
    good = [t for t in np.unique(tasks) if _both_classes(y[tasks == t])]
    m = np.isin(tasks, good)
    return make_learner(kind, max_iter).fit(X[m], y[m], tasks[m])


def baseline_scores(data, pair_index, rows, rng):
    o, a = data['pair_names'][pair_index].split('|')
    obj_cloud, area_cloud = data[f'cloud_{o}'], data[f'cloud_{a}']
    rot, trans = data['rotations'][rows], data['translations'][rows]
    up = catalog.build_object(o).up
    return {'flat-up': flat_upright_scores(obj_cloud, area_cloud, rot, trans, up=up),
            'lowest': lowest_point_scores(obj_cloud, rot, trans)}


def run(data, seed, pairs=None, max_iter=3000, ablation=True, log=print):
    """Per-pair metrics of every method; returns {method: {pair_name: {metric: value}}}."""
    rng = np.random.default_rng(seed)
    names = list(data['pair_names'])
    pairs = range(len(names)) if pairs is None else pairs
    results = {}

    def put(method, name, m):
        results.setdefault(method, {})[name] = m

    all_cols = np.arange(data['X'].shape[1])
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
        for kind in ('joint', 'indep', 'shared'):
            model = fit_neno(kind, data, p, all_cols, max_iter)
            put(f'NENO-{kind}', name, evaluate(model.decision_function(Xt), yt, rng))
        row = ' '.join(f'{m}={results[m][name]["R0"]:.1f}/{results[m][name]["AUC"]:.2f}'
                       for m in results if name in results[m])
        log(f'{name} ({yt.sum()} of {len(yt)} positive, {time.time() - t0:.0f} s): {row}')
    return results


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
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/dataset.npz', help='data set from build_dataset')
    parser.add_argument('--seed', type=int, default=0, help='seed of tie-breaking and chance rankings')
    parser.add_argument('--quick', action='store_true', help='6 pairs, 500 solver iterations, no ablation')
    parser.add_argument('--max-iter', type=int, default=3000)
    parser.add_argument('--out', default='out/placing/learning.json', help='per-pair results (JSON)')
    parser.add_argument('--markdown', default=None, help='write the tables to this Markdown file')
    args = parser.parse_args(argv)
    data = load_dataset(args.data)
    pairs = [0, 4, 8, 16, 18, 23] if args.quick else None
    results = run(data, args.seed, pairs=pairs, max_iter=500 if args.quick else args.max_iter,
                  ablation=not args.quick)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, 'w') as f:
        json.dump({'hyperparameters': HYPER, 'seed': args.seed, 'results': results}, f, indent=1)
    tables = markdown_tables(results, data)
    print(tables)
    if args.markdown:
        with open(args.markdown, 'w') as f:
            f.write(tables)


if __name__ == '__main__':
    main()
