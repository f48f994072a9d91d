"""The node's core: capture with truth, scene loading and edits, bad input refused."""
import json
import threading

import numpy as np
import pybullet as pb
import pytest

from sim_bridge.kinect import look_at
from sim_bridge.room_generator import generate_room
from sim_bridge.scene_format import PART_LABELS, SceneError, save_scene, scene_to_dict
from sim_bridge.simulator import TABLETOP_SCENE_ID, Simulator
from sim_bridge.world import NO_LABEL, CameraPoseError


@pytest.fixture()
def sim():
    s = Simulator(noise=False)
    yield s
    s.close()


def test_tabletop_demo_has_ground_truth(sim):
    cap = sim.capture()
    assert cap.scene_id == TABLETOP_SCENE_ID and cap.scene_json == ''
    seen = {PART_LABELS[v] for v in np.unique(cap.truth.labels) if v != NO_LABEL}
    assert {'tableTop', 'book', 'dishware', 'food', 'floor', 'wall'} <= seen
    assert cap.truth.labels.shape == cap.frame.depth.shape


def test_generate_then_edit_then_reset(sim):
    message = sim.generate('office', 3, 1)
    assert 'office_seed3_arr1' in message and sim.scene_id == 'office_seed3_arr1'
    cap = sim.capture()
    assert json.loads(cap.scene_json)['scene_id'] == 'office_seed3_arr1'
    assert np.isfinite(cap.frame.depth).mean() > 0.3
    victim = next(o for o in sim.scene.objects
                  if not any(i.support == o.id for i in sim.scene.items))
    sim.remove_object(victim.id)
    assert victim.id not in sim.scene_json
    item = scene_to_dict(generate_room('office', 3, 1))['objects']
    again = next(d for d in item if d['id'] == victim.id)
    sim.add_object(json.dumps(again))
    assert victim.id in sim.scene_json
    assert 'rebuilt office_seed3_arr1' == sim.reset()


def test_bad_edits_leave_the_world_unchanged(sim, tmp_path):
    sim.generate('kitchen', 1, 0)
    before = sim.scene_json
    with pytest.raises(SceneError, match='malformed JSON'):
        sim.add_object('{"id": ')
    with pytest.raises(SceneError, match='unknown object class'):
        sim.add_object(json.dumps(scene_to_dict(sim.scene)['furniture'][0]))
    obj = scene_to_dict(sim.scene)['objects'][0]
    with pytest.raises(SceneError, match='already in the scene'):
        sim.add_object(json.dumps(obj))
    obj = dict(obj, id='floating_1', position=[obj['position'][0], obj['position'][1], 2.0])
    with pytest.raises(SceneError):
        sim.add_object(json.dumps(obj))
    with pytest.raises(KeyError):
        sim.remove_object('no_such_object')
    with pytest.raises(ValueError, match='room_type'):
        sim.generate('garage', 0)
    bad = tmp_path / 'bad.json'
    bad.write_text('{"format": "hallucinated-humans-scene"}')
    with pytest.raises(SceneError, match='missing field'):
        sim.load_file(bad)
    with pytest.raises(CameraPoseError, match='outside the room'):
        sim.move_camera((50.0, 0.0, 1.5), (0.0, 0.0, 0.0))
    with pytest.raises(CameraPoseError, match='coincide'):
        sim.move_camera((1.0, 1.0, 1.0), (1.0, 1.0, 1.0))
    # NaN was refused as 'camera_to_world: expected a finite (4, 4) transform, got shape (4, 4)'
    with pytest.raises(CameraPoseError, match=r'eye: expected \[x, y, z\] finite metres'):
        sim.move_camera((np.nan, 1.0, 1.0), (1.0, 2.0, 1.0))
    with pytest.raises(SceneError, match='item: JSON nested deeper'):
        sim.add_object('[' * 100_000)
    assert sim.scene_json == before


def test_load_file_and_move_camera(sim, tmp_path):
    scene = generate_room('bedroom', 2, 0)
    path = save_scene(scene, tmp_path / 'b.json')
    assert 'bedroom_seed2_arr0' in sim.load_file(path)
    (x0, y0), (x1, y1) = scene.room.extent()
    middle = ((x0 + x1) / 2, (y0 + y1) / 2)
    eye = (x0 + 0.5, y0 + 0.5, 1.5) if scene.room.contains([(x0 + 0.5, y0 + 0.5)])[0] else (
        x1 - 0.5, y1 - 0.5, 1.5)
    sim.move_camera(eye, (middle[0], middle[1], 0.5))
    np.testing.assert_allclose(sim.camera_pose[:3, 3], eye)


def test_capture_continues_while_a_scene_is_built(sim):
    frames = []
    stop = threading.Event()

    def grab():
        while not stop.is_set():
            frames.append(sim.capture().scene_id)
    thread = threading.Thread(target=grab)
    thread.start()
    try:
        sim.generate('living_room', 4, 0)
    finally:
        stop.set()
        thread.join()
    assert frames and set(frames) <= {TABLETOP_SCENE_ID, 'living_room_seed4_arr0'}



def _leaf_object(sim):
    """An object of the current scene that nothing rests on, as scene-format JSON (a dict)."""
    supports = {i.support for i in sim.scene.items}
    leaf = next(o for o in sim.scene.objects if o.id not in supports)
    return next(d for d in scene_to_dict(sim.scene)['objects'] if d['id'] == leaf.id)


def _shapes_held(sim):
    """How many collision shapes the world's PyBullet client holds (a new shape's index)."""
    return pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.01, physicsClientId=sim._world.client_id)


def test_editing_one_scene_for_long_keeps_the_world_bounded():
    # PyBullet keeps the shapes of a removed body until its client disconnects (about 9 KiB
    # per remove and add of a two-part object), and the world kept the instance name of every
    # object ever added: both grew with every edit of a scene, for as long as the node ran
    sim = Simulator(noise=False, rebuild_after_edits=20)
    try:
        sim.generate('office', 3, 1)
        leaf = _leaf_object(sim)
        names, shapes = len(sim.capture().instance_names), _shapes_held(sim)
        for k in range(3 * 20 + 1):
            sim.remove_object(leaf['id'])
            leaf = dict(leaf, id=f'{leaf["category"]}_edit{k}')
            sim.add_object(json.dumps(leaf))
        cap = sim.capture()
        assert len(cap.instance_names) <= names + 20
        assert _shapes_held(sim) <= shapes + 20 * len(leaf['parts']) + 1
        assert sim.scene.objects[-1].id == leaf['id'] and leaf['id'] in cap.instance_names
        # the rebuilt world is the scene as edited: seen from a camera on the edited object,
        # depth and labels are those of a world loaded afresh from the scene
        centre = np.asarray(leaf['position'])
        fresh = Simulator(noise=False)
        try:
            fresh.load_json(sim.scene_json)
            for yaw in np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False):   # a view the room allows
                eye = centre + (1.0 * np.cos(yaw), 1.0 * np.sin(yaw), 0.8)
                try:
                    sim.move_camera(eye, centre)
                    break
                except CameraPoseError:
                    continue
            fresh.move_camera(eye, centre)
            ours, theirs = sim.capture(), fresh.capture()
            assert np.array_equal(ours.frame.depth, theirs.frame.depth, equal_nan=True)
            assert np.array_equal(ours.truth.labels, theirs.truth.labels)
            seen = {ours.instance_names[i] for i in np.unique(ours.truth.instances) if i >= 0}
            assert leaf['id'] in seen
        finally:
            fresh.close()
    finally:
        sim.close()


def test_rebuild_after_edits_is_checked():
    with pytest.raises(ValueError, match='rebuild_after_edits: expected an integer >= 1'):
        Simulator(rebuild_after_edits=0)


def test_an_edit_that_fails_half_way_leaves_the_scene_as_it_was(monkeypatch):
    """A bug after the world took the edited scene, before it made the body: the world is
    rebuilt from the scene before the edit (it used to keep an object it never showed)."""
    sim = Simulator(noise=False)
    try:
        sim.generate('office', 3, 1)
        leaf = _leaf_object(sim)

        def fail(*args, **kwargs):
            raise RuntimeError('injected half-way failure')

        sim.remove_object(leaf['id'])
        before_json, before_ids = sim.scene_json, [o.id for o in sim.scene.objects]
        monkeypatch.setattr(sim._world, '_add_item', fail)   # this world's, not the rebuilt one's
        with pytest.raises(RuntimeError, match='injected'):
            sim.add_object(json.dumps(leaf))
        monkeypatch.undo()
        assert [o.id for o in sim.scene.objects] == before_ids and sim.scene_json == before_json
        assert leaf['id'] not in sim.capture().instance_names
        assert 'added' in sim.add_object(json.dumps(leaf))    # the world still edits
        assert leaf['id'] in sim.capture().instance_names
        monkeypatch.setattr('sim_bridge.world.pb.removeBody', fail)
        with pytest.raises(RuntimeError, match='injected'):
            sim.remove_object(leaf['id'])
        monkeypatch.undo()
        assert leaf['id'] in [o.id for o in sim.scene.objects]
        assert leaf['id'] in sim.capture().instance_names
    finally:
        sim.close()


def test_the_demo_room_refuses_a_camera_it_cannot_hold_and_keeps_the_old_one(sim):
    # only a non-finite or degenerate pose was refused in the demo room; inside the table
    # or behind a wall was accepted
    before = sim.camera_pose
    for eye, words in (((2.0, 0.0, 0.73), 'inside the tableTop'),
                       ((6.0, 0.0, 1.5), 'outside the tabletop demo room'),
                       ((np.nan, 0.0, 1.5), r'eye: expected \[x, y, z\] finite')):
        with pytest.raises(CameraPoseError, match=words):
            sim.move_camera(eye, (2.0, 0.5, 0.0))
        np.testing.assert_array_equal(sim.camera_pose, before)
    assert 'camera at (1.00, -1.00, 1.50) m' == sim.move_camera((1.0, -1.0, 1.5), (2.0, 0.0, 0.74))
    assert 'rebuilt tabletop_demo' == sim.reset()    # and the first camera again
    np.testing.assert_allclose(sim.camera_pose[:3, 3], (0.3, -0.3, 1.6))


@pytest.mark.parametrize('eye, words', [((np.nan, 0.0, 1.6), 'eye: expected'),
                                        ((2.0, 0.0, 0.73), 'inside the tableTop'),
                                        ((3.0, 0.5, 0.74), 'coincide')])
def test_a_start_camera_the_demo_room_cannot_hold_is_refused(eye, words):
    # NaN made a NaN pose, rendered into frames of no point
    with pytest.raises(CameraPoseError, match=words):
        Simulator(camera_eye=eye, camera_target=(3.0, 0.5, 0.74), noise=False)


def test_a_camera_checked_in_a_room_another_thread_replaced_is_checked_again(sim, monkeypatch):
    # move_camera checks outside the lock: a scene loaded between the check and the store
    # got a camera checked in the old room (here: beyond the new room's walls)
    sim.generate('office', 1, 0)
    (x0, y0), (x1, y1) = generate_room('kitchen', 2, 0).room.extent()
    eye, target = (x1 + 0.5, (y0 + y1) / 2, 1.5), (x0, (y0 + y1) / 2, 0.8)
    office = sim._world
    office.check_camera_pose(look_at(np.asarray(eye), np.asarray(target)))  # the office holds it
    real = office.check_camera_pose

    def load_meanwhile(pose):
        checked = real(pose)
        sim.generate('kitchen', 2, 0)   # another thread's load_scene, in the window
        return checked
    monkeypatch.setattr(office, 'check_camera_pose', load_meanwhile)
    with pytest.raises(CameraPoseError, match='outside'):
        sim.move_camera(eye, target)
    assert sim.scene_id == 'kitchen_seed2_arr0'
    assert sim.camera_pose[:3, 3][0] < x1     # the kitchen's own view, not the office's camera
