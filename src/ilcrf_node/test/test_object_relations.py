import numpy as np
import pytest

from ilcrf_node.object_relations import ObjectRelations, relative_to
from ilcrf_node.scene_data import Arrangement


def _pairs(n=30, seed=0):
    """Keyboards 0.3 m in front of (along the monitor's facing) monitors; books anywhere."""
    rng = np.random.default_rng(seed)
    arrs = []
    for _ in range(n):
        yaw = rng.uniform(-np.pi, np.pi)
        mon = np.r_[rng.uniform(0, 4, 2), 0.75]
        kb = mon + 0.3 * np.array([np.cos(yaw), np.sin(yaw), 0]) + rng.normal(0, 0.02, 3)
        kb[2] = 0.75
        book = np.r_[rng.uniform(0, 4, 2), 0.0]
        arrs.append(Arrangement(['monitor', 'keyboard', 'book'], np.stack([mon, kb, book]),
                                np.array([yaw, yaw + rng.normal(0, 0.05), 0.0])))
    return arrs


def test_relative_to_frame():
    rel = relative_to(np.array([1.0, 1.0, 0.0]), np.array([[1.0, 0.0, 0.0]]), np.array([np.pi / 2]))
    assert np.allclose(rel, [[1.0, 0.0, 0.0]])


def test_learns_the_keyboard_offset_in_the_monitor_frame():
    rel = ObjectRelations().fit(_pairs(), ['book', 'keyboard', 'monitor'])
    kb, mon, book = 1, 2, 0
    assert rel.edge_[kb, mon] and rel.edge_[mon, kb]
    assert np.allclose(rel.mean_[kb, mon], [0.3, 0.0, 0.0], atol=0.02)
    assert rel.yaw_std_[kb, mon] < 0.15
    assert rel.location_spread()[kb, mon] < rel.location_spread()[book, mon]
    # the potential peaks at the learned offset
    pts = np.array([[1.3, 1.0, 0.75], [0.7, 1.0, 0.75]])
    total, best = rel.log_location(kb, pts, np.array([mon]), np.array([[1.0, 1.0, 0.75]]),
                                   np.array([0.0]))
    assert total[0] > total[1] + 10 and best.all()
    ori = rel.log_orientation(kb, np.array([0.0, np.pi]), np.array([mon]), np.array([0.0]))
    assert ori[0, 0] > ori[1, 0]


def test_cooccurrence_threshold_removes_rare_pairs():
    arrs = _pairs(10)
    arrs += [Arrangement(['monitor'], np.zeros((1, 3)), np.zeros(1))] * 30
    rel = ObjectRelations(min_cooccurrence=0.5).fit(arrs, ['book', 'keyboard', 'monitor'])
    assert not rel.edge_[2, 1] and rel.edge_[1, 2]
    with pytest.raises(ValueError, match='min_cooccurrence'):
        ObjectRelations(min_cooccurrence=0.0).fit(arrs, ['monitor'])


def test_roundtrip_arrays():
    rel = ObjectRelations().fit(_pairs(), ['book', 'keyboard', 'monitor'])
    again = ObjectRelations.from_arrays(rel.classes_, rel.to_arrays())
    assert np.array_equal(again.edge_, rel.edge_) and np.allclose(again.inv_cov_, rel.inv_cov_)
