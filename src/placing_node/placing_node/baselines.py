"""The three heuristic baselines of thesis Sec. 7.5.3 (no training data).

* chance: a random ranking of the (collision-free) candidates;
* flat-surface-upright: candidates in the object's pre-defined upright
  orientation resting on a detected flat horizontal patch come first (the
  rest in random order, as when no flat surface is found);
* lowest placing point: the lower the object's lowest point, the better.
"""

import numpy as np
from scipy.spatial import cKDTree

from placing_node.clouds import check_cloud


def chance_scores(n, rng):
    """Random scores (n,)."""
    return rng.random(n)


def flat_points(area_points, radius=0.02, max_tilt_deg=10.0, max_rms=0.003):
    """Mask (n_a,) of area points on flat horizontal patches (local plane fit within ``radius`` m)."""
    area_points = check_cloud(area_points, 'area_points')
    tree = cKDTree(area_points)
    flat = np.zeros(len(area_points), bool)
    for i, nb in enumerate(tree.query_ball_point(area_points, radius)):
        if len(nb) < 5:
            continue
        q = area_points[nb] - area_points[nb].mean(axis=0)
        w, v = np.linalg.eigh(q.T @ q / len(nb))
        flat[i] = abs(v[2, 0]) >= np.cos(np.deg2rad(max_tilt_deg)) and np.sqrt(max(w[0], 0)) <= max_rms
    return flat


def flat_upright_scores(object_points, area_points, rotations, translations, up=(0.0, 0.0, 1.0),
                        max_tilt_deg=15.0, support_band=0.015):
    """1 for upright candidates whose supporting area points are all on flat patches, else 0.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, object frame
    area_points : (n_a, 3) float, metres
    rotations : (n, 3, 3);  translations : (n, 3) metres
    up : (3,) the object's pre-defined upright axis, object frame
    """
    flat = flat_points(area_points)
    up_z = rotations[:, 2, :] @ np.asarray(up, dtype=float)
    upright = up_z >= np.cos(np.deg2rad(max_tilt_deg))
    placed = np.einsum('nij,pj->npi', rotations, object_points) + translations[:, None, :]
    lo, hi = placed.min(axis=1), placed.max(axis=1)
    score = np.zeros(len(rotations))
    for i in np.nonzero(upright)[0]:
        under = (np.all((area_points[:, :2] >= lo[i, :2]) & (area_points[:, :2] <= hi[i, :2]), axis=1)
                 & (area_points[:, 2] >= lo[i, 2] - support_band) & (area_points[:, 2] <= lo[i, 2] + 0.005))
        if under.sum() >= 5 and flat[under].mean() >= 0.9:
            score[i] = 1.0
    return score


def lowest_point_scores(object_points, rotations, translations):
    """Minus the height (m) of each placed object's lowest point."""
    z = np.einsum('nj,pj->np', rotations[:, 2, :], object_points) + translations[:, 2:3]
    return -z.min(axis=1)
