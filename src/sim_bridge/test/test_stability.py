"""Drop tests: what rests stays, what overhangs or floats does not."""
import math

import numpy as np
import pytest

from sim_bridge.scene_format import Item, Part, Room, Scene
from sim_bridge.stability import check_stability

UPRIGHT = (0.0, 0.0, 0.0, 1.0)


def _scene():
    parts = (Part('tableTop', 'box', (0.7, 1.2, 0.03), (0.0, 0.0, 0.725)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (-0.3, -0.55, 0.355)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (0.3, -0.55, 0.355)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (-0.3, 0.55, 0.355)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (0.3, 0.55, 0.355)))
    desk = Item('desk_0', 'desk', (2.0, 1.5, 0.0), 0.0, (0.7, 1.2, 0.74), parts)
    book = Item('book_0', 'book', (2.0, 1.3, 0.74), 0.0, (0.24, 0.18, 0.04),
                (Part('book', 'box', (0.24, 0.18, 0.04), (0.0, 0.0, 0.02)),), 'desk_0')
    mug = Item('dishware_0', 'dishware', (2.0, 1.3, 0.78), 0.0, (0.08, 0.08, 0.1),
               (Part('dishware', 'cylinder', (0.08, 0.08, 0.1), (0.0, 0.0, 0.05)),), 'book_0')
    room = Room('office', ((0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)), 2.6)
    return Scene('drop_test', room, (desk,), (book, mug))


def test_an_object_resting_on_the_desk_stays():
    result = check_stability(_scene(), (2.0, 1.6, 0.741), UPRIGHT, object_id='book_0')
    assert result.stable and result.displacement_m < 0.01 and result.rotation_rad < 0.05


def test_an_object_over_the_edge_falls():
    # Its centre 8 cm beyond the desk's edge: it tips over and falls.
    result = check_stability(_scene(), (2.43, 1.5, 0.741), UPRIGHT, object_id='book_0')
    assert not result.stable and result.displacement_m > 0.1


def test_an_object_released_in_the_air_falls_to_the_floor():
    result = check_stability(_scene(), (0.8, 0.8, 1.2), UPRIGHT, object_id='dishware_0')
    assert not result.stable
    assert result.final_position[2] < 0.1


def test_a_cloud_is_dropped_as_its_convex_hull():
    rng = np.random.default_rng(0)
    box = rng.uniform((-0.1, -0.05, 0.0), (0.1, 0.05, 0.08), size=(300, 3))
    box = np.vstack([box, [[-.1, -.05, 0], [.1, -.05, 0], [-.1, .05, 0], [.1, .05, 0]]])
    flat = check_stability(_scene(), (2.0, 1.7, 0.742), UPRIGHT, points=box)
    assert flat.stable
    tilted = (math.sin(math.radians(35) / 2), 0.0, 0.0, math.cos(math.radians(35) / 2))
    assert not check_stability(_scene(), (2.0, 1.7, 0.8), tilted, points=box).stable


@pytest.mark.parametrize('kwargs, error, message', [
    (dict(object_id='book_0', points=np.zeros((5, 3))), ValueError, 'exactly one'),
    (dict(), ValueError, 'exactly one'),
    (dict(object_id='nothing'), KeyError, 'no object'),
    (dict(points=np.zeros((3, 3))), ValueError, 'at least 4'),
    (dict(points=np.zeros((10, 3))), ValueError, 'degenerate'),
    # a cloud in millimetres, or with a point at 1e30 m, was dropped and called 'unstable'
    (dict(points=np.random.default_rng(0).uniform(-50.0, 50.0, (100, 3))), ValueError,
     'farther than the 5.64 m diagonal'),
    (dict(points=np.vstack([np.eye(3) * 0.1, [[1e30, 0.0, 0.0]]])), ValueError, 'farther'),
    (dict(points=np.zeros((10, 4))), ValueError, r'expected \(n, 3\)'),
    (dict(object_id='book_0', duration_s=0.0), ValueError, 'duration_s'),
    # inf raised OverflowError out of the service; 1e30 s would have stepped for ever
    (dict(object_id='book_0', duration_s=math.inf), ValueError, 'duration_s'),
    (dict(object_id='book_0', duration_s=1e30), ValueError, 'at most 10.0 s'),
    (dict(object_id='book_0', max_displacement_m=math.nan), ValueError, 'max_displacement_m'),
])
def test_bad_requests(kwargs, error, message):
    with pytest.raises(error, match=message):
        check_stability(_scene(), (2.0, 1.5, 0.8), UPRIGHT, **kwargs)


@pytest.mark.parametrize('position, quaternion, message', [
    ((1.0, 2.0), UPRIGHT, 'position'),
    # released outside the room it fell for the whole duration and was called 'unstable'
    ((1e6, 1.5, 0.8), UPRIGHT, 'outside the room outline'),
    ((2.0, 1.5, 5.0), UPRIGHT, 'between floor and ceiling'),
    ((1.0, 2.0, np.nan), UPRIGHT, 'position'),
    ((1.0, 2.0, 1.0), (0.0, 0.0, 0.0, 0.0), 'zero quaternion'),
])
def test_bad_poses(position, quaternion, message):
    with pytest.raises(ValueError, match=message):
        check_stability(_scene(), position, quaternion, object_id='book_0')


def test_a_cloud_larger_than_pybullet_takes_is_dropped_by_its_hull():
    # 200,000 points made createCollisionShape fail with pybullet.error, which took the
    # node down; the hull's vertices are enough
    rng = np.random.default_rng(0)
    box = rng.uniform((-0.1, -0.05, 0.0), (0.1, 0.05, 0.08), size=(200_000, 3))
    result = check_stability(_scene(), (2.0, 1.7, 0.742), UPRIGHT, points=box, duration_s=0.5)
    assert result.stable


def test_a_flat_cloud_is_dropped():
    rng = np.random.default_rng(1)
    sheet = np.column_stack([rng.uniform(-0.1, 0.1, 500), rng.uniform(-0.05, 0.05, 500),
                             np.zeros(500)])
    assert check_stability(_scene(), (2.0, 1.7, 0.742), UPRIGHT, points=sheet,
                           duration_s=0.5).stable
