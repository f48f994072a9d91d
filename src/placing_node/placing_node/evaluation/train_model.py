"""Train the model shipped with placing_node: the shared-sparsity SVM (Eq. 7.3)
on the training splits of every object-area pair, one task per pair, with the
cost C chosen by the inner NENO cross-validation of
:func:`placing_node.evaluation.learning.inner_neno_C` over those tasks.

    python -m placing_node.evaluation.train_model --data out/placing/dataset.npz \
        --out src/placing_node/models/placing_model.npz
"""

import argparse

import numpy as np

from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset
from placing_node.evaluation.learning import TaskModels, inner_neno_C, make_learner, training_tasks
from placing_node.ranking import PlacementModel
from placing_node.svm import fit_tally


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/dataset.npz')
    parser.add_argument('--seed', type=int, default=0, help='unused: the solver is deterministic')
    parser.add_argument('--quick', action='store_true', help='500 solver iterations')
    parser.add_argument('--max-iter', type=int, default=3000)
    parser.add_argument('--out', default='out/placing/placing_model.npz')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data)
    prepare_output(parser, '--out', args.out)
    data = load_dataset(args.data)
    max_iter = 500 if args.quick else args.max_iter
    train = data['split'] == 0
    X, y, tasks = data['X'][train], data['y'][train], data['pair'][train]
    good = training_tasks(data)
    with fit_tally() as fits:  # one line for the fits that stop at max_iter, not a warning each
        C, inner = inner_neno_C(data, good, TaskModels(data, np.arange(X.shape[1]), max_iter))
        m = np.isin(tasks, good)
        est = make_learner('shared', max_iter, C=C).fit(X[m], y[m], tasks[m])
    print('inner NENO cross-validation, mean AUC by C: '
          + ', '.join(f'{c:g}: {a:.3f}' for c, a in inner.items()) + f' -> C = {C:g}')
    names = [str(data['pair_names'][t]) for t in est.tasks_]
    model = PlacementModel.from_estimator(est, tasks=names)
    model.save(args.out)
    info = est.solver_info_
    print(f'{len(names)} task models ({m.sum()} placements, {est.n_iter_} FISTA iterations, converged '
          f'{info["converged"]}, relative proximal-gradient residual {info["residual"] / info["residual0"]:.2g}) '
          f'-> {args.out}')
    print(fits.summary())


if __name__ == '__main__':
    main()
