"""The demo room: what the Kinect sees of it, and its ground truth."""
import numpy as np
import pytest

from sim_bridge.kinect import SimulatedKinect, look_at
from sim_bridge.tabletop_world import TABLE_HEIGHT_M, TabletopWorld


def test_every_object_is_seen_on_the_table_from_the_default_view():
    with TabletopWorld() as world:
        kinect = SimulatedKinect(world.client_id, noise=False)
        eye, target = world.default_camera_eye_target()
        frame = kinect.capture(look_at(eye, target))
        for obj in world.objects:
            mask = (frame.body_uid == obj.body_uid) & frame.valid
            assert mask.sum() > 200, obj.name
            pts = frame.points_world[mask]
            # Seen points lie on the object's box (no noise here).
            lo = np.asarray(obj.position) - np.asarray(obj.size) / 2 - 0.01
            hi = np.asarray(obj.position) + np.asarray(obj.size) / 2 + 0.01
            assert ((pts >= lo) & (pts <= hi)).all(axis=1).mean() > 0.98, obj.name
            assert pts[:, 2].min() > TABLE_HEIGHT_M - 0.01
        labels = {world.part_names[int(u)] for u in np.unique(frame.body_uid[frame.valid]) if u >= 0}
        assert {'floor', 'wall', 'tableTop', 'tableLeg', 'book', 'mug', 'box'} <= labels


def test_close_is_idempotent():
    world = TabletopWorld()
    world.close()
    world.close()
    assert world.client_id is None


def test_the_default_view_is_an_accepted_camera_pose():
    with TabletopWorld() as world:
        pose = look_at(*world.default_camera_eye_target())
        np.testing.assert_array_equal(world.check_camera_pose(pose), pose)


@pytest.mark.parametrize('eye, words', [
    ((10.0, 0.0, 1.5), 'outside the tabletop demo room'),
    ((3.3, 0.0, 1.5), 'outside the tabletop demo room'),        # behind the wall at x = 3.2
    ((0.0, 2.5, 1.5), 'outside the tabletop demo room'),        # behind the wall at y = 2.2
    ((0.0, 0.0, -0.5), 'not between the floor and the top of the walls'),
    ((0.0, 0.0, 4.0), 'not between the floor and the top of the walls'),
    # within the walls' 0-2.5 m, closer than the clearance: the message gives the accepted range
    ((0.0, 0.0, 0.03), r'not between the floor and the top of the walls of the tabletop demo '
                       r'room \(z 0.05 to 2.45 m\)'),
    ((2.0, 0.0, 0.73), 'inside the tableTop'),
    ((2.0, 0.15, 0.8), 'inside the mug'),
    ((2.55, 0.3, 0.3), 'inside the tableLeg'),
])
def test_a_camera_the_demo_room_cannot_hold_is_refused_naming_why(eye, words):
    # every one was accepted: the camera rendered the inside of a box or the room from behind
    from sim_bridge.world import CameraPoseError
    with TabletopWorld() as world:
        with pytest.raises(CameraPoseError, match=f'camera at .* m is {words}'):
            world.check_camera_pose(look_at(eye, np.add(eye, (1.0, 0.5, -0.3))))


def test_a_pose_that_is_no_rigid_transform_is_refused():
    from sim_bridge.world import CameraPoseError
    with TabletopWorld() as world:
        pose = look_at(*world.default_camera_eye_target())
        pose[0, 3] = np.nan
        with pytest.raises(CameraPoseError, match='expected a finite'):
            world.check_camera_pose(pose)
