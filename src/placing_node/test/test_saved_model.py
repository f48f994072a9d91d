"""Scoring a saved model on the test splits, as the node ranks with it."""

import numpy as np

from placing_node.evaluation.saved_model import score_pairs
from placing_node.ranking import PlacementModel


def test_own_task_and_vote_are_scored_on_test_splits_only():
    rng = np.random.default_rng(0)
    n = 40
    X = rng.normal(size=(4 * n, 145))
    pair = np.repeat([0, 1], 2 * n)
    split = np.tile(np.repeat([0, 1], n), 2)
    y = np.where(pair == 0, X[:, 0] > 0, X[:, 1] > 0)
    data = {'X': X, 'y': y, 'pair': pair, 'split': split, 'pair_names': np.array(['a|x', 'b|y'])}
    coef = np.zeros((2, 145))
    coef[0, 0] = coef[1, 1] = 1.0     # each task's own rule
    model = PlacementModel(coef, [0.0, 0.0], ['a|x', 'b|y'])
    out = score_pairs(data, model, seed=0)
    assert set(out['own']) == {'a|x', 'b|y'}
    assert out['own']['a|x']['AUC'] == 1.0 and out['own']['a|x']['R0'] == 1.0
    assert out['vote']['a|x']['AUC'] < 1.0       # the other task's rule votes too
    data['split'][:] = 0                        # no test split: nothing scored
    assert score_pairs(data, model, seed=0) == {'own': {}, 'vote': {}}
