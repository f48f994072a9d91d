import importlib

import pytest

from anticipation_node.evaluation.utkinect_trajectories import make_folds

PROGRAMS = ["cad120_labels", "utkinect_trajectories", "benchmark", "figures"]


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
