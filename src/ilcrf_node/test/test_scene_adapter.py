import json

import numpy as np
import pytest

from ilcrf_node.scene_adapter import group_scenes, load_scene_files, scene_dict_to_room
from ilcrf_node.scene_data import load_labelled_rooms, save_labelled_rooms


def _scene(arrangement=0):
    desk = {'id': 'desk_0', 'category': 'desk', 'position': [2.0, 1.0, 0.0], 'yaw': np.pi / 2,
            'size': [0.7, 1.2, 0.75], 'support': 'floor',
            'parts': [{'label': 'tableTop', 'shape': 'box', 'size': [0.7, 1.2, 0.03],
                       'offset': [0.0, 0.0, 0.735]},
                      {'label': 'tableLeg', 'shape': 'cylinder', 'size': [0.05, 0.05, 0.72],
                       'offset': [0.3, 0.5, 0.36]}]}
    objects = [{'id': 'monitor_0', 'category': 'monitor', 'position': [2.0, 1.1, 0.75],
                'yaw': -np.pi / 2, 'size': [0.2, 0.5, 0.4], 'support': 'desk_0',
                'parts': [{'label': 'monitor', 'shape': 'box', 'size': [0.2, 0.5, 0.4],
                           'offset': [0, 0, 0.2]}]},
               {'id': 'paper_0', 'category': 'paper', 'position': [2.2, 1.0, 0.75], 'yaw': 0.0,
                'size': [0.2, 0.3, 0.01], 'support': 'desk_0',
                'parts': [{'label': 'paper', 'shape': 'box', 'size': [0.2, 0.3, 0.01],
                           'offset': [0, 0, 0.005]}]}]
    return {'format': 'hallucinated-humans-scene', 'version': 1,
            'scene_id': f'office_seed3_arr{arrangement}', 'layout_seed': 3,
            'arrangement': arrangement,
            'room': {'type': 'office', 'outline': [[0, 0], [4, 0], [4, 3], [0, 3]], 'height': 2.6},
            'furniture': [desk], 'objects': objects}


def test_scene_dict_to_room_places_parts_in_the_world():
    room, arr = scene_dict_to_room(_scene())
    assert room.name == 'office_seed3' and room.room_type == 'office'
    assert np.allclose(room.extent, [[0, 0], [4, 3]]) and room.area == pytest.approx(12.0)
    top = room.parts.labels.index('tableTop')
    assert np.allclose(room.parts.centers[top], [2.0, 1.0, 0.735])
    assert room.parts.top_heights()[top] == pytest.approx(0.75)
    leg = room.parts.labels.index('tableLeg')
    # the item is turned by +90 degrees: offset (0.3, 0.5) goes to (-0.5, 0.3)
    assert np.allclose(room.parts.centers[leg, :2], [1.5, 1.3])
    assert arr.classes == ('monitor',)  # clutter (paper) is not an arrangement category
    assert np.allclose(arr.positions[0], [2.0, 1.1, 0.75])


def test_group_scenes_by_room_and_file_roundtrip(tmp_path):
    rooms = group_scenes([_scene(0), _scene(1)])
    assert len(rooms) == 1 and len(rooms[0].arrangements) == 2
    for k in range(2):
        (tmp_path / f's{k}.json').write_text(json.dumps(_scene(k)))
    again = load_scene_files(sorted(tmp_path.glob('*.json')))
    assert len(again) == 1 and again[0].room.name == 'office_seed3'
    save_labelled_rooms(tmp_path / 'rooms.json', again)
    back = load_labelled_rooms(tmp_path / 'rooms.json')
    assert np.allclose(back[0].room.outline, again[0].room.outline)
    assert back[0].arrangements[1].classes == ('monitor',)


def test_rejects_other_formats():
    with pytest.raises(ValueError, match='scene dict'):
        scene_dict_to_room({'format': 'other'})


def test_segments_to_room_splits_parts_and_objects():
    from ilcrf_node.scene_adapter import segments_to_room
    yaw = np.pi / 2
    rot = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    labels = ['floor', 'tableTop', 'monitor', 'wall']
    centers = np.array([[2, 1.5, 0.0], [2, 1, 0.735], [2, 1.1, 0.95], [0, 1.5, 1.2]])
    sizes = np.array([[4, 3, 0.01], [1.2, 0.7, 0.03], [0.5, 0.2, 0.4], [3, 0.1, 2.4]])
    rots = np.stack([np.eye(3), rot, rot, rot])
    room, existing = segments_to_room(labels, centers, sizes, rots)
    assert np.allclose(room.extent, [[0, 0], [4, 3]])
    assert room.parts.labels == ('tableTop', 'wall')
    top = room.parts.labels.index('tableTop')
    assert room.parts.top_heights()[top] == pytest.approx(0.75)
    assert existing.classes == ('monitor',)
    assert existing.positions[0, 2] == pytest.approx(0.75) and existing.yaws[0] == pytest.approx(yaw)
    with pytest.raises(ValueError, match='empty scene'):
        segments_to_room([], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3, 3)))


@pytest.mark.parametrize('edit, message', [
    (lambda d: d.pop('furniture'), "scene: missing field 'furniture'"),
    (lambda d: d['furniture'][0].update(position='x'),
     r'furniture\[0\].position: expected numbers of shape \(3,\)'),
    (lambda d: d['furniture'][0]['parts'][0].pop('size'),
     r"furniture\[0\].parts\[0\]: missing field 'size'"),
    (lambda d: d['objects'][0].pop('position'), r"objects\[0\]: missing field 'position'"),
    (lambda d: d['room'].update(outline=[]), 'room.outline: expected at least 3'),
    (lambda d: d['room'].update(height='high'), 'room.height: expected a number'),
])
def test_malformed_scene_dicts_name_the_field(edit, message):
    # these were answered with "'furniture'", "could not convert string to float: 'x'" or
    # "zero-size array to reduction operation minimum which has no identity"
    data = _scene()
    edit(data)
    with pytest.raises(ValueError, match=message):
        scene_dict_to_room(data)
