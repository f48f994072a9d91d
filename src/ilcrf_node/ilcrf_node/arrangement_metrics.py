"""Location and height difference to labelled arrangements (Sec. 5.2, as in [54])."""

from __future__ import annotations

import numpy as np


def placement_errors(pred_classes, pred_positions, truth):
    """Per-class location and height difference of predicted placements.

    Each predicted object is compared with the nearest labelled object of its
    class; the differences of the instances of a class are averaged, so that
    every object type weighs the same (the thesis averages "over different
    object types across all test rooms").

    Parameters
    ----------
    pred_classes : sequence of str, length n
    pred_positions : (n, 3) float64, metres
    truth : Arrangement
        The labelled arrangement.

    Returns
    -------
    dict
        ``{class: (location difference m, height difference m)}`` for every
        predicted class that the labelled arrangement contains.
    """
    pred_positions = np.asarray(pred_positions, dtype=np.float64).reshape(-1, 3)
    if len(pred_classes) != len(pred_positions):
        raise ValueError(f'pred_positions: expected ({len(pred_classes)}, 3) metres, '
                         f'got {pred_positions.shape}')
    truth_cls = np.array(truth.classes)
    out = {}
    for name in sorted(set(pred_classes)):
        ref = truth.positions[truth_cls == name]
        if len(ref) == 0:
            continue
        mine = pred_positions[np.array(pred_classes) == name]
        dist = np.linalg.norm(mine[:, None] - ref[None], axis=-1)
        nearest = np.argmin(dist, axis=1)
        loc = dist[np.arange(len(mine)), nearest]
        height = np.abs(mine[:, 2] - ref[nearest, 2])
        out[name] = (float(loc.mean()), float(height.mean()))
    return out
