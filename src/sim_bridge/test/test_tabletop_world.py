"""The demo room: what the Kinect sees of it, and its ground truth."""
import numpy as np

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
