"""The simulation labeller and the preferred-orientation rules."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from placing_node import catalog, geometry
from placing_node.catalog import ShapeModel
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.preferences import preferred

SMALL = LabelSettings(batch=4, spacing=3.0)


def _box():
    return ShapeModel('box', (geometry.box((0, 0, 0), (0.05, 0.04, 0.02)),), 0.3)


def test_a_box_lying_flat_is_stable_and_a_plate_on_its_rim_is_not():
    plate = catalog.build_object('plate')
    flat = catalog.build_area('flat')
    with StabilityLabeller(_box(), flat, SMALL) as lab:
        stable, colliding, _ = lab.label(np.eye(3)[None], np.array([[0.0, 0.0, 0.022]]))
    assert stable[0] and not colliding[0]
    on_rim = Rotation.from_euler('x', np.pi / 2).as_matrix()[None]
    lo, hi = plate.bounds
    with StabilityLabeller(plate, flat, SMALL) as lab:
        stable, colliding, final = lab.label(on_rim, np.array([[0.0, 0.0, hi[0] + 0.003]]))
        assert not stable[0] and not colliding[0]
        assert not np.allclose(final[0], on_rim[0], atol=0.1)  # it started to topple
        flat_pose = np.eye(3)[None]
        stable, _, _ = lab.label(flat_pose, np.array([[0.0, 0.0, -lo[2] + 0.003]]))
        assert stable[0]


def test_batches_give_the_same_labels_as_one_by_one():
    flat = catalog.build_area('flat')
    rots = Rotation.from_euler('x', [[0.0], [np.pi / 2], [0.0], [np.pi / 2], [0.2]]).as_matrix()
    trans = np.array([[0.0, 0.0, 0.022], [0.0, 0.0, 0.045], [0.1, 0.1, 0.022], [0.1, 0.0, 0.051],
                      [0.0, 0.0, 0.2]])
    with StabilityLabeller(_box(), flat, SMALL) as lab:
        batched, _, _ = lab.label(rots, trans)
    with StabilityLabeller(_box(), flat, LabelSettings(batch=1)) as lab:
        single = np.array([lab.label(r[None], t[None])[0][0] for r, t in zip(rots, trans)])
    np.testing.assert_array_equal(batched, single)
    assert batched[0] and batched[1] and not batched[4]  # a box dropped from 20 cm moves


def test_interpenetrating_starts_are_reported_as_collisions():
    with StabilityLabeller(_box(), catalog.build_area('flat'), SMALL) as lab:
        stable, colliding, _ = lab.label(np.eye(3)[None], np.array([[0.0, 0.0, 0.0]]))
    assert colliding[0] and not stable[0]


def test_labeller_rejects_bad_input():
    flat = catalog.build_area('flat')
    with pytest.raises(ValueError, match='object_model'):
        StabilityLabeller(flat, flat)
    with StabilityLabeller(_box(), flat, SMALL) as lab:
        with pytest.raises(ValueError, match='rotations'):
            lab.label(np.eye(3), np.zeros((1, 3)))
        with pytest.raises(ValueError, match='translations'):
            lab.label(np.eye(3)[None], np.zeros((2, 3)))


def test_preference_rules():
    upright = np.eye(3)[None]
    upside_down = Rotation.from_euler('x', np.pi).as_matrix()[None]
    vertical = Rotation.from_euler('x', np.pi / 2).as_matrix()[None]
    plate, mug, glass = (catalog.build_object(n) for n in ('plate', 'mug', 'martini_glass'))
    assert preferred(plate, 'flat', upright)[0] and not preferred(plate, 'flat', vertical)[0]
    assert preferred(plate, 'rack1', vertical)[0] and not preferred(plate, 'rack2', upright)[0]
    assert preferred(glass, 'stemware_holder', upside_down)[0]
    assert not preferred(glass, 'stemware_holder', upright)[0]
    assert preferred(mug, 'flat', upright)[0] and preferred(mug, 'rack3', upside_down)[0]
    spoon = catalog.build_object('spoon')
    bowl_up = Rotation.from_euler('y', -np.pi / 2).as_matrix()[None]  # long axis +x -> +z
    assert preferred(spoon, 'pen_holder', bowl_up)[0] and not preferred(spoon, 'pen_holder', upright)[0]
    assert preferred(spoon, 'flat', upright)[0]
    for obj, area in catalog.PAIRS:
        preferred(catalog.build_object(obj), area, upright)  # every pair has a rule
    with pytest.raises(ValueError, match='rotations'):
        preferred(plate, 'flat', np.eye(3))
