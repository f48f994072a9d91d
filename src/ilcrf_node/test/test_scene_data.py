import numpy as np
import pytest

from ilcrf_node.physics import OccupancyGrid, human_candidates
from ilcrf_node.poses import PoseLibrary
from ilcrf_node.scene_data import Arrangement, Room, SceneParts, room_from_dict, room_to_dict
from toy_rooms import desk_room


def _parts(n=1, size=0.5):
    return SceneParts(['tableTop'] * n, np.ones((n, 3)), np.full((n, 3), size), np.zeros(n))


def test_scene_parts_check_their_arrays():
    with pytest.raises(ValueError, match='centers'):
        SceneParts(['a'], np.zeros((2, 3)), np.ones((1, 3)), np.zeros(1))
    with pytest.raises(ValueError, match='sizes: expected positive'):
        _parts(size=-1.0)
    with pytest.raises(ValueError, match='yaws'):
        SceneParts(['a'], np.zeros((1, 3)), np.ones((1, 3)), np.zeros(2))
    with pytest.raises(ValueError, match='finite'):
        SceneParts(['a'], np.full((1, 3), np.nan), np.ones((1, 3)), np.zeros(1))


def test_room_checks_extent_outline_parts_and_height():
    with pytest.raises(ValueError, match='extent'):
        Room('r', 'office', np.array([[1, 1], [0, 2]]), _parts())
    with pytest.raises(ValueError, match='outline'):
        Room('r', 'office', np.array([[0, 0], [2, 2]]), _parts(), outline=np.zeros((2, 2)))
    with pytest.raises(TypeError, match='parts'):
        Room('r', 'office', np.array([[0, 0], [2, 2]]), parts=[1, 2])
    with pytest.raises(ValueError, match='height'):
        Room('r', 'office', np.array([[0, 0], [2, 2]]), _parts(), height=0.0)


def test_room_dict_roundtrip_and_contains():
    room = desk_room()[0]
    again = room_from_dict(room_to_dict(room))
    assert again.parts.labels == room.parts.labels
    assert np.allclose(again.parts.centers, room.parts.centers)
    assert room.contains(np.array([[1.0, 1.0], [5.0, 1.0]])).tolist() == [True, False]


def test_arrangement_checks_and_subsets():
    with pytest.raises(ValueError, match='positions'):
        Arrangement(['a', 'b'], np.zeros((1, 3)), np.zeros(2))
    arr = Arrangement(['a', 'b', 'c'], np.arange(9.0).reshape(3, 3), np.zeros(3))
    sub = arr.subset(np.array([True, False, True]))
    assert sub.classes == ('a', 'c') and np.allclose(sub.positions[1], [6, 7, 8])
    assert len(Arrangement.empty()) == 0


def test_geometry_functions_check_their_arguments():
    room = desk_room()[0]
    with pytest.raises(TypeError, match='room'):
        OccupancyGrid('room')
    with pytest.raises(ValueError, match='resolution'):
        OccupancyGrid(room, resolution=0.0)
    lib = PoseLibrary.default()
    with pytest.raises(ValueError, match='spacing'):
        human_candidates(room, lib, spacing=-1.0)
    with pytest.raises(ValueError, match='n_yaw'):
        human_candidates(room, lib, n_yaw=0)
    with pytest.raises(ValueError, match='joints'):
        PoseLibrary(np.zeros((2, 10, 3)), np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match='kind'):
        PoseLibrary(np.zeros((2, 15, 3)), np.zeros(3), np.zeros(2), np.zeros(2))
