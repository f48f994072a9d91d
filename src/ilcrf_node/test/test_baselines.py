import numpy as np
import pytest

from ilcrf_node.arrangement_metrics import placement_errors
from ilcrf_node.baselines import (METHODS, ChanceArranger, HumanObjArranger,
                                  ObjectHeuristicArranger, make_method)
from ilcrf_node.errors import ArrangementError
from ilcrf_node.ilcrf import ILCRF
from ilcrf_node.scene_data import Arrangement
from toy_rooms import desk_room, desk_training_rooms

FAST = {'n_train_iter': 5, 'n_test_iter': 8, 'burn_in': 2, 'random_state': 0}


@pytest.fixture(scope='module')
def rooms():
    return desk_training_rooms(n_rooms=4, n_arr=2, seed=1)


def test_every_method_is_constructed():
    for name in METHODS:
        model = make_method(name, FAST, n_humans=3)
        if isinstance(model, ILCRF) and name == 'flcrf':
            assert model.human_mode == 'fixed' and model.n_humans == 3
    assert make_method('crf', FAST).human_mode == 'none'
    assert make_method('ilcrf_nsh', FAST).human_mode == 'per_object'
    with pytest.raises(ValueError, match='name'):
        make_method('best', FAST)


def test_chance_is_uniform_and_seeded(rooms):
    room = desk_room('t')[0]
    model = ChanceArranger(FAST).fit(rooms)
    a = model.arrange(room, ['monitor'] * 200, random_state=3)
    b = model.arrange(room, ['monitor'] * 200, random_state=3)
    assert np.array_equal(a.positions, b.positions)
    assert np.allclose(a.probabilities.sum(axis=1), 1.0)
    assert np.unique(a.positions, axis=0).shape[0] > 100  # spread over the room


def test_obj_places_the_keyboard_relative_to_the_monitor(rooms):
    room, desk, chair, _ = desk_room('t', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)
    model = ObjectHeuristicArranger(geometry=FAST).fit(rooms)
    mon = np.array([[2.0, 0.45, 0.74]])
    existing = Arrangement(['monitor'], mon, np.array([np.pi / 2]))
    res = model.arrange(room, ['keyboard'], existing=existing, random_state=0)
    assert np.linalg.norm(res.positions[0] - [2.0, 0.8, 0.74]) < 0.35
    # sequential: without any placed object the first one is random
    res = model.arrange(room, ['keyboard', 'mouse'], random_state=0)
    assert res.positions.shape == (2, 3)
    with pytest.raises(ArrangementError, match='unknown'):
        model.arrange(room, ['sofa'])


def test_human_obj_combines_both_distributions(rooms):
    room = desk_room('t', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)[0]
    human = make_method('ilcrf_h', FAST).fit(rooms)
    obj = ObjectHeuristicArranger(geometry=FAST).fit(rooms)
    combo = HumanObjArranger.from_models(human, obj)
    res = combo.arrange(room, ['monitor', 'keyboard'], random_state=0)
    ref = human.arrange(room, ['monitor', 'keyboard'], random_state=0)
    assert np.allclose(res.probabilities.sum(axis=1), 1.0)
    assert np.allclose(res.probabilities[0], 0.5 * ref.probabilities[0]
                       + 0.5 / len(ref.candidate_positions))  # nothing placed yet for Obj
    with pytest.raises(ValueError, match='use_object_edges'):
        HumanObjArranger.from_models(make_method('ilcrf', FAST), obj)
    with pytest.raises(ValueError, match='weight'):
        HumanObjArranger(weight=2.0).fit(rooms)


def test_placement_errors_nearest_instance_per_class():
    truth = Arrangement(['book', 'book', 'cup'], np.array([[0, 0, 0], [2, 0, 0.5], [5, 5, 1.0]]),
                        np.zeros(3))
    err = placement_errors(['book', 'cup', 'pen'], np.array([[2, 1, 0.5], [5, 5, 0.0],
                                                              [0, 0, 0]]), truth)
    assert set(err) == {'book', 'cup'}
    assert err['book'] == pytest.approx((1.0, 0.0)) and err['cup'] == pytest.approx((1.0, 1.0))
    with pytest.raises(ValueError, match='pred_positions'):
        placement_errors(['book'], np.zeros((2, 3)), truth)
