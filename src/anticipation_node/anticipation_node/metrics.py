"""Labelling metrics of Sec. 6.3: micro P/R@1, macro F1@1 and Pre@3."""
from __future__ import annotations

import numpy as np

__all__ = ["labeling_metrics"]


def labeling_metrics(true, prob, n_classes=None, random_state=0) -> dict:
    """Metrics of per-frame anticipations.

    Parameters
    ----------
    true : (n,) int, true labels
    prob : (n, c) float, anticipated label distributions (or scores)
    n_classes : int or None
    random_state : int or None
        Ties in ``prob`` are broken at random (seeded), not by class index, so that a
        distribution with fewer than three non-zero labels does not get the frequent
        low-index classes for free in Pre@3.

    Returns
    -------
    dict with ``micro_pr1`` (= accuracy of the top-1 label; micro precision equals micro
    recall when every frame gets one label), ``macro_f1`` (F1 per class averaged over the
    classes that occur in ``true`` or in the predictions), ``pre3`` (true label among the three
    highest), all in percent.
    """
    true = np.asarray(true, dtype=np.int64)
    prob = np.asarray(prob, dtype=np.float64)
    if prob.ndim != 2 or len(prob) != len(true) or len(true) == 0:
        raise ValueError(f"true, prob: expected (n,) and (n, c) with n > 0, got {true.shape}, "
                         f"{prob.shape}")
    c = n_classes or prob.shape[1]
    rng = np.random.default_rng(random_state)
    jitter = rng.random(prob.shape) * 1e-9 * (np.abs(prob).max() + 1.0)
    ranked = np.argsort(-(prob + jitter), axis=1)
    top1 = ranked[:, 0]
    top3 = ranked[:, :3]
    f1 = []
    for k in range(c):
        tp = np.sum((top1 == k) & (true == k))
        fp = np.sum((top1 == k) & (true != k))
        fn = np.sum((top1 != k) & (true == k))
        if tp + fp + fn == 0:
            continue
        f1.append(2 * tp / (2 * tp + fp + fn))
    return {"micro_pr1": 100.0 * np.mean(top1 == true),
            "macro_f1": 100.0 * float(np.mean(f1)),
            "pre3": 100.0 * np.mean(np.any(top3 == true[:, None], axis=1))}
