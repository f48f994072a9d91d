"""The data set builder and the simulated gripper, on tiny settings."""

import numpy as np
from scipy.spatial.transform import Rotation

from placing_node import catalog, geometry
from placing_node.catalog import ShapeModel
from placing_node.dataset import DatasetSettings, build_dataset, build_pair, load_dataset, perceive
from placing_node.evaluation.robot import execute
from placing_node.labeller import LabelSettings

TINY = DatasetSettings(per_split=12, labels=LabelSettings(batch=4, spacing=3.0))


def test_build_pair_keeps_consistent_non_colliding_rows():
    rng = np.random.default_rng(0)
    obj, area = catalog.build_object('disc'), catalog.build_area('flat')
    d = build_pair('disc', 'flat', perceive(obj, rng), perceive(area, rng), 12, rng, TINY)
    m = len(d['y'])
    assert d['n_sampled'] == 12 and m == 12 - d['n_colliding']
    assert d['X'].shape == (m, 145) and d['rotations'].shape == (m, 3, 3)
    np.testing.assert_array_equal(d['y'], d['stable'] & d['preferred'])


def test_build_dataset_round_trips_through_npz_without_pickles(tmp_path):
    data = build_dataset(3, TINY, pairs=(('disc', 'flat'),))
    path = tmp_path / 'd.npz'
    np.savez_compressed(path, **data)
    back = load_dataset(path)
    assert list(back['pair_names']) == ['disc|flat']
    assert set(np.unique(back['split'])) <= {0, 1}
    np.testing.assert_array_equal(back['X'], data['X'])
    assert back['cloud_disc'].shape[1] == 3 and back['counts'].shape == (2, 7)
    again = build_dataset(3, TINY, pairs=(('disc', 'flat'),))
    np.testing.assert_array_equal(again['y'], data['y'])  # same seed, same data set


def test_gripper_places_a_box_flat_and_fails_a_plate_on_its_rim():
    box = ShapeModel('box', (geometry.box((0, 0, 0), (0.05, 0.04, 0.02)),), 0.3)
    flat = catalog.build_area('flat')
    stable, final = execute(box, flat, np.eye(3), (0.0, 0.0, 0.021))
    assert stable and final[2, 2] > 0.99
    plate = catalog.build_object('plate')
    on_rim = Rotation.from_euler('x', np.pi / 2).as_matrix()
    stable, _ = execute(plate, flat, on_rim, (0.0, 0.0, plate.bounds[1][0] + 0.002))
    assert not stable


def test_the_pre_check_tries_the_next_placement_until_one_passes():
    """robot's pre-check is cloud_models.first_stable with the true models."""
    from placing_node.cloud_models import first_stable
    from placing_node.evaluation.robot import _TrueModelCheck
    tried = []

    class Labeller:   # StabilityLabeller.label's interface
        def __init__(self, passes):
            self.passes = passes

        def label(self, rotations, translations):
            k = int(translations[0, 0])
            tried.append(k)
            return np.array([self.passes(k)]), np.array([False]), None

    def first_passing(passes, n, max_checks=None):
        trans = np.column_stack([np.arange(n), np.zeros(n), np.zeros(n)]).astype(float)
        s = first_stable(_TrueModelCheck(Labeller(passes)), np.repeat(np.eye(3)[None], n, 0),
                         trans, 1, max_checks or max(n, 1))
        return int(s.passed[0]) if len(s.passed) else None

    assert first_passing(lambda k: k in (5, 7), 300) == 5 and tried == list(range(6))
    assert first_passing(lambda k: k in (5, 7), 300, max_checks=5) is None      # capped before the 6th
    assert first_passing(lambda k: False, 4) is None
    assert first_passing(lambda k: True, 0) is None               # nothing ranked


def test_perfect_clouds_see_the_underside_exactly_and_refeaturise_the_same_placements():
    from placing_node.evaluation.perfect_clouds import perfect_clouds, refeaturised
    from placing_node.features import placement_features
    box = catalog.build_area('flat')
    clouds = perfect_clouds([('disc', 'flat')], seed=0)
    lo, hi = box.bounds
    flat = clouds['flat']
    # exact depths: the top face's points lie in one plane (PyBullet's rays hit its 2 mm
    # collision margin); the bottom face is seen too
    inner = (np.abs(flat[:, :2]) < 0.8 * hi[:2]).all(axis=1)
    top = flat[inner & (flat[:, 2] > hi[2] - 0.001)]
    assert len(top) > 1000 and np.ptp(top[:, 2]) < 0.0005
    assert (flat[:, 2] < lo[2] + 0.001).sum() > 1000
    data = build_dataset(3, TINY, pairs=(('disc', 'flat'),))
    again = refeaturised(data, clouds)
    np.testing.assert_array_equal(again['y'], data['y'])
    np.testing.assert_array_equal(again['rotations'], data['rotations'])
    expect = placement_features(clouds['disc'], clouds['flat'], data['rotations'], data['translations'])
    np.testing.assert_array_equal(again['X'], expect)
    assert again['cloud_disc'] is clouds['disc']
