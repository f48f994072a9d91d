"""The three heuristic baselines of thesis Sec. 7.5.3 (no training data).

* chance: a random ranking of the (collision-free) candidates;
* flat-surface-upright: candidates in the object's pre-defined upright
  orientation resting on a detected flat horizontal patch come first (the
  rest in random order, as when no flat surface is found);
* lowest placing point: the lower the object's lowest point, the better.
"""

import numpy as np
from scipy.spatial import cKDTree

from placing_node.clouds import check_cloud, check_poses


def chance_scores(n, rng):
    """Random scores (n,) in [0, 1) drawn from ``rng`` (numpy.random.Generator), n >= 0."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f'n: expected an int >= 0 candidates, got {n!r}')
    return rng.random(n)


def flat_points(area_points, radius=0.02, max_tilt_deg=10.0, max_rms=0.003):
    """Mask of the area points on flat horizontal patches.

    A point is flat when the plane fitted to its neighbours within ``radius``
    (at least 5 of them) tilts by at most ``max_tilt_deg`` from horizontal
    and its points lie within ``max_rms`` of it (root mean square).

    Parameters
    ----------
    area_points : (n_a, 3) float, metres, z up
    radius : float, metres
    max_tilt_deg : float, degrees
    max_rms : float, metres

    Returns
    -------
    (n_a,) bool
    """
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
    up : (3,) float, unit vector, the object's pre-defined upright axis, object frame
    max_tilt_deg : float, degrees, largest tilt of ``up`` from vertical counted as upright
    support_band : float, metres, depth below the object's lowest point searched for support

    Returns
    -------
    (n,) float, 1.0 or 0.0
    """
    object_points = check_cloud(object_points, 'object_points')
    rotations, translations = check_poses(rotations, translations)
    up = np.asarray(up, dtype=float)
    if up.shape != (3,) or not np.all(np.isfinite(up)) or abs(np.linalg.norm(up) - 1.0) > 1e-6:
        raise ValueError(f'up: expected a (3,) unit vector, got {up!r}')
    flat = flat_points(area_points)
    up_z = rotations[:, 2, :] @ up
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
    """Minus the height of each placed object's lowest point.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, object frame
    rotations : (n, 3, 3);  translations : (n, 3) metres

    Returns
    -------
    (n,) float, metres (higher is better)
    """
    object_points = check_cloud(object_points, 'object_points')
    rotations, translations = check_poses(rotations, translations)
    z = np.einsum('nj,pj->np', rotations[:, 2, :], object_points) + translations[:, 2:3]
    return -z.min(axis=1)
