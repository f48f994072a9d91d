"""Chinese-restaurant-process conditionals of the two Dirichlet processes (Eq. 4.6, 4.8).

Both DPs are sampled with auxiliary components (Neal's algorithm 8, cited as
[96]): an item joins an existing component k with prior weight
n_{-i,k} / (N + m - 1 + alpha), or one of m fresh components drawn from the base
distribution with weight (alpha / m) / (N + m - 1 + alpha), each weight then
multiplied by the item's likelihood under that component.
"""

from __future__ import annotations

import numpy as np


def crp_log_prior(counts, alpha, n_aux):
    """Log prior weights of Eq. 4.6 / 4.8 for existing and auxiliary components.

    Parameters
    ----------
    counts : (K,) int
        n_{-i,k}: members of each existing component, the item itself excluded.
    alpha : float > 0
        Concentration of the DP.
    n_aux : int >= 1
        m, the number of auxiliary components drawn from the base distribution.

    Returns
    -------
    (K + n_aux,) float64
        log n_{-i,k}/(N+m-1+alpha) for the K existing components (-inf for empty
        ones), then log (alpha/m)/(N+m-1+alpha) for each auxiliary component,
        where N - 1 = sum(counts).  The denominator is the one printed in
        Eq. 4.6; it is the same for every component and cancels when sampling.
    """
    counts = np.asarray(counts, dtype=np.float64)
    if counts.ndim != 1 or np.any(counts < 0):
        raise ValueError(f'counts: expected (K,) non-negative, got {counts.shape}')
    if not alpha > 0:
        raise ValueError(f'alpha: expected a positive concentration, got {alpha!r}')
    if not isinstance(n_aux, (int, np.integer)) or n_aux < 1:
        raise ValueError(f'n_aux: expected an int >= 1, got {n_aux!r}')
    # N + m - 1 + alpha with N - 1 = sum(counts) other items
    denom = counts.sum() + n_aux + alpha
    with np.errstate(divide='ignore'):
        existing = np.log(counts) - np.log(denom)
    aux = np.full(n_aux, np.log(alpha / n_aux) - np.log(denom))
    return np.concatenate([existing, aux])


def sample_log(rng, logp):
    """Draw an index with probability proportional to exp(logp)."""
    logp = np.asarray(logp, dtype=np.float64)
    top = np.max(logp)
    if not np.isfinite(top):
        raise ValueError('logp: every entry is -inf or NaN; nothing to sample')
    p = np.exp(logp - top)
    cdf = np.cumsum(p)
    return int(min(np.searchsorted(cdf, rng.random() * cdf[-1], side='right'), len(p) - 1))


def normalise_log(logp):
    """exp(logp) normalised to sum to one."""
    logp = np.asarray(logp, dtype=np.float64)
    p = np.exp(logp - np.max(logp))
    return p / p.sum()
