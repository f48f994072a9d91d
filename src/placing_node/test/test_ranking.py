"""Ranking one object in one area with a saved model."""

import numpy as np
import pytest

from placing_node.cloud_models import CloudStabilityChecker
from placing_node.clouds import PlacingInputError
from placing_node.ranking import PlacementModel, RankSettings, rank_placements
from placing_node.svm import IndependentSVMs, LinearSVM, SharedSparsitySVM


def _data(seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(200, 145)) * rng.uniform(0.1, 10, 145) + rng.normal(size=145)
    y = X[:, 0] / np.std(X[:, 0]) + 0.3 * rng.normal(size=200) > 0
    return X, y, np.repeat([0, 1], 100)


@pytest.mark.filterwarnings('ignore::placing_node.svm.ConvergenceWarning')  # 300 iterations on purpose: any fit converts
@pytest.mark.parametrize('kind', ['linear', 'indep', 'shared'])
def test_model_conversion_reproduces_the_estimator(kind, tmp_path):
    X, y, tasks = _data()
    if kind == 'linear':
        est = LinearSVM(C=0.1, max_iter=300).fit(X, y)
    elif kind == 'indep':
        est = IndependentSVMs(C=0.1, max_iter=300).fit(X, y, tasks)
    else:
        est = SharedSparsitySVM(C=0.1, max_iter=300).fit(X, y, tasks)
    model = PlacementModel.from_estimator(est)
    np.testing.assert_allclose(model.score(X), est.decision_function(X), rtol=1e-9, atol=1e-9)
    path = tmp_path / 'model.npz'
    model.save(path)
    again = PlacementModel.load(path)
    np.testing.assert_array_equal(again.score(X), model.score(X))
    assert again.tasks == model.tasks


def _plane():
    g = np.arange(-0.2, 0.2001, 0.008)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), 0.001 * np.sin(7 * xx.ravel())])


def _box():
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, (600, 3))
    pts[np.arange(600), rng.integers(0, 3, 600)] = rng.choice([-1.0, 1.0], 600)
    return pts * (0.04, 0.03, 0.02)


def test_ranking_returns_the_best_top_k():
    # a model that prefers low falling distance and a wide contact spread
    coef = np.zeros(145)
    coef[0], coef[1] = -100.0, 1000.0
    model = PlacementModel(coef, [0.0], ['hand'])
    ranked = rank_placements(_box(), _plane(), model, top_k=5, rng=np.random.default_rng(0),
                             settings=RankSettings(n_candidates=60))
    assert ranked.rotations.shape == (5, 3, 3) and ranked.translations.shape == (5, 3)
    assert np.all(np.diff(ranked.scores) <= 0)
    again = rank_placements(_box(), _plane(), model, top_k=5, rng=np.random.default_rng(0),
                            settings=RankSettings(n_candidates=60))
    np.testing.assert_array_equal(ranked.translations, again.translations)


def test_reject_colliding_drops_candidates_inside_the_area_model():
    # an open-bottomed box (as top-biased views see it) over a table with a 5 cm post: dropped
    # to contact, some candidates end with the post inside the box
    box = _box()
    box = box[box[:, 2] > -0.0199]
    g, z = np.linspace(-0.005, 0.005, 5), np.linspace(0.0, 0.05, 26)
    area = np.vstack([_plane(), [(a, b, c) for a in g for b in g for c in z]])
    coef = np.zeros(145)
    coef[0], coef[1] = -100.0, 1000.0
    model = PlacementModel(coef, [0.0], ['hand'])
    counts = {}
    for reject in (False, True):
        ranked = rank_placements(box, area, model, top_k=200, rng=np.random.default_rng(0),
                                 settings=RankSettings(n_candidates=120, reject_colliding=reject))
        with CloudStabilityChecker(box, area) as checker:
            counts[reject] = (len(ranked.scores), int(checker.colliding(ranked.rotations, ranked.translations).sum()))
    assert counts[False][0] == 120 and counts[False][1] > 0
    assert counts[True] == (120 - counts[False][1], 0)


@pytest.mark.parametrize('obj, area, match', [
    (np.zeros((0, 3)), None, 'at least'),
    (np.full((10, 3), np.nan), None, 'NaN'),
    (np.ones((1, 3)), None, 'at least'),
    (np.outer(np.linspace(0, 0.1, 30), (1.0, 1.0, 0.0)), None, 'degenerate'),
    (None, np.ones((50, 3)), 'degenerate'),
    ('big', None, 'larger than its area'),
    ('huge', None, 'more than the 1.5 m'),
    (None, 'huge', 'crop the cloud'),
    ('dense', None, 'more than the 20000 accepted: voxel-downsample'),
])
def test_bad_requests_raise_a_placing_input_error(obj, area, match):
    model = PlacementModel(np.zeros(145), [0.0], ['hand'])
    if isinstance(obj, str) and obj == 'dense':
        obj = np.random.default_rng(0).uniform(-0.03, 0.03, (20001, 3))
    elif isinstance(obj, str):
        obj = _box() * (15.0 if obj == 'big' else 100.0)
    if isinstance(area, str):
        area = _plane() * (100.0, 100.0, 1.0)
    obj = _box() if obj is None else obj
    area = _plane() if area is None else area
    with pytest.raises(PlacingInputError, match=match):
        rank_placements(obj, area, model, top_k=3, rng=np.random.default_rng(0),
                        settings=RankSettings(n_candidates=10))


def test_model_rejects_bad_shapes():
    with pytest.raises(ValueError, match='intercept'):
        PlacementModel(np.zeros((2, 145)), [0.0], ['a', 'b'])
    with pytest.raises(ValueError, match='tasks'):
        PlacementModel(np.zeros((2, 145)), [0.0, 0.0], ['a'])
    with pytest.raises(ValueError, match='X'):
        PlacementModel(np.zeros(145), [0.0], ['a']).score(np.zeros((3, 10)))


def test_the_shipped_model_loads_and_has_one_task_per_pair():
    from pathlib import Path

    from placing_node import catalog
    path = Path(__file__).resolve().parents[1] / 'models' / 'placing_model.npz'
    if not path.exists():
        pytest.skip(f'no shipped model at {path}: run placing_node.evaluation.train_model')
    model = PlacementModel.load(path)
    assert model.coef.shape[1] == 145
    assert set(model.tasks) <= {f'{o}|{a}' for o, a in catalog.PAIRS}
    assert np.all(np.isfinite(model.score(np.zeros((2, 145)))))


@pytest.mark.filterwarnings('ignore::placing_node.svm.ConvergenceWarning')  # 300 iterations on purpose: any fit converts
def test_task_model_scores_as_its_own_row_of_the_vote():
    X, y, tasks = _data()
    est = SharedSparsitySVM(C=0.1, max_iter=300).fit(X, y, tasks)
    model = PlacementModel.from_estimator(est, tasks=['mug|rack1', 'plate|flat'])
    own = model.task_model('plate|flat')
    assert own.tasks == ['plate|flat']
    np.testing.assert_allclose(own.score(X), model.task_scores(X)[:, 1], rtol=1e-12, atol=1e-12)
    assert model.task_model('spoon|hook') is None


def test_for_pair_uses_the_task_model_of_a_known_pair_and_votes_otherwise():
    coef, names = np.arange(3 * 145, dtype=float).reshape(3, 145), ['mug|rack1', 'plate|flat', 'plate|rack1']
    model = PlacementModel(coef, [0.0, 1.0, 2.0], names)
    own, note = model.for_pair('plate', 'flat')
    assert own.tasks == ['plate|flat'] and 'task model plate|flat' in note
    whole, note = model.for_pair('plate', 'dish_rack')
    assert whole is model and 'vote of 3 task models' in note and 'plate|dish_rack' in note
    whole, note = model.for_pair('plate', 'flat', known_pair=False)
    assert whole is model and 'known_pair_model is off' in note
    single = PlacementModel(coef[:1], [0.0], ['joint'])
    assert single.for_pair('plate', 'flat')[0] is single
