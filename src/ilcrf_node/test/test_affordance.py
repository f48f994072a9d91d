import numpy as np
import pytest

from ilcrf_node.affordance import (AffordancePrior, fit_affordance, inverse_a1, log_affordance,
                                   relative_features, sample_affordance, wrap_angle)
from scipy import stats
from scipy.integrate import quad
from scipy.special import i0, i1

TRUE = np.array([np.log(0.7), 0.25, 0.6, 4.0, np.pi - 0.2, 8.0, -0.3, 0.1])


def test_map_recovers_known_parameters_from_samples():
    d, r, o, v = sample_affordance(TRUE, 20000, random_state=0)
    theta = fit_affordance(d, r, o, v, prior=AffordancePrior(symmetry=0.0))
    assert theta[0] == pytest.approx(TRUE[0], abs=0.01)
    assert theta[1] == pytest.approx(TRUE[1], rel=0.03)
    assert wrap_angle(theta[2] - TRUE[2]) == pytest.approx(0.0, abs=0.03)
    assert theta[3] == pytest.approx(TRUE[3], rel=0.08)
    assert wrap_angle(theta[4] - TRUE[4]) == pytest.approx(0.0, abs=0.02)
    assert theta[5] == pytest.approx(TRUE[5], rel=0.08)
    assert theta[6] == pytest.approx(TRUE[6], abs=0.005)
    assert theta[7] == pytest.approx(TRUE[7], rel=0.03)


def test_no_data_gives_the_broad_prior():
    prior = AffordancePrior()
    theta = fit_affordance([], [], [], [], prior=prior)
    assert np.allclose(theta, prior.broad_theta())
    assert theta[3] == 0.0 and theta[5] == 0.0  # uniform angles


def test_symmetry_prior_pulls_the_relative_angle_to_the_midline():
    d, r, o, v = sample_affordance(TRUE, 5000, random_state=1)
    free = fit_affordance(d, r, o, v, prior=AffordancePrior(symmetry=0.0))
    half = fit_affordance(d, r, o, v, prior=AffordancePrior(symmetry=0.5))
    full = fit_affordance(d, r, o, v, prior=AffordancePrior(symmetry=1.0))
    assert abs(half[2]) < abs(free[2])
    assert abs(full[2]) == pytest.approx(0.0, abs=1e-9)
    # mirror-symmetric affordance: psi(r) == psi(-r)
    a = log_affordance(full, 1.0, 0.4, 0.3, 0.0)
    b = log_affordance(full, 1.0, -0.4, -0.3, 0.0)
    assert a == pytest.approx(b)


def test_few_samples_shrink_toward_the_prior():
    d, r, o, v = sample_affordance(TRUE, 3, random_state=2)
    weak = fit_affordance(d, r, o, v, prior=AffordancePrior(angle_pseudo_count=1e-3,
                                                            variance_pseudo_count=1e-3))
    strong = fit_affordance(d, r, o, v, prior=AffordancePrior(angle_pseudo_count=5.0,
                                                              variance_pseudo_count=5.0))
    assert strong[3] < weak[3] and strong[5] < weak[5]
    assert abs(strong[1] - 1.0) < abs(weak[1] - 1.0)  # prior sigma_d is 1


def test_affordance_is_the_product_of_the_four_densities():
    theta = TRUE
    d, r, o, v = 0.9, 0.3, 2.5, -0.25
    expected = (stats.lognorm.logpdf(d, s=theta[1], scale=np.exp(theta[0]))
                + stats.vonmises.logpdf(r, theta[3], loc=theta[2])
                + stats.vonmises.logpdf(o, theta[5], loc=theta[4])
                + stats.norm.logpdf(v, loc=theta[6], scale=theta[7]))
    assert log_affordance(theta, d, r, o, v) == pytest.approx(expected, rel=1e-9)
    # broadcasting over affordances and candidates
    many = log_affordance(np.stack([theta, theta]), np.full((2,), d), r, o, v)
    assert many.shape == (2,) and np.allclose(many, expected)
    dist = quad(lambda x: np.exp(stats.lognorm.logpdf(x, s=theta[1], scale=np.exp(theta[0]))),
                0, 20)[0]
    assert dist == pytest.approx(1.0, abs=1e-6)


def test_inverse_a1_inverts_the_bessel_ratio():
    for kappa in (0.5, 2.0, 10.0):
        rbar = i1(kappa) / i0(kappa)
        assert inverse_a1(rbar) == pytest.approx(kappa, rel=0.02)


def test_relative_features_geometry():
    d, r, o, v = relative_features(np.array([0.0, 1.0, 0.8]), 0.0,
                                   np.array([0.0, 0.0, 1.0]), np.pi / 2)
    assert d == pytest.approx(1.0) and r == pytest.approx(0.0)
    assert o == pytest.approx(-np.pi / 2) and v == pytest.approx(-0.2)


def test_fit_checks_its_inputs():
    with pytest.raises(ValueError, match='r: expected'):
        fit_affordance([1.0, 2.0], [0.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match='d: expected positive'):
        fit_affordance([-1.0], [0.0], [0.0], [0.0])
    with pytest.raises(ValueError, match='weights'):
        fit_affordance([1.0], [0.0], [0.0], [0.0], weights=[-1.0])
    with pytest.raises(ValueError, match='finite'):
        fit_affordance([1.0], [np.nan], [0.0], [0.0])
    with pytest.raises(ValueError, match='symmetry'):
        AffordancePrior(symmetry=2.0)
    with pytest.raises(ValueError, match='theta'):
        sample_affordance(np.zeros(3), 10)
