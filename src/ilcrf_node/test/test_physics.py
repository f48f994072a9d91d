import numpy as np
import pytest

from ilcrf_node.candidates import placement_candidates
from ilcrf_node.errors import ArrangementError
from ilcrf_node.physics import OccupancyGrid, human_candidates, points_in_boxes
from ilcrf_node.poses import KIND_SITTING, PoseLibrary
from ilcrf_node.scene_data import Room, SceneParts
from ilcrf_node.skeleton import JOINT
from toy_rooms import desk_room


def _room(labels, centers, sizes, yaws=None, extent=((0, 0), (4, 4)), outline=None):
    yaws = np.zeros(len(labels)) if yaws is None else yaws
    return Room('r', 'office', np.array(extent, float),
                SceneParts(labels, np.array(centers, float).reshape(-1, 3),
                           np.array(sizes, float).reshape(-1, 3), yaws), outline=outline)


def test_points_in_rotated_box():
    pts = np.array([[0.9, 0.0, 0.0], [0.0, 0.9, 0.0]])
    inside = points_in_boxes(pts, np.zeros((1, 3)), np.array([[2.0, 0.5, 1.0]]),
                             np.array([np.pi / 2]))
    assert inside[:, 0].tolist() == [False, True]


def test_thin_table_top_is_solid_and_outside_is_occupied():
    room = _room(['tableTop'], [[2, 2, 0.72]], [[1.0, 1.0, 0.03]])
    grid = OccupancyGrid(room)
    assert grid.occupied(np.array([2.0, 2.0, 0.72]))
    assert not grid.occupied(np.array([2.0, 2.0, 0.5]))
    assert grid.occupied(np.array([5.0, 2.0, 0.5]))


def test_l_shaped_outline_blocks_the_missing_corner():
    outline = np.array([[0, 0], [4, 0], [4, 2], [2, 2], [2, 4], [0, 4]], float)
    room = _room(['tableTop'], [[1, 1, 0.7]], [[0.5, 0.5, 0.04]], outline=outline)
    assert room.area == pytest.approx(12.0)
    grid = OccupancyGrid(room)
    assert grid.occupied(np.array([3.0, 3.0, 1.0])) and not grid.occupied(np.array([1.0, 3.0, 1.0]))


def test_no_standing_human_inside_furniture():
    lib = PoseLibrary.default()
    room = _room(['tableTop'], [[2, 2, 0.72]], [[1.0, 1.0, 0.04]])
    cand = human_candidates(room, lib, spacing=0.2, n_yaw=4)
    assert len(cand) > 0
    tall = lib.joints[cand.pose_type, JOINT['head'], 2] > 1.2  # a crouch fits under a table
    under = np.all(np.abs(cand.xy - 2.0) < 0.3, axis=1)
    assert tall.any() and not (under & tall).any()
    assert not np.any(lib.kind[cand.pose_type] == KIND_SITTING)


def test_sitting_needs_a_seat_of_the_right_height():
    lib = PoseLibrary.default()
    room, _, chair, chair_yaw = desk_room()
    cand = human_candidates(room, lib, spacing=0.3, n_yaw=8)
    sit = lib.kind[cand.pose_type] == KIND_SITTING
    assert sit.any()
    assert np.all(np.linalg.norm(cand.xy[sit] - chair, axis=1) < 0.35)
    # sitting faces the desk, not the chair back
    facing = np.angle(np.exp(1j * (cand.yaw[sit] - chair_yaw)))
    assert np.median(np.abs(facing)) < np.pi / 2
    high = _room(['chairBase'], [[2, 2, 0.45]], [[0.45, 0.45, 0.9]])  # seat top at 0.9 m
    cand = human_candidates(high, lib, spacing=0.3, n_yaw=8)
    assert not np.any(lib.kind[cand.pose_type] == KIND_SITTING)


def test_prior_is_uniform_over_pose_types():
    lib = PoseLibrary.default()
    room = desk_room()[0]
    cand = human_candidates(room, lib, spacing=0.3, n_yaw=8)
    mass = np.bincount(cand.pose_type, weights=np.exp(cand.log_prior))
    present = mass > 0
    assert np.allclose(mass[present], 1.0 / present.sum())
    draws = cand.sample_prior(np.random.default_rng(0), 6000)
    frac = np.bincount(cand.pose_type[draws], minlength=6)[present] / 6000
    assert np.allclose(frac, 1.0 / present.sum(), atol=0.03)


def test_tiny_room_has_no_valid_human():
    lib = PoseLibrary.default()
    tiny = _room(['tableTop'], [[0.15, 0.15, 0.7]], [[0.2, 0.2, 0.04]],
                 extent=((0, 0), (0.3, 0.3)))
    with pytest.raises(ArrangementError, match='no'):
        human_candidates(tiny, lib)


def test_placement_candidates_on_floor_and_table():
    room = _room(['tableTop', 'wall'], [[2, 2, 0.72], [0.15, 2, 1.0]],
                 [[1.0, 0.6, 0.04], [0.3, 4.0, 2.0]])
    places = placement_candidates(room, spacing=0.1, n_yaw=8)
    on_table = places.surface == 0
    assert on_table.any() and np.allclose(places.positions[on_table, 2], 0.74)
    floor = places.surface == -1
    assert np.allclose(places.positions[floor, 2], 0.0)
    along = (places.positions[:, 1] > 0.2) & (places.positions[:, 1] < 3.8)
    assert np.all(places.positions[along, 0] > 0.2)  # nothing inside the wall
    assert places.yaws.shape == (8,)
    assert places.nearest(np.array([[2.0, 2.0, 0.8]]))[0] in np.flatnonzero(on_table)
    with pytest.raises(ValueError, match='spacing'):
        placement_candidates(room, spacing=0.0)
