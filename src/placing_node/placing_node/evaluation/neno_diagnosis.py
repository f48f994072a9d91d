"""Why NENO fails on our data: diagnostics for a DEVELOPMENT data set (thesis Sec. 7.5.2, 7.5.5).

Run it on a data set built with another seed than the one the tables are
scored on; it reads test splits, so it must never be pointed at those.

* ``rules``: for each test pair, the fraction of its NENO training positives
  whose own orientation (the up axis, or the spoon's long axis, along world z;
  :mod:`placing_node.preferences`) the test pair's preference rule accepts.
  Low values mean the training positives teach orientations the test pair
  rejects.
* ``transfer``: independent SVMs (Eq. 7.2, one per training task, voting)
  trained on the stability label, and on the thesis's label (stable and
  preferred), scored by AUC against stability, against preference among the
  stable placements, and against the label.
* ``regimes`` (``--regimes``): the single SVMs of ``transfer`` voting under
  five training regimes for each test pair -- its own task (SESO), the same
  object in other areas, other objects in the same area, every other task,
  and NENO -- scored on the pairs every regime can score: whether it is the
  new object, the new area or both that stops stability and the label from
  carrying over (single SVMs at C = 0.01 and 0.1).
* ``options``: NENO learners with one option changed at a time (C, class
  weights, per-task feature scaling), scored by R0, P@5, AUC and the AUCs
  against the stability and the preference labels alone.
* ``groups`` (``--groups``): NENO voting of independent SVMs on one feature
  group at a time (Sec. 7.4.1: contact, caging, histogram), as the features
  are and with the caging heights and gaps divided by the placed object's
  extent (:func:`extent_normalised_caging`): which features carry over to a
  new object in a new area.

    python -m placing_node.evaluation.neno_diagnosis --data out/placing/dev300_seed1.npz
"""

import argparse
import json

import numpy as np

from placing_node import catalog
from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset
from placing_node.evaluation.learning import TaskModels, _disjoint, fit_neno, neno_training_rows, training_tasks
from placing_node.features import CAGING, GROUPS
from placing_node.metrics import auc, evaluate
from placing_node.preferences import _rule
from placing_node.svm import LinearSVM, fit_tally, vote

OPTIONS = [('indep', {}, False), ('joint', {}, False), ('shared', {}, False),
           ('indep', {'C': 0.001}, False), ('indep', {'C': 0.1}, False), ('indep', {'C': 1.0}, False),
           ('indep', {'class_weight': None}, False), ('shared', {'C': 1.0}, False),
           ('indep', {}, True), ('joint', {}, True), ('shared', {}, True)]


def _auc_or_nan(scores, labels):
    return auc(scores, labels) if labels.any() and (~labels).any() else np.nan


def rule_agreement(data):
    """{pair name: fraction of its NENO training positives its own rule accepts}."""
    names = list(data['pair_names'])
    axes = {}
    for name in names:
        o = name.split('|')[0]
        m = catalog.build_object(o)
        axes[o] = {'up': np.asarray(m.up, float), 'long': np.asarray(m.long, float)}
    out = {}
    for p, name in enumerate(names):
        axis_name, test = _rule(*name.split('|'))
        rows = neno_training_rows(data, p) & data['y']
        ok = [test(data['rotations'][rows & (data['pair'] == q)][:, 2, :] @ axes[names[q].split('|')[0]][axis_name])
              for q in np.unique(data['pair'][rows])]
        out[name] = float(np.concatenate(ok).mean()) if ok else np.nan
    return out


REGIMES = {
    'SESO (own task)': lambda names, q, p: q == p,
    'same object, other areas': lambda names, q, p: (
        names[q].split('|')[0] == names[p].split('|')[0] and q != p),
    'other objects, same area': lambda names, q, p: (
        names[q].split('|')[1] == names[p].split('|')[1] and q != p),
    'every other task': lambda names, q, p: q != p,
    'NENO': _disjoint,
}


def _single_svms(data, label, C):
    """{pair: LinearSVM on its training split for ``label``} for pairs with both classes."""
    models = {}
    for q in range(len(data['pair_names'])):
        tr = (data['pair'] == q) & (data['split'] == 0)
        if data[label][tr].any() and (~data[label][tr]).any():
            models[q] = LinearSVM(C=C).fit(data['X'][tr], data[label][tr])
    return models


def transfer(data, C=0.01):
    """Mean AUCs of NENO voting over single SVMs trained on each label; {label: {target: AUC}}."""
    names = list(data['pair_names'])
    out = {}
    for label in ('stable', 'y'):
        models = _single_svms(data, label, C)
        res = {'stable': [], 'preferred among stable': [], 'y': []}
        for p in range(len(names)):
            te = (data['pair'] == p) & (data['split'] == 1)
            voters = [q for q in models if _disjoint(names, q, p)]
            s = vote(np.column_stack([models[q].decision_function(data['X'][te]) for q in voters]))
            st, pr = data['stable'][te], data['preferred'][te]
            res['stable'].append(_auc_or_nan(s, st))
            res['preferred among stable'].append(_auc_or_nan(s[st], pr[st]))
            res['y'].append(_auc_or_nan(s, data['y'][te]))
        out[label] = {k: float(np.nanmean(v)) for k, v in res.items()}
    return out


def regimes(data, C=0.01):
    """NENO-style voting of single SVMs under each training regime of ``REGIMES``.

    For every test pair with a test positive and a voter in every regime, the
    SVMs trained on the stability label are scored by AUC against stability,
    and those trained on the thesis's label (stable and preferred) by R0, P@5
    and AUC against it.

    Returns
    -------
    dict: 'pairs' (names of the scored pairs) and 'rows', one dict per regime
    with the mean 'AUC stable (stability-trained)', 'R0', 'P@5', 'AUC'.
    """
    names = list(data['pair_names'])
    models = {label: _single_svms(data, label, C) for label in ('stable', 'y')}
    scored = [p for p in range(len(names))
              if data['y'][(data['pair'] == p) & (data['split'] == 1)].any()
              and all(any(rule(names, q, p) for q in models[label])
                      for rule in REGIMES.values() for label in models)]
    rows = []
    for regime, rule in REGIMES.items():
        res = []
        for p in scored:
            te = (data['pair'] == p) & (data['split'] == 1)
            X = data['X'][te]
            s = {label: vote(np.column_stack([m.decision_function(X) for q, m in ms.items()
                                              if rule(names, q, p)]))
                 for label, ms in models.items()}
            e = evaluate(s['y'], data['y'][te], np.random.default_rng(0))
            e['AUC stable (stability-trained)'] = _auc_or_nan(s['stable'], data['stable'][te])
            res.append(e)
        rows.append({'regime': regime, 'C': C,
                     **{k: float(np.nanmean([r[k] for r in res])) for k in res[0]}})
    return {'pairs': [names[p] for p in scored], 'rows': rows}


def per_task_standardised(data):
    """A copy of ``data`` whose features are standardised within each pair and split."""
    X = data['X'].copy()
    for p in np.unique(data['pair']):
        for sp in (0, 1):
            m = (data['pair'] == p) & (data['split'] == sp)
            if m.any():
                sd = X[m].std(axis=0)
                X[m] = (X[m] - X[m].mean(axis=0)) / np.where(sd > 1e-12, sd, 1.0)
    return dict(data, X=X)


def extent_normalised_caging(data):
    """A copy of ``data`` whose caging heights and gaps are in units of the object's extent.

    The 9 zone heights (columns 12-20, metres above the cage bottom) are divided
    by the placed object's height and the 12 gaps of Eq. 7.1 (columns 21-32,
    metres, 3 levels x 4 sides -x, +x, -y, +y) by its width along the gap's
    axis; the relative-height histogram (33-48) is already relative.  The
    extent is that of the object's cloud under each placement's rotation.
    """
    X = data['X'].copy()
    if X.shape[1] != 145:
        raise ValueError(f'X: expected the 145 features of the default settings, got {X.shape[1]}')
    extent = np.empty((len(X), 3))
    for p, name in enumerate(data['pair_names']):
        rows = np.nonzero(data['pair'] == p)[0]
        placed = np.einsum('nij,pj->npi', data['rotations'][rows], data[f"cloud_{name.split('|')[0]}"])
        extent[rows] = np.maximum(placed.max(axis=1) - placed.min(axis=1), 1e-3)
    c0 = CAGING.start
    X[:, c0:c0 + 9] /= np.maximum(extent[:, 2:3], 0.005)
    gaps = X[:, c0 + 9:c0 + 21].reshape(-1, 3, 4)
    gaps[:, :, :2] /= extent[:, None, 0:1]
    gaps[:, :, 2:] /= extent[:, None, 1:2]
    X[:, c0 + 9:c0 + 21] = gaps.reshape(-1, 12)
    return dict(data, X=X)


def feature_groups(data, C=0.1, max_iter=3000, log=print):
    """Mean NENO metrics of independent SVMs with voting on each feature group.

    Returns
    -------
    list of dict: 'features', 'caging' ('as is' or 'extent-normalised'), R0, P@5,
    AUC and 'AUC stable' (the AUC of the same scores against stability alone)
    """
    cols = np.arange(data['X'].shape[1])
    groups = {'all': cols, **{k: cols[v] for k, v in GROUPS.items()}}
    rows = []
    for caging, d in (('as is', data), ('extent-normalised', extent_normalised_caging(data))):
        for gname, g in groups.items():
            if caging != 'as is' and gname not in ('all', 'caging'):
                continue
            models = TaskModels(d, g, max_iter)
            res = []
            for p in range(len(d['pair_names'])):
                te = (d['pair'] == p) & (d['split'] == 1)
                if not d['y'][te].any():
                    continue
                s = vote(np.column_stack([models.get(q, C).decision_function(d['X'][te][:, g])
                                          for q in training_tasks(d, p)]))
                e = evaluate(s, d['y'][te], np.random.default_rng(0))
                e['AUC stable'] = _auc_or_nan(s, d['stable'][te])
                res.append(e)
            rows.append({'features': gname, 'caging': caging, 'C': C,
                         **{k: float(np.nanmean([r[k] for r in res])) for k in res[0]}})
            log(json.dumps(rows[-1]))
    return rows


def options(data, option_list=OPTIONS, max_iter=3000, log=print):
    """Mean NENO metrics of each (kind, overrides, per-task scaling) option."""
    rows = []
    cols = np.arange(data['X'].shape[1])
    scaled = None
    for kind, over, per_task in option_list:
        if per_task and scaled is None:
            scaled = per_task_standardised(data)
        d = scaled if per_task else data
        res = []
        for p in range(len(d['pair_names'])):
            te = (d['pair'] == p) & (d['split'] == 1)
            if not d['y'][te].any():
                continue
            model = fit_neno(kind, d, p, cols, max_iter, **over)
            s = model.decision_function(d['X'][te])
            e = evaluate(s, d['y'][te], np.random.default_rng(0))
            e['AUC stable'] = _auc_or_nan(s, d['stable'][te])
            e['AUC preferred'] = _auc_or_nan(s, d['preferred'][te])
            res.append(e)
        mean = {k: float(np.nanmean([r[k] for r in res])) for k in res[0]}
        rows.append({'kind': kind, **over, 'per_task_scaling': per_task, **mean})
        log(json.dumps(rows[-1]))
    return rows


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', required=True, help='a DEVELOPMENT data set from build_dataset')
    parser.add_argument('--seed', type=int, default=0, help='unused: tie-breaking uses seed 0')
    parser.add_argument('--quick', action='store_true',
                        help='rules and transfer only; with --groups or --lambda-grid, 300 solver iterations')
    parser.add_argument('--max-iter', type=int, default=3000)
    parser.add_argument('--out', default='out/placing/neno_diagnosis.json')
    parser.add_argument('--lambda-grid', nargs='+', type=float, default=None, metavar='L',
                        help='only: NENO shared sparsity at C = 1 for every (lambda_S, lambda_B) in L x L '
                             '(how learning.HYPER\'s lambdas were chosen: L = 0.01 0.1 1)')
    parser.add_argument('--groups', action='store_true',
                        help='only: NENO independent SVMs (C = 0.1) on each feature group, and with '
                             'extent-normalised caging features')
    parser.add_argument('--regimes', action='store_true',
                        help='only: single SVMs (C = 0.01 and 0.1) voting under five training regimes (SESO to NENO)')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data, recipe='--seed 1 --per-split 300')
    prepare_output(parser, '--out', args.out)
    with fit_tally() as fits:  # one line for the fits that stop at max_iter, not a warning each
        diagnose(load_dataset(args.data), args)
    print(fits.summary())


def diagnose(data, args):
    """The diagnosis ``args`` (of :func:`main`) ask for, on the development data set ``data``;
    prints its rows and writes ``args.out``."""
    if args.regimes:
        out = {}
        for C in (0.01, 0.1):
            out[str(C)] = regimes(data, C)
            for row in out[str(C)]['rows']:
                print(json.dumps(row))
        with open(args.out, 'w') as f:
            json.dump({'regimes': out}, f, indent=1)
        return
    if args.quick:
        args.max_iter = min(args.max_iter, 300)
    if args.groups:
        with open(args.out, 'w') as f:
            json.dump({'groups': feature_groups(data, max_iter=args.max_iter)}, f, indent=1)
        return
    if args.lambda_grid:
        grid = [('shared', {'C': 1.0, 'lambda_s': ls, 'lambda_b': lb}, False)
                for ls in args.lambda_grid for lb in args.lambda_grid]
        with open(args.out, 'w') as f:
            json.dump({'lambda_grid': options(data, grid, max_iter=args.max_iter)}, f, indent=1)
        return
    rules = rule_agreement(data)
    flat = [v for k, v in rules.items() if k.endswith('|flat')]
    other = [v for k, v in rules.items() if not k.endswith('|flat')]
    for k, v in rules.items():
        print(f'{k:32s} NENO training positives accepted by the test rule: {100 * v:5.1f} %')
    print(f'flat-surface pairs {100 * np.mean(flat):.1f} %, others {100 * np.mean(other):.1f} %')
    tr = transfer(data)
    print(json.dumps(tr))
    out = {'rules': rules, 'transfer': tr}
    if not args.quick:
        out['options'] = options(data, max_iter=args.max_iter)
    with open(args.out, 'w') as f:
        json.dump(out, f, indent=1)


if __name__ == '__main__':
    main()
