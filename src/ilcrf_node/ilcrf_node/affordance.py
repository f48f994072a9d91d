"""Object affordances psi^ho(x, y, h; Theta) (Eq. 3.1-3.5) and their MAP estimate (Sec. 4.2.2).

An affordance is the product of four terms of the object's placement relative
to a human configuration h (Fig. 3.2):

* d, the horizontal distance from the human's torso to the object: log-normal
  (Eq. 3.2);
* r, the angle of the object seen from the human, 0 straight ahead, positive to
  the human's left: von Mises (Eq. 3.3);
* o, the object's yaw minus the human's yaw (Eq. 3.4 writes |o(x) - o(h)|; we
  keep the signed, wrapped difference so that a learned mean can say "facing the
  human", mu_o = pi, or "facing the same way", mu_o = 0): von Mises;
* v, the object's height minus the height of the human's torso: normal (Eq. 3.5).

Parameters are rows ``Theta = [mu_d, sigma_d, mu_r, kappa_r, mu_o, kappa_o,
mu_v, sigma_v]`` (the order of Eq. 3.5), so a set of M affordances is an
``(M, 8)`` array and every function broadcasts over objects, humans and
affordances at once.

MAP estimation (Sec. 4.2.2) uses conjugate priors, so it is closed form:

* the log-distance and the height get a zero-mean normal prior on the mean
  with a weak precision (the "zero-mean Gaussian with large variance" of the
  text) and a weak inverse-gamma prior on the variance.  With no data the MAP
  estimate is that broad prior itself, which is the affordance of iteration 1
  in Fig. 4.3;
* the two angles get the conjugate von Mises prior with zero prior resultant and
  ``angle_pseudo_count`` pseudo-observations: a uniform prior on the mean that
  shrinks the concentration when data are few;
* the left-right symmetry prior (Sec. 3.3.3) adds every observation mirrored
  through the human's sagittal plane (r -> -r, o -> -o) with weight
  ``symmetry`` in [0, 1]; 1 makes every affordance exactly symmetric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import i0e

N_PARAMS = 8
PARAM_NAMES = ('mu_d', 'sigma_d', 'mu_r', 'kappa_r', 'mu_o', 'kappa_o', 'mu_v', 'sigma_v')
MU_D, SIGMA_D, MU_R, KAPPA_R, MU_O, KAPPA_O, MU_V, SIGMA_V = range(N_PARAMS)

#: Smallest standard deviation (log-metres for d, metres for v) a MAP estimate may take.
MIN_SIGMA = 0.02
#: Largest von Mises concentration a MAP estimate may take.
MAX_KAPPA = 200.0


def wrap_angle(a):
    """Wrap radians to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=np.float64), 2.0 * np.pi)


def relative_features(obj_pos, obj_yaw, human_ref, human_yaw):
    """The four quantities (d, r, o, v) of Eq. 3.2-3.5, broadcast over objects and humans.

    Parameters
    ----------
    obj_pos : (..., 3) float64, metres
    obj_yaw : (...) float64, radians
    human_ref : (..., 3) float64, metres
        World position of each human's torso joint.
    human_yaw : (...) float64, radians

    Returns
    -------
    d, r, o, v : float64 arrays of the broadcast shape
        Distance (metres, > 0), relative angle (rad), orientation difference (rad),
        height difference (metres).
    """
    obj_pos = np.asarray(obj_pos, dtype=np.float64)
    human_ref = np.asarray(human_ref, dtype=np.float64)
    dx = obj_pos[..., 0] - human_ref[..., 0]
    dy = obj_pos[..., 1] - human_ref[..., 1]
    d = np.maximum(np.hypot(dx, dy), 1e-3)
    r = wrap_angle(np.arctan2(dy, dx) - human_yaw)
    o = wrap_angle(np.asarray(obj_yaw) - human_yaw)
    v = obj_pos[..., 2] - human_ref[..., 2]
    return d, r, o, v


def _log_vonmises(x, mu, kappa):
    # log(exp(k cos(x - mu)) / (2 pi I0(k))) with I0 scaled for stability
    return kappa * (np.cos(x - mu) - 1.0) - np.log(2.0 * np.pi * i0e(kappa))


def log_location_terms(theta, d, r, v):
    """log(psi_dist psi_rel psi_vert): the location part of Eq. 3.1.

    Parameters
    ----------
    theta : (..., 8) float64
        Affordance parameters, broadcast against ``d``.
    d, r, v : float64 arrays
        From :func:`relative_features`.
    """
    return log_location_from(theta, location_features(d, r, v))


def location_features(d, r, v):
    """Precompute (ln d, cos r, sin r, v) once for many affordances (see log_location_from)."""
    return np.log(d), np.cos(r), np.sin(r), np.asarray(v, dtype=np.float64)


def log_location_from(theta, feats):
    """:func:`log_location_terms` from :func:`location_features` (no transcendental per theta)."""
    theta = np.asarray(theta, dtype=np.float64)
    log_d, cos_r, sin_r, v = feats
    mu_d, s_d = theta[..., MU_D], theta[..., SIGMA_D]
    mu_v, s_v = theta[..., MU_V], theta[..., SIGMA_V]
    mu_r, k_r = theta[..., MU_R], theta[..., KAPPA_R]
    dist = -0.5 * ((log_d - mu_d) / s_d) ** 2 - log_d - np.log(s_d * np.sqrt(2 * np.pi))
    # kappa (cos(r - mu) - 1) with cos(r - mu) = cos r cos mu + sin r sin mu
    rel = (k_r * np.cos(mu_r)) * cos_r + (k_r * np.sin(mu_r)) * sin_r - k_r \
        - np.log(2.0 * np.pi * i0e(k_r))
    vert = -0.5 * ((v - mu_v) / s_v) ** 2 - np.log(s_v * np.sqrt(2 * np.pi))
    return dist + rel + vert


def log_orientation_term(theta, o):
    """log psi_ori (Eq. 3.4), broadcast like :func:`log_location_terms`."""
    theta = np.asarray(theta, dtype=np.float64)
    return _log_vonmises(o, theta[..., MU_O], theta[..., KAPPA_O])


def log_affordance(theta, d, r, o, v):
    """log psi^ho = log(psi_dist psi_rel psi_ori psi_vert) (Eq. 3.1)."""
    return log_location_terms(theta, d, r, v) + log_orientation_term(theta, o)


@dataclass(frozen=True)
class AffordancePrior:
    """Hyperparameters of B_psi, the prior of Sec. 4.2.2 (see the module docstring).

    Attributes
    ----------
    mean_precision : float
        Pseudo-count of the zero prior mean of ln d and of v (small = large variance).
    sigma_d, sigma_v : float
        Prior scale of ln d (log-metres) and of v (metres), the affordance with no data.
    variance_pseudo_count : float
        n0, the strength of the inverse-gamma prior on the two variances.
    angle_pseudo_count : float
        Pseudo-observations with zero resultant on each angle.
    symmetry : float in [0, 1]
        Weight of the mirrored observations (left-right symmetry prior).
    """

    mean_precision: float = 0.01
    sigma_d: float = 1.0
    sigma_v: float = 1.0
    variance_pseudo_count: float = 0.2
    angle_pseudo_count: float = 0.5
    symmetry: float = 0.5

    def __post_init__(self):
        for name in ('mean_precision', 'sigma_d', 'sigma_v', 'variance_pseudo_count',
                     'angle_pseudo_count'):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f'{name}: expected a positive finite number, got {value!r}')
        if not 0.0 <= self.symmetry <= 1.0:
            raise ValueError(f'symmetry: expected a weight in [0, 1], got {self.symmetry!r}')

    def broad_theta(self):
        """(8,) float64: the MAP affordance with no observation (the prior's mode)."""
        return np.array([0.0, self.sigma_d, 0.0, 0.0, 0.0, 0.0, 0.0, self.sigma_v])


def _map_normal(x, w, prior_sigma, prior):
    """MAP mean and standard deviation of a weighted normal sample.

    The mean has a zero-mean normal prior worth ``mean_precision`` observations;
    the variance an inverse-gamma prior IG(n0/2 - 1, n0 sigma0^2 / 2) with
    n0 = ``variance_pseudo_count`` (improper, "non-informative", for n0 < 2),
    whose conditional mode is (n0 sigma0^2 + sum of squares) / (n0 + n): sigma0
    with no data, the sample spread with many.
    """
    k0 = prior.mean_precision
    n0 = prior.variance_pseudo_count
    n = w.sum()
    xbar = (w * x).sum() / n if n > 0 else 0.0
    ss = (w * (x - xbar) ** 2).sum()
    mu = n * xbar / (k0 + n)
    var = (n0 * prior_sigma ** 2 + ss + k0 * n * xbar ** 2 / (k0 + n)) / (n0 + n)
    return mu, max(np.sqrt(var), MIN_SIGMA)


def inverse_a1(rbar):
    """Concentration kappa with I1(kappa)/I0(kappa) = rbar (Best & Fisher approximation)."""
    rbar = float(np.clip(rbar, 0.0, 1.0 - 1e-9))
    if rbar < 0.53:
        kappa = 2 * rbar + rbar ** 3 + 5 * rbar ** 5 / 6
    elif rbar < 0.85:
        kappa = -0.4 + 1.39 * rbar + 0.43 / (1 - rbar)
    else:
        kappa = 1.0 / (rbar ** 3 - 4 * rbar ** 2 + 3 * rbar)
    return min(kappa, MAX_KAPPA)


def _map_vonmises(x, w, prior):
    """MAP (mu, kappa) of a weighted angle sample with the symmetry-augmented conjugate prior."""
    c = (w * np.cos(x)).sum()
    s = (w * np.sin(x)).sum()
    n = w.sum()
    # mirrored observations -x with weight symmetry: cos adds, sin cancels
    c_all = c * (1.0 + prior.symmetry)
    s_all = s * (1.0 - prior.symmetry)
    n_all = n * (1.0 + prior.symmetry) + prior.angle_pseudo_count
    resultant = np.hypot(c_all, s_all)
    mu = float(np.arctan2(s_all, c_all)) if resultant > 0 else 0.0
    return mu, inverse_a1(resultant / n_all)


def fit_affordance(d, r, o, v, weights=None, prior=AffordancePrior()):
    """MAP estimate of one affordance Theta from observed (d, r, o, v) (Sec. 4.2.2, Eq. 4.9).

    Parameters
    ----------
    d : (n,) float64, metres, > 0
    r, o : (n,) float64, radians
    v : (n,) float64, metres
    weights : (n,) float64, optional
        Non-negative observation weights (default all ones).
    prior : AffordancePrior

    Returns
    -------
    (8,) float64
        ``[mu_d, sigma_d, mu_r, kappa_r, mu_o, kappa_o, mu_v, sigma_v]``.
    """
    arrays = [np.asarray(a, dtype=np.float64).ravel() for a in (d, r, o, v)]
    n = arrays[0].size
    for name, a in zip(('d', 'r', 'o', 'v'), arrays):
        if a.size != n:
            raise ValueError(f'{name}: expected ({n},) like d, got ({a.size},)')
        if not np.all(np.isfinite(a)):
            raise ValueError(f'{name}: expected finite values, got NaN or inf')
    d, r, o, v = arrays
    if np.any(d <= 0):
        raise ValueError('d: expected positive distances in metres')
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64).ravel()
    if w.shape != (n,) or np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError(f'weights: expected ({n},) non-negative finite, got shape {w.shape}')
    mu_d, s_d = _map_normal(np.log(d), w, prior.sigma_d, prior)
    mu_v, s_v = _map_normal(v, w, prior.sigma_v, prior)
    mu_r, k_r = _map_vonmises(r, w, prior)
    mu_o, k_o = _map_vonmises(o, w, prior)
    return np.array([mu_d, s_d, mu_r, k_r, mu_o, k_o, mu_v, s_v])


def sample_affordance(theta, size, random_state=None):
    """Draw (d, r, o, v) from the four terms of one affordance (for tests and figures).

    Parameters
    ----------
    theta : (8,) float64
    size : int
    random_state : int or numpy.random.Generator

    Returns
    -------
    d, r, o, v : (size,) float64
    """
    theta = np.asarray(theta, dtype=np.float64)
    if theta.shape != (N_PARAMS,):
        raise ValueError(f'theta: expected ({N_PARAMS},), got {theta.shape}')
    rng = np.random.default_rng(random_state)
    d = np.exp(rng.normal(theta[MU_D], theta[SIGMA_D], size))
    r = wrap_angle(rng.vonmises(theta[MU_R], theta[KAPPA_R], size))
    o = wrap_angle(rng.vonmises(theta[MU_O], theta[KAPPA_O], size))
    v = rng.normal(theta[MU_V], theta[SIGMA_V], size)
    return d, r, o, v
