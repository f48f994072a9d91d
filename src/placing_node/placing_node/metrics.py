"""Ranking metrics of thesis Sec. 7.5.4: R0, P@5 and AUC.

Every function takes the scores of the candidates of one test set (higher is better) and their
labels (True: a valid placement, stable and in a preferred orientation); ties of R0 and P@5
are broken at random by a ``numpy.random.Generator``.
"""

import numpy as np
from scipy.stats import rankdata


def _check_scores(scores):
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 1 or len(scores) == 0:
        raise ValueError(f'scores: expected (n,) float with n >= 1, got shape {scores.shape}')
    if not np.all(np.isfinite(scores)):
        raise ValueError('scores: contains NaN or infinite values')
    return scores


def _check(scores, labels):
    scores = _check_scores(scores)
    raw = np.asarray(labels)
    if raw.shape != scores.shape:
        raise ValueError(f'scores, labels: expected two (n,) arrays, got {scores.shape}, {raw.shape}')
    # -1/1 labels cast to bool would count every negative as valid
    if raw.dtype != bool and not np.all((raw == 0) | (raw == 1)):
        raise ValueError(f'labels: expected bool or 0/1 (1: valid placement), got values '
                         f'{np.unique(raw)[:5].tolist()}')
    return scores, raw.astype(bool)


def ranking(scores, rng):
    """Indices (n,) of the candidates by decreasing score, ties broken at random by ``rng``.

    Parameters
    ----------
    scores : (n,) float, n >= 1, finite
    rng : numpy.random.Generator
    """
    scores = _check_scores(scores)
    return np.lexsort((rng.random(len(scores)), -scores))


def r0(scores, labels, rng):
    """Rank (1-based) of the first valid placement; NaN if there is none.

    Parameters
    ----------
    scores : (n,) float;  labels : (n,) bool;  rng : numpy.random.Generator (ties)

    Returns
    -------
    float, a rank in 1..n, or NaN
    """
    scores, labels = _check(scores, labels)
    if not labels.any():
        return np.nan
    return float(np.argmax(labels[ranking(scores, rng)]) + 1)


def precision_at(scores, labels, rng, k=5):
    """Fraction of valid placements among the top ``k`` (of all n when n < k).

    Parameters
    ----------
    scores : (n,) float;  labels : (n,) bool;  rng : numpy.random.Generator (ties)
    k : int >= 1

    Returns
    -------
    float in [0, 1]
    """
    scores, labels = _check(scores, labels)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f'k: expected an int >= 1, got {k!r}')
    return float(labels[ranking(scores, rng)[:k]].mean())


def auc(scores, labels):
    """Area under the ROC curve (Mann-Whitney, ties counted half); NaN without both classes.

    Parameters
    ----------
    scores : (n,) float;  labels : (n,) bool

    Returns
    -------
    float in [0, 1], or NaN
    """
    scores, labels = _check(scores, labels)
    n_pos, n_neg = labels.sum(), (~labels).sum()
    if n_pos == 0 or n_neg == 0:
        return np.nan
    ranks = rankdata(scores)
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def evaluate(scores, labels, rng):
    """R0, P@5 and AUC of one test set, as ``{'R0': float, 'P@5': float, 'AUC': float}``.

    ``scores`` (n,) float, ``labels`` (n,) bool, ``rng`` numpy.random.Generator (ties).
    """
    return {'R0': r0(scores, labels, rng), 'P@5': precision_at(scores, labels, rng, 5),
            'AUC': auc(scores, labels)}
