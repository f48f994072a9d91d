"""R0, P@5, AUC (Sec. 7.5.4) and the heuristic baselines (Sec. 7.5.3)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from placing_node.baselines import chance_scores, flat_points, flat_upright_scores, lowest_point_scores
from placing_node.metrics import auc, evaluate, precision_at, r0


def test_metrics_by_hand():
    rng = np.random.default_rng(0)
    scores = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    labels = np.array([0, 0, 1, 0, 1, 1], bool)
    assert r0(scores, labels, rng) == 3.0
    assert precision_at(scores, labels, rng, 5) == pytest.approx(2 / 5)
    # positives at ranks (ascending) 1, 2, 4 among 6: (1 + 2 + 4 - 6) / 9
    assert auc(scores, labels) == pytest.approx(1 / 9)
    assert auc(-scores, labels) == pytest.approx(8 / 9)
    assert auc(np.zeros(6), labels) == pytest.approx(0.5)  # ties count half
    assert np.isnan(r0(scores, np.zeros(6, bool), rng)) and np.isnan(auc(scores, np.ones(6, bool)))
    assert set(evaluate(scores, labels, rng)) == {'R0', 'P@5', 'AUC'}


def test_ties_are_broken_at_random_but_reproducibly():
    labels = np.array([0, 0, 0, 1], bool)
    ranks = [r0(np.zeros(4), labels, np.random.default_rng(s)) for s in range(40)]
    assert len(set(ranks)) > 1 and np.mean(ranks) == pytest.approx(2.5, abs=0.6)
    assert r0(np.zeros(4), labels, np.random.default_rng(3)) == r0(np.zeros(4), labels, np.random.default_rng(3))


def test_metrics_reject_bad_input():
    with pytest.raises(ValueError, match='scores'):
        auc(np.zeros(3), np.zeros(4, bool))
    with pytest.raises(ValueError, match='NaN'):
        auc(np.array([np.nan, 1.0]), np.array([True, False]))


def _plane():
    g = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])


def _box(half=0.03):
    g = np.linspace(-half, half, 7)
    xx, yy, zz = np.meshgrid(g, g, g)
    pts = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    return pts[np.abs(pts).max(axis=1) > half - 1e-9]


def test_flat_points_find_the_plane_but_not_a_ridge():
    plane = _plane()
    ridge = np.column_stack([np.linspace(-0.1, 0.1, 40), np.zeros(40), 0.05 + 0.02 * np.abs(np.sin(np.arange(40)))])
    flat = flat_points(np.concatenate([plane, ridge]))
    assert flat[:len(plane)][np.abs(plane[:, :2]).max(axis=1) < 0.15].all()
    assert not flat[len(plane):].any()


def test_flat_upright_prefers_upright_on_the_plane():
    box, plane = _box(), _plane()
    rot = np.stack([np.eye(3), Rotation.from_euler('x', np.pi / 2).as_matrix(), np.eye(3)])
    trans = np.array([[0.0, 0.0, 0.031], [0.0, 0.0, 0.031], [0.5, 0.5, 0.031]])  # the last one off the plane
    np.testing.assert_array_equal(flat_upright_scores(box, plane, rot, trans), [1.0, 0.0, 0.0])


def test_lowest_point_and_chance():
    box = _box()
    rot = np.repeat(np.eye(3)[None], 3, axis=0)
    trans = np.array([[0, 0, 0.2], [0, 0, 0.1], [0, 0, 0.3]])
    assert np.argmax(lowest_point_scores(box, rot, trans)) == 1
    np.testing.assert_array_equal(chance_scores(5, np.random.default_rng(1)), chance_scores(5, np.random.default_rng(1)))
