"""Scene format: round trip, vocabulary and validation errors."""
import dataclasses
import json
import math

import pytest

from sim_bridge.scene_format import (
    ARRANGEMENT_CATEGORIES, CORNELL_PART_LABELS, PART_LABELS, Door, Item, Part, Room, Scene,
    SceneError, find_overlaps, load_scene, save_scene, scene_from_dict, scene_from_json,
    scene_to_dict, scene_to_json, support_part, validate_scene)


def _desk(x=1.0, y=1.0, yaw=0.0, id_='desk_0'):
    parts = (Part('tableTop', 'box', (0.7, 1.2, 0.03), (0.0, 0.0, 0.725)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (-0.3, -0.55, 0.355)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (0.3, 0.55, 0.355)))
    return Item(id_, 'desk', (x, y, 0.0), yaw, (0.7, 1.2, 0.74), parts)


def _book(x=1.0, y=1.0, z=0.74, support='desk_0'):
    return Item('book_0', 'book', (x, y, z), 0.3, (0.22, 0.16, 0.04),
                (Part('book', 'box', (0.22, 0.16, 0.04), (0.0, 0.0, 0.02)),), support)


def _scene(**kw):
    room = Room('office', ((0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)), 2.6,
                (Door(0, 1.0, 0.9),))
    args = dict(scene_id='office_test', room=room, furniture=(_desk(),), objects=(_book(),),
                layout_seed=3, arrangement=1, appearance_seed=7)
    args.update(kw)
    return Scene(**args)


def test_vocabularies_are_those_of_the_thesis():
    assert len(CORNELL_PART_LABELS) == 26
    assert len(ARRANGEMENT_CATEGORIES) == 19
    assert len(set(PART_LABELS)) == len(PART_LABELS)
    assert {'mouse', 'tv', 'shoe'} <= set(PART_LABELS)


def test_valid_scene_passes_and_is_returned():
    scene = _scene()
    assert validate_scene(scene) is scene


def test_round_trip_through_file_is_exact(tmp_path):
    scene = _scene(objects=(_book(x=1.0 + 1e-13 * math.pi),))
    path = save_scene(scene, tmp_path / 's.json')
    again = load_scene(path)
    assert again == scene
    assert scene_to_json(again) == scene_to_json(scene)
    assert path.read_text() == scene_to_json(scene) + '\n'


def test_round_trip_of_dict_and_integer_coordinates():
    d = scene_to_dict(_scene())
    d['furniture'][0]['position'] = [1, 1, 0]
    scene = scene_from_dict(d)
    assert scene.furniture[0].position == (1.0, 1.0, 0.0)
    assert scene_from_dict(scene_to_dict(scene)) == scene


def test_scene_file_has_no_generator_internals():
    keys = set()

    def walk(node):
        if isinstance(node, dict):
            keys.update(k.lower() for k in node)
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)
    walk(scene_to_dict(_scene()))
    assert keys and not any(w in k for k in keys for w in ('site', 'human', 'person', 'pose'))


@pytest.mark.parametrize('edit, message', [
    (lambda d: d.update(format='other'), 'scene.format'),
    (lambda d: d.update(version=2), 'version 2'),
    (lambda d: d.pop('room'), 'missing field(s) room'),
    (lambda d: d.update(colour='red'), 'unknown field(s) colour'),
    (lambda d: d['room'].update(type='garage'), "unknown room type 'garage'"),
    (lambda d: d['objects'][0].update(category='vase'), "objects[0].category: unknown object class 'vase'"),
    (lambda d: d['furniture'][0].update(category='piano'), "unknown furniture class 'piano'"),
    (lambda d: d['objects'][0]['parts'][0].update(label='bottle'), "unknown part label 'bottle'"),
    (lambda d: d['objects'][0]['parts'][0].update(shape='sphere'), 'shape'),
    (lambda d: d['objects'][0].update(position=[1, 2]), 'objects[0].position: expected a list of 3'),
    (lambda d: d['objects'][0].update(yaw='north'), 'objects[0].yaw'),
    (lambda d: d['objects'][0].update(position=[1, True, 0]), 'objects[0].position'),
    (lambda d: d['room'].update(height=None), 'room.height'),
    (lambda d: d.update(objects={}), 'objects: expected a list'),
])
def test_malformed_dicts_name_the_field(edit, message):
    d = json.loads(scene_to_json(_scene()))
    edit(d)
    with pytest.raises(SceneError, match=message.replace('(', r'\(').replace(')', r'\)')
                       .replace('[', r'\[').replace(']', r'\]')):
        scene_from_dict(d)


def test_malformed_json_reports_position(tmp_path):
    path = tmp_path / 'bad.json'
    path.write_text('{"format": "hallucinated-humans-scene",\n "version": 1,,}')
    with pytest.raises(SceneError, match=r'bad.json: scene: malformed JSON at line 2'):
        load_scene(path)


def test_deeply_nested_json_is_a_scene_error():
    # RecursionError escaped json.loads and took the node down
    with pytest.raises(SceneError, match='nested deeper'):
        scene_from_json('[' * 100_000 + ']' * 100_000)


@pytest.mark.parametrize('name, content, message', [
    ('dir', None, 'not a regular file'),
    ('latin1.json', b'{"scene_id": "caf\xe9"}', 'not UTF-8 text'),
])
def test_unreadable_scene_files_are_scene_errors(tmp_path, name, content, message):
    path = tmp_path / name
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    with pytest.raises(SceneError, match=message):
        load_scene(path)


def test_a_scene_of_too_many_items_is_refused_before_the_overlap_check():
    # 500 objects took 78 s in the pairwise overlap check before the answer
    books = tuple(dataclasses.replace(_book(), id=f'book_{k}') for k in range(300))
    with pytest.raises(SceneError, match='301 furniture and objects, more than the 200'):
        validate_scene(_scene(objects=books))


def test_device_files_are_not_read():
    # /dev/zero would have been read until memory ran out
    with pytest.raises(SceneError, match='not a regular file'):
        load_scene('/dev/zero')


def test_scene_json_longer_than_a_scene_file_is_refused():
    # a 17 MB scene_json was parsed and answered 'missing field(s)'; a file that size is refused
    with pytest.raises(SceneError, match='more than the 16777216 bytes'):
        scene_from_json('{"a": "' + 'x' * 17_000_000 + '"}')


def test_scene_from_json_wants_text():
    with pytest.raises(TypeError, match='text: expected str'):
        scene_from_json(b'{}')


def test_validate_wants_a_scene():
    with pytest.raises(TypeError, match='expected sim_bridge.scene_format.Scene'):
        validate_scene({'scene_id': 'x'})


def _replace_room(**kw):
    return _scene(room=dataclasses.replace(_scene().room, **kw))


@pytest.mark.parametrize('scene, message', [
    (_replace_room(outline=((0.0, 0.0), (4.0, 0.0), (4.0, 3.0))), 'at least 4 vertices'),
    (_replace_room(outline=((0.0, 0.0), (4.0, 1.0), (4.0, 3.0), (0.0, 3.0))), 'axis-parallel'),
    (_replace_room(outline=((0.0, 0.0), (0.0, 3.0), (4.0, 3.0), (4.0, 0.0))), 'counter-clockwise'),
    (_replace_room(height=1.2), 'room.height'),
    (_replace_room(doors=(Door(7, 1.0, 0.9),)), r'room.doors\[0\].wall: no wall 7'),
    (_replace_room(doors=(Door(0, 3.8, 0.9),)), 'does not fit'),
    (_scene(objects=(_book(z=0.80),)), 'does not rest on'),
    (_scene(objects=(_book(x=3.0),)), 'does not rest on'),
    (_scene(objects=(_book(support='shelf_9'),)), "no item with id 'shelf_9'"),
    (_scene(objects=(_book(z=0.1, support='floor'),)), 'support is the floor'),
    (_scene(furniture=(_desk(x=0.2),)), 'outside the room outline'),
    (_scene(furniture=(_desk(), _desk(x=1.3, id_='desk_1')), objects=()), 'overlapping furniture'),
    (_scene(furniture=(_desk(), _desk(id_='desk_0', x=3.0)), objects=()), 'duplicate'),
])
def test_validation_errors(scene, message):
    with pytest.raises(SceneError, match=message):
        validate_scene(scene)


def test_part_outside_item_box_is_refused():
    desk = _desk()
    bad = dataclasses.replace(desk, parts=desk.parts + (Part('tableLeg', 'box', (0.05, 0.05, 0.71),
                                                             (0.5, 0.0, 0.355)),))
    with pytest.raises(SceneError, match='sticks out'):
        validate_scene(_scene(furniture=(bad,)))


def test_l_shaped_room_refuses_furniture_in_the_notch():
    outline = ((0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (2.0, 2.0), (2.0, 4.0), (0.0, 4.0))
    room = Room('office', outline, 2.6)
    ok = _scene(room=room, furniture=(_desk(x=1.0, y=1.0),), objects=())
    validate_scene(ok)
    with pytest.raises(SceneError, match='outside the room'):
        validate_scene(_scene(room=room, furniture=(_desk(x=2.2, y=2.3),), objects=()))


def test_support_part_and_overlaps():
    scene = _scene()
    base, j = support_part(scene, scene.objects[0])
    assert base.id == 'desk_0' and scene.furniture[0].parts[j].label == 'tableTop'
    assert find_overlaps(scene) == []
    sunk = _scene(objects=(_book(z=0.735),))
    assert find_overlaps(sunk)[0][:3] == ('desk_0', 0, 'book_0')


def test_rotated_desk_parts_follow_yaw():
    desk = _desk(yaw=math.pi / 2)
    leg = desk.part_boxes()[1]
    assert leg.centre[0] == pytest.approx(1.0 + 0.55)
    assert leg.centre[1] == pytest.approx(1.0 - 0.3)
