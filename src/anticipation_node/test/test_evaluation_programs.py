import importlib

import pytest

from anticipation_node.evaluation.utkinect_trajectories import make_folds

PROGRAMS = ["cad120_labels", "utkinect_trajectories", "benchmark", "figures", "potential_weights"]


@pytest.mark.parametrize("name", PROGRAMS)
def test_help(name, capsys):
    mod = importlib.import_module(f"anticipation_node.evaluation.{name}")
    with pytest.raises(SystemExit) as e:
        mod.main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "--seed" in out and "--quick" in out


def test_subject_folds_are_fixed_by_seed_and_disjoint():
    a = make_folds(range(1, 11), 5, seed=0)
    assert a == make_folds(range(1, 11), 5, seed=0)
    assert a != make_folds(range(1, 11), 5, seed=1)
    flat = [s for f in a for s in f]
    assert sorted(flat) == list(range(1, 11)) and all(len(f) == 2 for f in a)


def test_potential_weights_are_chosen_on_the_first_points_and_scored_on_the_rest():
    import numpy as np

    from anticipation_node.evaluation.potential_weights import N_CHOOSE, top1_cm, validate
    rng = np.random.default_rng(0)
    pts = []
    for _ in range(N_CHOOSE + 30):
        err = rng.uniform(0.1, 0.5, 4)
        pose = -err * 100            # the pose term ranks perfectly, the transition is noise
        pts.append((np.zeros(4), pose, rng.normal(size=4), err))
    r = validate(pts)
    assert r["oracle"] == pytest.approx(100 * np.mean([e.min() for *_, e in pts[N_CHOOSE:]]))
    assert r["separate"] == pytest.approx(r["oracle"]) and r["separate_w"][0] > 0
    assert r["separate"] <= r["single"] <= r["prior"] + 1e-9
    assert top1_cm(pts, 0, 0) == pytest.approx(100 * np.mean([e[0] for *_, e in pts]))
