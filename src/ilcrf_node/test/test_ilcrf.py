import numpy as np
import pytest

from ilcrf_node.errors import ArrangementError
from ilcrf_node.ilcrf import ILCRF, neighbourhood_mode
from ilcrf_node.scene_data import Arrangement, Room, SceneParts
from toy_rooms import desk_room, desk_training_rooms


@pytest.fixture(scope='module')
def rooms():
    return desk_training_rooms(n_rooms=4, n_arr=2, seed=0)


@pytest.fixture(scope='module')
def model(rooms):
    return ILCRF(n_train_iter=40, random_state=0).fit(rooms)


def test_learns_sitting_humans_at_the_chair(model, rooms):
    scenes, states = model._train_state_
    lib = model._library()
    geo = model.prepare(rooms[0].room)
    chair = desk_room('x', desk_xy=(2.0, 3.4), desk_yaw=-np.pi / 2)[2]
    h = states[0].h
    assert np.any(lib.kind[geo.humans.pose_type[h]] == 1)
    assert np.min(np.linalg.norm(geo.humans.xy[h] - chair, axis=1)) < 0.3
    mon = model.classes_.index('monitor')
    # monitor about 0.4-0.9 m from the torso, facing the human (mu_o ~ pi)
    assert 0.3 < np.exp(model.theta_[mon, 0]) < 1.0
    assert abs(np.angle(np.exp(1j * (model.theta_[mon, 4] - np.pi)))) < 0.3


def test_monitor_goes_on_the_desk_facing_the_chair(model):
    room, desk, chair, chair_yaw = desk_room('test', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)
    res = model.arrange(room, ['monitor'], random_state=1)
    pos = res.positions[0]
    assert pos[2] == pytest.approx(0.74, abs=0.01)
    assert abs(pos[0] - desk[0]) < 0.6 and abs(pos[1] - desk[1]) < 0.35
    to_chair = np.arctan2(*(chair - pos[:2])[::-1])
    assert abs(np.angle(np.exp(1j * (res.yaws[0] - to_chair)))) < np.pi / 4
    assert res.probabilities.shape == (1, len(res.candidate_positions))
    assert res.probabilities.sum() == pytest.approx(1.0)
    assert res.human_weights.sum() == pytest.approx(1.0)


def test_sampler_is_deterministic_by_seed(model):
    room = desk_room('test', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)[0]
    a = model.arrange(room, ['monitor', 'keyboard'], random_state=5, n_iter=12)
    b = model.arrange(room, ['monitor', 'keyboard'], random_state=5, n_iter=12)
    c = model.arrange(room, ['monitor', 'keyboard'], random_state=6, n_iter=12)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.probabilities,
                                                                       b.probabilities)
    assert not np.array_equal(a.probabilities, c.probabilities)


def test_learning_is_deterministic_by_seed(rooms):
    a = ILCRF(n_train_iter=5, random_state=3).fit(rooms[:2])
    b = ILCRF(n_train_iter=5, random_state=3).fit(rooms[:2])
    assert np.array_equal(a.theta_, b.theta_)


def test_bad_input_is_refused_clearly(model):
    room = desk_room('test')[0]
    with pytest.raises(ArrangementError, match="unknown object type.*'vase'"):
        model.arrange(room, ['monitor', 'vase'])
    with pytest.raises(ArrangementError, match='nothing to place'):
        model.arrange(room, [])
    empty = Room('empty', 'office', np.array([[0, 0], [4, 4]]),
                 SceneParts([], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)))
    with pytest.raises(ArrangementError, match='empty room'):
        model.arrange(empty, ['monitor'])
    tiny = Room('tiny', 'office', np.array([[0, 0], [0.3, 0.3]]),
                SceneParts(['tableTop'], [[0.15, 0.15, 0.7]], [[0.2, 0.2, 0.04]], [0.0]))
    with pytest.raises(ArrangementError, match='no collision-free|no location'):
        model.arrange(tiny, ['monitor'])
    with pytest.raises(RuntimeError, match='not fitted'):
        ILCRF().arrange(room, ['monitor'])


def test_hyperparameters_are_checked(rooms):
    with pytest.raises(ValueError, match='human_mode'):
        ILCRF(human_mode='many').fit(rooms)
    with pytest.raises(ValueError, match='alpha_h'):
        ILCRF(alpha_h=0).fit(rooms)
    with pytest.raises(ValueError, match='burn_in'):
        ILCRF(burn_in=50, n_test_iter=40).fit(rooms)
    with pytest.raises(ValueError, match='use_object_edges'):
        ILCRF(human_mode='none', use_object_edges=False).fit(rooms)
    with pytest.raises(TypeError, match='LabelledRoom'):
        ILCRF().fit([desk_room()[0]])


def test_existing_objects_are_context(model):
    room, desk, chair, _ = desk_room('test', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)
    existing = Arrangement(['monitor', 'vase'], np.array([[2.0, 0.45, 0.74], [1.0, 1.0, 0.0]]),
                           np.array([np.pi / 2, 0.0]))
    res = model.arrange(room, ['keyboard'], existing=existing, random_state=2)
    assert res.positions[0, 2] == pytest.approx(0.74, abs=0.01)
    assert np.linalg.norm(res.positions[0, :2] - [2.0, 0.8]) < 0.5


def test_save_and_load_roundtrip(model, tmp_path):
    model.save(tmp_path / 'm.npz')
    again = ILCRF.load(tmp_path / 'm.npz')
    assert again.classes_ == model.classes_ and np.array_equal(again.theta_, model.theta_)
    room = desk_room('test', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)[0]
    a = model.arrange(room, ['mouse'], random_state=0, n_iter=12)
    b = again.arrange(room, ['mouse'], random_state=0, n_iter=12)
    assert np.array_equal(a.positions, b.positions)


def test_variants_run(rooms):
    room = desk_room('test', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)[0]
    for kwargs in ({'human_mode': 'none'}, {'use_object_edges': False},
                   {'shared_affordance': True}, {'human_mode': 'per_object'},
                   {'human_mode': 'fixed', 'n_humans': 2}):
        m = ILCRF(n_train_iter=5, n_test_iter=8, burn_in=2, random_state=0, **kwargs).fit(rooms)
        res = m.arrange(room, ['monitor', 'keyboard'], random_state=0)
        assert res.positions.shape == (2, 3)
        if m.human_mode == 'none':
            assert len(res.humans) == 0
        if kwargs.get('shared_affordance'):
            assert m.theta_.shape == (1, 8)


def test_neighbourhood_mode_picks_the_densest_cluster():
    pos = np.array([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [3, 0, 0.]])
    counts = np.array([[3, 3, 3, 5]])
    best, score = neighbourhood_mode(pos, counts, radius=0.15)
    assert np.allclose(best[0], [0.1, 0, 0]) and score[0] == pytest.approx(9 / 14)


def test_affordance_topics_are_shared_by_similar_types():
    from ilcrf_node.affordance import sample_affordance
    from ilcrf_node.ilcrf import _TopicState
    near = np.array([np.log(0.5), 0.2, 0.0, 4.0, np.pi, 6.0, -0.2, 0.05])
    far = np.array([np.log(2.5), 0.2, 0.0, 1.0, 0.0, 0.5, -1.0, 0.1])
    parts = [sample_affordance(t, 150, random_state=k)
             for k, t in enumerate((near, near, far, near))]
    feats = tuple(np.concatenate([p[i] for p in parts]) for i in range(4))
    cls = np.repeat(np.arange(4), 150)
    rng = np.random.default_rng(0)
    topics = _TopicState(4, rng)
    model = ILCRF(alpha_psi=1.0)
    for _ in range(10):
        topics.sample(feats, cls, model, rng)
    assert topics.omega[0] == topics.omega[1] == topics.omega[3] != topics.omega[2]
    assert topics.n_topics == 2


def test_fit_with_topics_records_them(rooms):
    m = ILCRF(n_train_iter=4, affordance_topics=True, random_state=0).fit(rooms[:2])
    assert m.class_topic_.shape == (len(m.classes_),)
    assert len(m.trace_['n_topics']) == 4 and m.theta_.shape == (len(m.classes_), 8)
