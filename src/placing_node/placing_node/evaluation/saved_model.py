"""Score a saved placing model on the test splits of a data set, as the node ranks with it.

Each pair's test split (Sec. 7.5.1) is ranked twice: by the model's own task model of
that pair (what ``placing_node`` does for a pair it was trained on, ``known_pair_model``:
the SESO case of Table 7.3, here with the shared-sparsity weights of Eq. 7.3) and by the
vote of all its tasks (what it does for any other pair). Metrics are those of Sec. 7.5.4
(R0, P@5, AUC), ties broken at random by ``--seed``, averaged over the pairs with a test
positive. The model must not have seen the test splits: the shipped model was trained on
the training splits of ``build_dataset --seed 0 --per-split 900``.

    python -m placing_node.evaluation.saved_model --data out/placing/ds900.npz \
        --model src/placing_node/models/placing_model.npz
"""

import argparse
import json

import numpy as np

from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset, require_model
from placing_node.metrics import evaluate
from placing_node.ranking import PlacementModel, shipped_model_path


def score_pairs(data, model, seed):
    """Per-pair metrics of the pair's own task model and of the vote.

    Returns
    -------
    {'own': {pair: {metric: value}}, 'vote': {pair: {metric: value}}}
    """
    rng = np.random.default_rng(seed)
    out = {'own': {}, 'vote': {}}
    for p, name in enumerate(map(str, data['pair_names'])):
        test = (data['pair'] == p) & (data['split'] == 1)
        X, y = data['X'][test], data['y'][test]
        own = model.task_model(name)
        if not y.any() or own is None:
            continue
        out['own'][name] = evaluate(own.score(X), y, rng)
        out['vote'][name] = evaluate(model.score(X), y, rng)
    return out


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/ds900.npz')
    parser.add_argument('--model', default=shipped_model_path(), help='default: the shipped model')
    parser.add_argument('--seed', type=int, default=0, help='tie-breaking')
    parser.add_argument('--out', default='out/placing/saved_model.json')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data, recipe='--seed 0 --per-split 900')
    require_model(parser, args.model)
    prepare_output(parser, '--out', args.out)
    results = score_pairs(load_dataset(args.data), PlacementModel.load(args.model), args.seed)
    with open(args.out, 'w') as f:
        json.dump({'model': args.model, 'data': args.data, 'seed': args.seed, 'results': results}, f, indent=1)
    print('| ranked by | pairs | mean R0 | median R0 | P@5 | AUC |')
    print('|---|---|---|---|---|---|')
    for kind, label in (('own', "the pair's own task model"), ('vote', 'the vote of all tasks')):
        rows = results[kind].values()
        r0 = [r['R0'] for r in rows]
        print(f'| {label} | {len(r0)} | {np.mean(r0):.1f} | {np.median(r0):.1f} | '
              f"{np.mean([r['P@5'] for r in rows]):.2f} | {np.nanmean([r['AUC'] for r in rows]):.2f} |")


if __name__ == '__main__':
    main()
