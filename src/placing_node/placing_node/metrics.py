"""Ranking metrics of thesis Sec. 7.5.4: R0, P@5 and AUC."""

import numpy as np
from scipy.stats import rankdata


def _check(scores, labels):
    scores = np.asarray(scores, dtype=float)
    labels = np.asarray(labels, dtype=bool)
    if scores.ndim != 1 or labels.shape != scores.shape:
        raise ValueError(f'scores, labels: expected two (n,) arrays, got {scores.shape}, {labels.shape}')
    if not np.all(np.isfinite(scores)):
        raise ValueError('scores: contains NaN or infinite values')
    return scores, labels


def ranking(scores, rng):
    """Indices by decreasing score, ties broken at random by ``rng``."""
    return np.lexsort((rng.random(len(scores)), -np.asarray(scores, dtype=float)))


def r0(scores, labels, rng):
    """Rank (1-based) of the first valid placement; NaN if there is none."""
    scores, labels = _check(scores, labels)
    if not labels.any():
        return np.nan
    return float(np.argmax(labels[ranking(scores, rng)]) + 1)


def precision_at(scores, labels, rng, k=5):
    """Fraction of valid placements among the top ``k``."""
    scores, labels = _check(scores, labels)
    return float(labels[ranking(scores, rng)[:k]].mean())


def auc(scores, labels):
    """Area under the ROC curve (Mann-Whitney, ties counted half); NaN without both classes."""
    scores, labels = _check(scores, labels)
    n_pos, n_neg = labels.sum(), (~labels).sum()
    if n_pos == 0 or n_neg == 0:
        return np.nan
    ranks = rankdata(scores)
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def evaluate(scores, labels, rng):
    """Dict with R0, P@5 and AUC of one test set."""
    return {'R0': r0(scores, labels, rng), 'P@5': precision_at(scores, labels, rng, 5),
            'AUC': auc(scores, labels)}
