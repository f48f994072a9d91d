import numpy as np
import pytest

from ilcrf_node.crp import crp_log_prior, normalise_log, sample_log
from ilcrf_node.ilcrf import _HumanState
from ilcrf_node.physics import HumanCandidates


def test_crp_prior_weights_match_eq_4_6():
    counts = np.array([3, 1, 0])
    w = np.exp(crp_log_prior(counts, alpha=2.0, n_aux=4))
    denom = 5 + 4 - 1 + 2.0  # N + m - 1 + alpha with N = 5 (4 others and the item)
    assert np.allclose(w[:3], [3 / denom, 1 / denom, 0.0])
    assert np.allclose(w[3:], 0.5 / denom)
    # normalised: existing tables n_k / (N - 1 + alpha), a new one alpha / (N - 1 + alpha)
    p = w / w.sum()
    assert np.allclose(p[:2], [3 / 6.0, 1 / 6.0]) and p[3:].sum() == pytest.approx(2 / 6.0)


def test_crp_prior_checks_inputs():
    with pytest.raises(ValueError, match='alpha'):
        crp_log_prior([1], alpha=0.0, n_aux=1)
    with pytest.raises(ValueError, match='n_aux'):
        crp_log_prior([1], alpha=1.0, n_aux=0)
    with pytest.raises(ValueError, match='counts'):
        crp_log_prior([-1], alpha=1.0, n_aux=1)


def test_sample_log_follows_the_weights():
    rng = np.random.default_rng(0)
    logp = np.log([0.1, 0.6, 0.3])
    draws = np.bincount([sample_log(rng, logp) for _ in range(20000)], minlength=3) / 20000
    assert np.allclose(draws, [0.1, 0.6, 0.3], atol=0.015)
    assert np.allclose(normalise_log(logp + 100), [0.1, 0.6, 0.3])
    with pytest.raises(ValueError, match='logp'):
        sample_log(rng, np.full(3, -np.inf))


def _flat_humans(n):
    z = np.zeros(n)
    return HumanCandidates(np.zeros(n, dtype=np.int64), np.zeros((n, 2)), z, z, np.zeros((n, 3)))


def test_posterior_table_counts_follow_the_chinese_restaurant_process():
    """With a flat likelihood, z is a draw from the CRP: E[#tables] = sum alpha/(alpha+i)."""
    n_obj, alpha = 6, 1.5
    L = np.zeros((n_obj, 50))
    rng = np.random.default_rng(1)
    state = _HumanState('dp', n_obj, _flat_humans(50), alpha, 3, 0, rng)
    tables, first_pair_shared = [], []
    for sweep in range(6000):
        state.sample_z(L, rng)
        assert state.counts.sum() == n_obj and np.all(state.counts > 0)
        assert np.array_equal(np.bincount(state.z, minlength=len(state.h)), state.counts)
        if sweep >= 100:
            tables.append(len(state.h))
            first_pair_shared.append(state.z[0] == state.z[1])
    expected = sum(alpha / (alpha + i) for i in range(n_obj))
    assert np.mean(tables) == pytest.approx(expected, abs=0.1)
    # two given items share a table with probability 1 / (1 + alpha)
    assert np.mean(first_pair_shared) == pytest.approx(1 / (1 + alpha), abs=0.03)


def test_likelihood_pulls_objects_to_the_same_human():
    n_obj = 4
    L = np.full((n_obj, 10), -50.0)
    L[:, 7] = 0.0  # every object is explained only by candidate 7
    rng = np.random.default_rng(2)
    state = _HumanState('dp', n_obj, _flat_humans(10), 1.0, 3, 0, rng)
    for _ in range(30):
        state.sample_z(L, rng)
        state.sample_h(L, rng)
    assert np.all(state.h[state.z] == 7)


def test_fixed_and_per_object_modes():
    rng = np.random.default_rng(3)
    fixed = _HumanState('fixed', 5, _flat_humans(10), 1.0, 3, 3, rng)
    fixed.sample_z(np.zeros((5, 10)), rng)
    assert len(fixed.h) == 3 and fixed.z.max() < 3
    nsh = _HumanState('per_object', 5, _flat_humans(10), 1.0, 3, 3, rng)
    nsh.sample_z(np.zeros((5, 10)), rng)
    assert np.array_equal(nsh.z, np.arange(5)) and len(nsh.h) == 5
