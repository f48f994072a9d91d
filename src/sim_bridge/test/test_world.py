"""PyBullet world of a scene: ground truth, editing, camera checks, stitching."""
import math

import numpy as np
import pytest

from sim_bridge.kinect import SimulatedKinect, look_at
from sim_bridge.room_generator import generate_room
from sim_bridge.scene_format import PART_LABELS, Item, Part, Room, Scene, SceneError
from sim_bridge.views import default_views
from sim_bridge.world import (NO_INSTANCE, NO_LABEL, CameraPoseError, SceneWorld,
                              check_camera_pose, stitch)


def _desk_scene():
    parts = (Part('tableTop', 'box', (0.7, 1.2, 0.03), (0.0, 0.0, 0.725)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (-0.3, -0.55, 0.355)),
             Part('tableLeg', 'box', (0.05, 0.05, 0.71), (0.3, 0.55, 0.355)),
             Part('tableDrawer', 'box', (0.5, 0.4, 0.14), (0.0, 0.3, 0.64)))
    desk = Item('desk_0', 'desk', (2.5, 1.5, 0.0), math.pi, (0.7, 1.2, 0.74), parts)
    book = Item('book_0', 'book', (2.5, 1.3, 0.74), 0.2, (0.25, 0.2, 0.06),
                (Part('book', 'box', (0.25, 0.2, 0.06), (0.0, 0.0, 0.03)),), 'desk_0')
    mug = Item('dishware_0', 'dishware', (2.45, 1.75, 0.74), 0.0, (0.09, 0.09, 0.11),
               (Part('dishware', 'cylinder', (0.09, 0.09, 0.11), (0.0, 0.0, 0.055)),), 'desk_0')
    room = Room('office', ((0.0, 0.0), (3.5, 0.0), (3.5, 3.0), (0.0, 3.0)), 2.6)
    return Scene('office_desk', room, (desk,), (book, mug), appearance_seed=2)


@pytest.fixture(scope='module')
def desk_world():
    world = SceneWorld(_desk_scene())
    yield world
    world.close()


def _camera(world, width=160, height=120, noise=False):
    return SimulatedKinect(world.client_id, width=width, height=height, noise=noise,
                           random_state=0)


def test_ground_truth_labels_match_the_bodies(desk_world):
    cam = _camera(desk_world)
    frame = cam.capture(look_at((1.0, 1.5, 1.5), (2.5, 1.5, 0.7)))
    gt = desk_world.ground_truth(frame)
    names = desk_world.instance_names
    seen = {PART_LABELS[v] for v in np.unique(gt.labels) if v != NO_LABEL}
    assert {'book', 'tableTop', 'floor', 'wall', 'dishware'} <= seen
    scene = desk_world.scene
    for k in np.unique(gt.instances[gt.instances >= 0]):
        name = names[k]
        mask = gt.instances == k
        labels = {PART_LABELS[v] for v in np.unique(gt.labels[mask])}
        pts = frame.points_world[mask]
        if name.startswith('wall'):
            assert labels == {'wall'}
            continue
        if name == 'floor':
            assert labels == {'floor'} and np.abs(pts[:, 2]).max() < 0.03
            continue
        item = scene.item(name)
        assert labels <= {p.label for p in item.parts}
        lo = np.min([b.corners_xy().min(axis=0) for b in item.part_boxes()], axis=0)
        hi = np.max([b.corners_xy().max(axis=0) for b in item.part_boxes()], axis=0)
        assert (pts[:, :2] > lo - 0.03).all() and (pts[:, :2] < hi + 0.03).all(), name
        assert (pts[:, 2] > item.position[2] - 0.03).all()
        assert (pts[:, 2] < item.position[2] + item.size[2] + 0.03).all()


def test_no_return_pixels_have_no_label(desk_world):
    cam = _camera(desk_world)
    frame = cam.capture(look_at((1.0, 1.5, 1.5), (2.5, 1.5, 0.7)))
    gt = desk_world.ground_truth(frame)
    assert (gt.labels[~frame.valid] == NO_LABEL).all()
    assert (gt.instances[~frame.valid] == NO_INSTANCE).all()
    assert (gt.labels[frame.valid] != NO_LABEL).all()


def test_add_and_remove_object_changes_the_truth():
    world = SceneWorld(_desk_scene())
    try:
        cam = _camera(world)
        pose = look_at((1.0, 1.5, 1.6), (2.5, 1.5, 0.7))
        phone = Item('phone_0', 'phone', (2.4, 1.45, 0.74), 0.0, (0.15, 0.07, 0.009),
                     (Part('phone', 'box', (0.15, 0.07, 0.009), (0.0, 0.0, 0.0045)),), 'desk_0')
        world.add_object(phone)
        gt = world.ground_truth(cam.capture(pose))
        phone_label = PART_LABELS.index('phone')
        assert (gt.labels == phone_label).sum() > 0
        with pytest.raises(SceneError, match='already in the scene'):
            world.add_object(phone)
        floating = Item('phone_1', 'phone', (2.4, 1.45, 0.9), 0.0, phone.size, phone.parts, 'desk_0')
        with pytest.raises(SceneError, match='does not rest on'):
            world.add_object(floating)
        world.remove_object('phone_0')
        gt = world.ground_truth(cam.capture(pose))
        assert (gt.labels == phone_label).sum() == 0
        with pytest.raises(KeyError, match='no object'):
            world.remove_object('phone_0')
        # the answer for furniture read as if the id did not exist
        with pytest.raises(KeyError, match="'desk_0' is furniture: only objects are removed"):
            world.remove_object('desk_0')
    finally:
        world.close()


def test_remove_refuses_an_object_that_supports_another():
    scene = _desk_scene()
    cup = Item('dishware_1', 'dishware', (2.5, 1.3, 0.80), 0.0, (0.08, 0.08, 0.1),
               (Part('dishware', 'cylinder', (0.08, 0.08, 0.1), (0.0, 0.0, 0.05)),), 'book_0')
    world = SceneWorld(Scene(scene.scene_id, scene.room, scene.furniture, scene.objects + (cup,)))
    try:
        with pytest.raises(SceneError, match="dishware_1 rest"):
            world.remove_object('book_0')
    finally:
        world.close()


@pytest.mark.parametrize('eye, message', [
    ((5.0, 1.0, 1.5), 'outside the room'),
    ((1.0, 1.0, -0.5), 'between floor and ceiling'),
    ((1.0, 1.0, 3.0), 'between floor and ceiling'),
    ((2.5, 1.5, 0.72), 'inside desk_0'),
])
def test_camera_poses_outside_the_room_are_refused(eye, message):
    pose = look_at(eye, (1.5, 1.5, 0.0) if eye[0] != 1.5 else (2.0, 1.0, 0.0))
    with pytest.raises(CameraPoseError, match=message):
        check_camera_pose(_desk_scene(), pose)


def test_camera_pose_must_be_a_rigid_transform():
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(CameraPoseError, match='not a rotation'):
        check_camera_pose(_desk_scene(), bad)
    with pytest.raises(CameraPoseError, match=r'\(4, 4\)'):
        check_camera_pose(_desk_scene(), np.eye(3))


@pytest.mark.parametrize('room_type', ['office', 'bedroom'])
def test_default_views_are_valid_and_see_the_room(room_type):
    scene = generate_room(room_type, 2, 0)
    views = default_views(scene)
    assert len(views) >= 6
    for pose in views:
        check_camera_pose(scene, pose)
        assert pose[2, 2] < 0.2   # looking level or down


def test_stitching_merges_views_and_keeps_labels(desk_world):
    cam = _camera(desk_world)
    poses = [look_at((1.0, 1.5, 1.5), (2.5, 1.5, 0.7)), look_at((1.2, 0.5, 1.5), (2.5, 1.5, 0.7))]
    frames = [cam.capture(p) for p in poses]
    truths = [desk_world.ground_truth(f) for f in frames]
    every = stitch(frames, truths, voxel_m=0.0)
    assert len(every.points) == sum(int(f.valid.sum()) for f in frames)
    assert set(np.unique(every.view)) == {0, 1}
    thin = stitch(frames, truths, voxel_m=0.02)
    assert 0 < len(thin.points) < len(every.points)
    keys = np.floor(thin.points / 0.02).astype(np.int64)
    assert len(np.unique(keys, axis=0)) == len(keys)
    assert thin.camera_to_world.shape == (2, 4, 4)
    # A point keeps the label of the pixel it came from.
    first = frames[0]
    ok = first.valid & (truths[0].labels != NO_LABEL)
    np.testing.assert_array_equal(every.labels[every.view == 0], truths[0].labels[ok])
    with pytest.raises(ValueError, match='equal non-zero lengths'):
        stitch(frames, truths[:1])
    with pytest.raises(ValueError, match='voxel_m'):
        stitch(frames, truths, voxel_m=-1)


def test_world_refuses_invalid_scenes():
    scene = _desk_scene()
    floating = Item('book_9', 'book', (2.5, 1.3, 1.5), 0.0, (0.2, 0.1, 0.03),
                    (Part('book', 'box', (0.2, 0.1, 0.03), (0.0, 0.0, 0.015)),), 'desk_0')
    bad = Scene(scene.scene_id, scene.room, scene.furniture, (floating,))
    with pytest.raises(SceneError):
        SceneWorld(bad)


def test_colours_vary_by_appearance_seed_and_are_deterministic():
    def rgb(seed):
        s = _desk_scene()
        world = SceneWorld(Scene(s.scene_id, s.room, s.furniture, s.objects, appearance_seed=seed))
        try:
            return _camera(world).capture(look_at((1.0, 1.5, 1.5), (2.5, 1.5, 0.7))).rgb
        finally:
            world.close()
    a, b, c = rgb(1), rgb(1), rgb(5)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a.astype(int) - c.astype(int)).mean() > 2


def test_free_spot_fails_clearly_when_the_room_is_full():
    from sim_bridge.views import free_spot
    scene = _desk_scene()
    # At desk height the desk (plus 15 cm) is not free; above it, it is.
    with pytest.raises(CameraPoseError, match='no free camera position'):
        free_spot(scene, (2.5, 1.5), height=0.7, max_radius=0.1)
    spot = free_spot(scene, (2.5, 1.5), height=0.7)
    assert abs(spot[0] - 2.5) > 0.35 + 0.15 - 1e-9 or abs(spot[1] - 1.5) > 0.6 + 0.15 - 1e-9
    check_camera_pose(scene, look_at((spot[0], spot[1], 0.7), (1.0, 1.0, 0.3)))
