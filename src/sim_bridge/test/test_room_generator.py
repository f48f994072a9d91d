"""Procedural rooms: determinism, variety and the interior and use rules."""
import math

import numpy as np
import pytest

from sim_bridge.geometry import distance_to_polygon_boundary, rectangles_overlap_depth
from sim_bridge.room_builder import DOOR_ZONE_DEPTH_M
from sim_bridge.room_generator import generate_room, scene_id_of
from sim_bridge.scene_format import (ARRANGEMENT_CATEGORIES, ROOM_TYPES, find_overlaps,
                                     scene_to_dict, scene_to_json, support_part, wall_segments)

SEEDS = range(20)


@pytest.fixture(scope='module')
def rooms():
    return {(t, s): generate_room(t, s, s % 3) for t in ROOM_TYPES for s in SEEDS}


def _angle_between(v, w):
    c = np.dot(v, w) / (np.linalg.norm(v) * np.linalg.norm(w))
    return math.degrees(math.acos(np.clip(c, -1.0, 1.0)))


def test_same_seed_same_scene():
    a, b = generate_room('kitchen', 5, 2), generate_room('kitchen', 5, 2)
    assert a == b and scene_to_json(a) == scene_to_json(b)
    assert a.scene_id == scene_id_of('kitchen', 5, 2) == 'kitchen_seed5_arr2'


@pytest.mark.parametrize('room_type', ROOM_TYPES)
def test_twenty_distinct_layouts_per_type(rooms, room_type):
    layouts = set()
    areas, l_shapes = [], 0
    for s in SEEDS:
        d = scene_to_dict(rooms[room_type, s])
        layouts.add(repr((d['room'], d['furniture'])))
        outline = np.array(d['room']['outline'])
        l_shapes += len(outline) > 4
        areas.append(np.ptp(outline[:, 0]) * np.ptp(outline[:, 1]))
    assert len(layouts) == len(SEEDS)
    assert max(areas) - min(areas) > 3.0   # different sizes
    assert l_shapes >= 1                   # and shapes


def test_arrangements_share_furniture_and_differ_in_objects():
    scenes = [generate_room('office', 4, k) for k in range(3)]
    assert scenes[0].furniture == scenes[1].furniture == scenes[2].furniture
    assert scenes[0].room == scenes[2].room
    placements = {tuple((o.category, o.position) for o in s.objects) for s in scenes}
    assert len(placements) == 3


@pytest.mark.parametrize('room_type', ROOM_TYPES)
def test_objects_rest_on_supports_and_nothing_interpenetrates(rooms, room_type):
    for s in SEEDS:
        scene = rooms[room_type, s]
        assert find_overlaps(scene, tolerance=0.001) == []
        for item in scene.items:
            base, j = support_part(scene, item, tolerance=0.01)
            if base is None:
                assert abs(item.position[2]) <= 0.01
            else:
                top = base.part_boxes()[j].z_range[1]
                assert abs(top - item.position[2]) <= 0.01


def test_every_desk_has_a_chair_facing_it(rooms):
    n = 0
    for (t, s), scene in rooms.items():
        chairs = [f for f in scene.furniture if f.category == 'chair']
        for desk in (f for f in scene.furniture if f.category == 'desk'):
            ok = False
            for chair in chairs:
                to_desk = np.asarray(desk.position[:2]) - chair.position[:2]
                in_front = np.dot(-to_desk, desk.facing()) > 0
                if (np.linalg.norm(to_desk) < 1.0 and in_front
                        and _angle_between(chair.facing(), to_desk) < 35):
                    ok = True
            assert ok, f'{scene.scene_id}: {desk.id} has no chair'
            n += 1
    assert n >= 20


def test_monitors_on_desks_face_a_chair(rooms):
    n = 0
    for scene in rooms.values():
        chairs = [f for f in scene.furniture if f.category == 'chair']
        for mon in (o for o in scene.objects if o.category == 'monitor'):
            if not scene.item(mon.support).category == 'desk':
                continue
            angles = [_angle_between(mon.facing(), np.asarray(c.position[:2]) - mon.position[:2])
                      for c in chairs if math.dist(c.position[:2], mon.position[:2]) < 1.8]
            assert angles and min(angles) < 30, f'{scene.scene_id}: {mon.id} faces no chair'
            n += 1
    assert n >= 20


def test_keyboards_lie_between_their_monitor_and_the_chair(rooms):
    for scene in rooms.values():
        chairs = [np.asarray(f.position[:2]) for f in scene.furniture if f.category == 'chair']
        for kb in (o for o in scene.objects if o.category == 'keyboard'):
            nearest = min(chairs, key=lambda c: np.linalg.norm(c - kb.position[:2]))
            assert np.linalg.norm(nearest - kb.position[:2]) < 0.9
            assert _angle_between(kb.facing(), nearest - kb.position[:2]) < 25


def test_sofas_face_the_tv_and_the_tv_faces_the_sofa(rooms):
    for s in SEEDS:
        scene = rooms['living_room', s]
        sofa = next(f for f in scene.furniture if f.category == 'sofa')
        tvs = [o for o in scene.objects if o.category == 'tv']
        assert len(tvs) == 1, scene.scene_id
        to_tv = np.asarray(tvs[0].position[:2]) - sofa.position[:2]
        assert _angle_between(sofa.facing(), to_tv) < 15
        assert _angle_between(tvs[0].facing(), -to_tv) < 15
        assert 2.0 <= np.linalg.norm(to_tv) <= 7.0


WALL_FURNITURE = ('desk', 'shelf', 'sofa', 'counter', 'bed', 'tv_stand', 'cabinet')


def test_wall_furniture_stands_with_its_back_to_a_wall(rooms):
    for scene in rooms.values():
        outline = np.asarray(scene.room.outline)
        for f in scene.furniture:
            if f.category in WALL_FURNITURE:
                back = np.asarray(f.position[:2]) - f.facing() * f.size[0] / 2.0
                assert distance_to_polygon_boundary(back, outline) < 0.05, (scene.scene_id, f.id)


def test_doorways_are_kept_free_of_furniture(rooms):
    from sim_bridge.geometry import rectangle_corners
    for scene in rooms.values():
        for door in scene.room.doors:
            a, b = (np.asarray(p) for p in wall_segments(scene.room)[door.wall])
            along = (b - a) / np.linalg.norm(b - a)
            inward = np.array([-along[1], along[0]])
            zone = rectangle_corners(a + along * door.offset + inward * 0.4,
                                     (door.width, 0.8), math.atan2(along[1], along[0]))
            for f in scene.furniture:
                if f.support == 'floor':
                    fp = rectangle_corners(f.position[:2], f.size[:2], f.yaw)
                    assert rectangles_overlap_depth(fp, zone) <= 1e-3, (scene.scene_id, f.id)
    assert DOOR_ZONE_DEPTH_M >= 0.8


def test_all_arrangement_categories_occur(rooms):
    seen = {o.category for scene in rooms.values() for o in scene.objects}
    assert set(ARRANGEMENT_CATEGORIES) <= seen


def test_rooms_hold_realistic_numbers_of_objects(rooms):
    counts = [len(scene.objects) for scene in rooms.values()]
    assert np.median(counts) >= 10 and max(counts) <= 60


def test_use_sites_do_not_leak_into_the_scene(rooms):
    scene = rooms['bedroom', 3]
    keys = set()

    def walk(node):
        if isinstance(node, dict):
            keys.update(node)
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)
    walk(scene_to_dict(scene))
    assert not any('site' in k or 'human' in k or 'person' in k for k in keys)
    assert not any('site' in name for name in vars(scene))


@pytest.mark.parametrize('args, message', [
    (('garage', 0), 'room_type'),
    (('office', -1), 'seed'),
    (('office', 1.5), 'seed'),
    (('office', 0, -2), 'arrangement'),
    (('office', True), 'seed'),
])
def test_bad_arguments(args, message):
    with pytest.raises(ValueError, match=message):
        generate_room(*args)


def test_generated_scenes_are_those_the_other_packages_were_built_on():
    """A change of any rule or draw changes the rooms the learners and evaluations used.

    If a change is intended, update the digest and say so in the commit message, so that
    the users of the data (ilcrf_node, perception_node) re-run what they measured.
    """
    import hashlib
    digest = hashlib.sha256()
    for room_type in ROOM_TYPES:
        for seed in (0, 7):
            digest.update(scene_to_json(generate_room(room_type, seed, 1)).encode())
    assert digest.hexdigest() == GENERATOR_DIGEST


GENERATOR_DIGEST = '7cb25f398a98af55d393dd6ce4c9fed379a713b9ad274995ce7e0999d85c7383'
