"""feature_check: stored features against freshly computed ones."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from placing_node.evaluation.feature_check import compare_features, main
from placing_node.features import placement_features


def _data():
    rng = np.random.default_rng(5)
    a = rng.uniform(0, 2 * np.pi, 200)
    cup = np.column_stack([0.03 * np.cos(a), 0.03 * np.sin(a), rng.uniform(-0.04, 0.04, 200)])
    floor = np.column_stack([rng.uniform(-0.15, 0.15, (800, 2)), rng.normal(0, 0.001, 800)])
    rot = Rotation.from_euler('xz', rng.uniform(0, 1, (6, 2))).as_matrix()
    trans = np.column_stack([rng.uniform(-0.05, 0.05, (6, 2)), np.full(6, 0.045)])
    # two pairs of the same clouds: pair 1 holds rows 2, 4, 5
    pair = np.array([0, 0, 1, 0, 1, 1])
    X = np.empty((6, 145))
    for p in (0, 1):
        X[pair == p] = placement_features(cup, floor, rot[pair == p], trans[pair == p])
    return {'X': X, 'pair': pair, 'pair_names': np.array(['cup|floor', 'cup|floor']),
            'rotations': rot, 'translations': trans, 'cloud_cup': cup, 'cloud_floor': floor}


def test_unchanged_features_compare_equal_and_a_changed_value_is_counted():
    data = _data()
    same = compare_features(data)
    assert (same['values'], same['unequal'], same['worst_relative']) == (6 * 145, 0, 0.0)
    data['X'][4, 0] *= 1 + 1e-6      # pair 1's second row
    data['X'][1, 3] = 0.0 if data['X'][1, 3] else 1.0
    lines = []
    changed = compare_features(data, log=lines.append)
    assert changed['unequal'] == 2 and changed['worst_relative'] >= 1e-6
    assert [line.split(':')[1].strip() for line in lines] == ['3 placements, 1 of 435 values differ'] * 2
    assert compare_features(data, pairs=[1])['unequal'] == 1


def test_the_program_prints_the_count_and_refuses_a_missing_data_set(tmp_path, capsys):
    path = tmp_path / 'ds.npz'
    np.savez(path, **_data())
    main(['--data', str(path)])
    assert capsys.readouterr().out.splitlines()[-1].startswith(
        '870 values compared (6 placements), 0 differ, largest relative difference 0;')
    with pytest.raises(SystemExit) as stop:
        main(['--data', str(tmp_path / 'none.npz')])
    assert stop.value.code == 2
    assert 'build_dataset --seed 1 --per-split 300' in capsys.readouterr().err
