"""The sim_bridge node's core: one world, one Kinect, thread-safe edits (no ROS here).

:class:`Simulator` holds the current world (a generated or loaded scene, or the small
tabletop demo room), the simulated Kinect and the camera pose. ``capture`` renders a frame
with its ground truth. Every edit (load or generate a scene, reset, move the camera, add or
remove an object) is checked first and raises a ``ValueError`` subclass saying what was
wrong, leaving the current world untouched; the node turns that into ``success=False``.

Heavy edits (building a new world) happen outside the lock, so that a thread capturing
frames keeps going while another serves a request; only the swap is locked.
"""
from __future__ import annotations

import threading
from typing import NamedTuple

import numpy as np

from sim_bridge.kinect import KinectFrame, SimulatedKinect, look_at
from sim_bridge.room_generator import generate_room
from sim_bridge.scene_format import (Scene, SceneError, item_from_dict, load_scene,
                                     parse_json, scene_from_json, scene_to_json)
from sim_bridge.stability import (DEFAULT_DURATION_S, DEFAULT_MAX_DISPLACEMENT_M,
                                  StabilityResult, check_stability)
from sim_bridge.tabletop_world import TabletopWorld
from sim_bridge.views import default_views
from sim_bridge.world import (NO_INSTANCE, NO_LABEL, CameraPoseError, GroundTruth, SceneWorld,
                              part_label_index)

#: Scene id of the tabletop demo room (it has no scene file).
TABLETOP_SCENE_ID = 'tabletop_demo'
#: Object edits (adds and removes) after which the world is rebuilt from its scene. PyBullet
#: frees the shapes of a removed body only when its client disconnects (about 9 KiB per
#: remove and add of a two-part object), and the world keeps the instance name of every
#: object it ever held; rebuilding bounds both (a rebuild takes about 0.05 s).
REBUILD_AFTER_EDITS = 100
# The tabletop demo's object names as part labels (the mug is dishware, the box a food box).
_TABLETOP_LABELS = {'floor': 'floor', 'wall': 'wall', 'tableTop': 'tableTop',
                    'tableLeg': 'tableLeg', 'book': 'book', 'mug': 'dishware', 'box': 'food'}


class Capture(NamedTuple):
    """A Kinect frame and its ground truth, from the world as it was at capture time.

    Attributes
    ----------
    frame : KinectFrame
    truth : GroundTruth
    scene_id : str
    scene_json : str
        The scene in the scene format ('' for the tabletop demo).
    instance_names : tuple of str
    """

    frame: KinectFrame
    truth: GroundTruth
    scene_id: str
    scene_json: str
    instance_names: tuple


class _TabletopAdapter:
    """The foundation's tabletop world with the ground-truth interface of SceneWorld."""

    def __init__(self):
        self.world = TabletopWorld()
        self.client_id = self.world.client_id
        self.scene = None
        names, self._lut = [], {}
        counts = {}
        for uid, name in sorted(self.world.part_names.items()):
            k = counts.get(name, 0)
            counts[name] = k + 1
            names.append(f'{name}_{k}')
            self._lut[uid] = (part_label_index(_TABLETOP_LABELS[name]), len(names) - 1)
        self.instance_names = names

    def ground_truth(self, frame):
        """Per-pixel labels and instances of a frame (as SceneWorld.ground_truth)."""
        labels = np.full(frame.body_uid.shape, NO_LABEL, dtype=np.uint16)
        instances = np.full(frame.body_uid.shape, NO_INSTANCE, dtype=np.int32)
        for uid, (label, instance) in self._lut.items():
            mask = (frame.body_uid == uid) & frame.valid
            labels[mask] = label
            instances[mask] = instance
        return GroundTruth(labels, instances)

    def check_camera_pose(self, camera_to_world):
        """The demo room's camera check (as SceneWorld.check_camera_pose)."""
        return self.world.check_camera_pose(camera_to_world)

    def close(self):
        """Disconnect the demo world's client."""
        self.world.close()


class Simulator:
    """The world the node renders.

    Parameters
    ----------
    camera_eye, camera_target : (3,) float, metres
        Initial camera of the tabletop demo room (checked as :meth:`check_camera` checks
        it there).
    noise : bool
        Kinect depth noise and quantisation.
    seed : int
        Seed of the depth noise.
    textures : bool
        Procedural textures on large surfaces of generated and loaded scenes (about 15 %
        of the render time).
    rebuild_after_edits : int >= 1
        Rebuild the world from its scene after this many :meth:`add_object` and
        :meth:`remove_object` calls (see ``REBUILD_AFTER_EDITS``), so that editing one scene
        for hours does not grow the memory.
    """

    def __init__(self, camera_eye=(0.3, -0.3, 1.6), camera_target=(2.0, 0.0, 0.74), noise=True,
                 seed=0, textures=True, rebuild_after_edits=REBUILD_AFTER_EDITS):
        if isinstance(rebuild_after_edits, bool) or not isinstance(rebuild_after_edits, int) \
                or rebuild_after_edits < 1:
            raise ValueError(f'rebuild_after_edits: expected an integer >= 1, got {rebuild_after_edits!r}')
        self.rebuild_after_edits = rebuild_after_edits
        self._edits = 0
        self.noise = bool(noise)
        self.textures = bool(textures)
        self.seed = int(seed)
        self._lock = threading.Lock()
        self._initial_camera = (tuple(camera_eye), tuple(camera_target))
        self._world = _TabletopAdapter()
        try:
            # a NaN eye was a NaN pose; one inside the table rendered the inside of the table
            self._pose = self.check_camera(camera_eye, camera_target)
        except CameraPoseError:
            self._world.close()
            raise
        self._kinect = self._new_kinect(self._world)
        self._scene_json = ''

    def _new_kinect(self, world):
        return SimulatedKinect(world.client_id, noise=self.noise, random_state=self.seed)

    # ------------------------------------------------------------------ reading

    @property
    def scene(self):
        """The current Scene, or None for the tabletop demo."""
        return self._world.scene

    @property
    def scene_id(self) -> str:
        """Id of the current scene (``'tabletop_demo'`` for the demo room)."""
        return self.scene.scene_id if self.scene is not None else TABLETOP_SCENE_ID

    @property
    def scene_json(self) -> str:
        """The current scene as JSON ('' for the demo room)."""
        return self._scene_json

    @property
    def intrinsics(self):
        """The Kinect's pinhole intrinsics."""
        return self._kinect.intrinsics

    @property
    def camera_pose(self) -> np.ndarray:
        """(4, 4) optical-frame pose in the world."""
        return self._pose.copy()

    def capture(self) -> Capture:
        """Render a frame and its ground truth."""
        with self._lock:
            frame = self._kinect.capture(self._pose)
            truth = self._world.ground_truth(frame)
            return Capture(frame, truth, self.scene_id, self._scene_json,
                           tuple(self._world.instance_names))

    # ------------------------------------------------------------------ editing

    def _swap(self, world, scene_json, pose):
        kinect = self._new_kinect(world)
        with self._lock:
            old = self._world
            self._world, self._kinect, self._scene_json, self._pose = world, kinect, scene_json, pose
            self._edits = 0
        old.close()

    def _count_edit(self):
        """Count an object edit; rebuild the world from its scene after ``rebuild_after_edits``.

        Called with the lock held, so that no edit falls between the build and the swap. The
        Kinect renders from the new client and keeps its noise generator; the rebuilt world is
        the one :meth:`load` would build from the scene as edited.
        """
        self._edits += 1
        if self._edits >= self.rebuild_after_edits:
            self._rebuild(self._world.scene)

    def _rebuild(self, scene):
        """Swap in a world built from ``scene`` (lock held); the Kinect keeps its noise."""
        world = SceneWorld(scene, textures=self.textures)
        old, self._world, self._edits = self._world, world, 0
        self._kinect.client_id = world.client_id
        old.close()

    def _edit(self, change, *args):
        """Apply an object edit of the world (lock held), whole or not at all.

        The world's own refusals (SceneError, KeyError) come before it changes anything. Any
        other error may come half-way (the scene edited, its body not yet made): the world is
        then rebuilt from the scene as it was before the edit, and the error passed on.
        """
        before = self._world.scene
        try:
            change(*args)
        except (SceneError, KeyError):
            raise
        except Exception:
            self._rebuild(before)
            raise
        self._scene_json = scene_to_json(self._world.scene)
        self._count_edit()

    def load(self, scene: Scene) -> str:
        """Replace the world by a scene; the camera goes to a view of the new room.

        Returns
        -------
        str
            What was done, for the service's message.

        Raises
        ------
        SceneError
            When the scene is invalid (the current world stays).
        """
        world = SceneWorld(scene, textures=self.textures)   # validates; built outside the lock
        try:
            views = default_views(scene)
        except CameraPoseError:
            world.close()
            raise
        # The first corner view looks across the whole room; the turning ones see one wall.
        pose = views[min(len(views) - 1, 6)]
        self._swap(world, scene_to_json(scene), pose)
        eye = pose[:3, 3]
        return (f'loaded {scene.scene_id}: {len(scene.furniture)} furniture, '
                f'{len(scene.objects)} objects; camera at ({eye[0]:.2f}, {eye[1]:.2f}, '
                f'{eye[2]:.2f}) m')

    def load_file(self, path) -> str:
        """Load a scene file (see :meth:`load`); raises SceneError (naming ``path`` when the
        file cannot be read)."""
        try:
            scene = load_scene(path)
        except OSError as exc:
            raise SceneError(f'path: cannot read the scene file {str(path)!r}: '
                             f'{exc.strerror or exc}') from exc
        return self.load(scene)

    def load_json(self, text: str) -> str:
        """Load a scene given as JSON text (see :meth:`load`)."""
        return self.load(scene_from_json(text))

    def generate(self, room_type: str, seed: int, arrangement: int = 0) -> str:
        """Generate a room and load it; raises ValueError on bad arguments."""
        return self.load(generate_room(room_type, seed, arrangement))

    def reset(self) -> str:
        """Rebuild the current scene from its description (objects back where they were
        when it was loaded or last edited), or the tabletop demo with its first camera."""
        if self.scene is None:
            world = _TabletopAdapter()
            eye, target = self._initial_camera
            self._swap(world, '', look_at(np.asarray(eye, dtype=float),
                                          np.asarray(target, dtype=float)))
            return f'rebuilt {TABLETOP_SCENE_ID}'
        scene = self.scene
        world = SceneWorld(scene, textures=self.textures)
        self._swap(world, scene_to_json(scene), self._pose)
        return f'rebuilt {scene.scene_id}'

    def check_camera(self, eye, target) -> np.ndarray:
        """The pose of a camera at ``eye`` looking at ``target``, if it is allowed here.

        Raises
        ------
        CameraPoseError
            Outside the room, below the floor, above the ceiling (the walls' top in the
            tabletop demo room) or inside furniture (the table and its objects there), a
            point that is not finite, or a degenerate direction.
        """
        return self._checked_pose(self._world, eye, target)

    @staticmethod
    def _checked_pose(world, eye, target) -> np.ndarray:
        """:meth:`check_camera` in ``world``."""
        for name, point in (('eye', eye), ('target', target)):
            point = np.asarray(point, dtype=float)
            if point.shape != (3,) or not np.isfinite(point).all():
                raise CameraPoseError(f'{name}: expected [x, y, z] finite metres, got '
                                      f'{point.tolist()}')
        try:
            pose = look_at(np.asarray(eye, dtype=float), np.asarray(target, dtype=float))
        except ValueError as exc:
            raise CameraPoseError(str(exc)) from None
        return world.check_camera_pose(pose)

    def move_camera(self, eye, target) -> str:
        """Move the camera (see :meth:`check_camera`).

        The pose is checked outside the lock (a frame may be rendering) and stored only if
        the world it was checked in is still the current one; otherwise it is checked again
        in the new world (a scene loaded meanwhile by another thread would else get a camera
        checked in the old room: outside its walls or inside its furniture).
        """
        while True:
            world = self._world
            pose = self._checked_pose(world, eye, target)
            with self._lock:
                if self._world is world:
                    self._pose = pose
                    break
        e = pose[:3, 3]
        return f'camera at ({e[0]:.2f}, {e[1]:.2f}, {e[2]:.2f}) m'

    def add_object(self, item_json: str) -> str:
        """Add one object given as an item of the scene format (JSON object).

        Raises
        ------
        SceneError
            When there is no scene (tabletop demo), the JSON is malformed, the class is not
            an object class, or the object floats or overlaps something.
        """
        if self.scene is None:
            raise SceneError('add_object: the tabletop demo has no scene; load or generate '
                             'a scene first')
        item = item_from_dict(parse_json(item_json, 'item'), 'object')
        with self._lock:
            self._edit(self._world.add_object, item)
        return f'added {item.id} ({item.category}) on {item.support}'

    def remove_object(self, object_id: str) -> str:
        """Remove an object by id; raises SceneError or KeyError."""
        if self.scene is None:
            raise SceneError('remove_object: the tabletop demo has no scene objects to remove')
        with self._lock:
            self._edit(self._world.remove_object, object_id)
        return f'removed {object_id}'

    def check_stability(self, position, quaternion, object_id=None, points=None,
                        duration_s=DEFAULT_DURATION_S,
                        max_displacement_m=DEFAULT_MAX_DISPLACEMENT_M) -> StabilityResult:
        """Drop test in the current scene (see :func:`sim_bridge.stability.check_stability`);
        the rendered world is not touched.

        Raises
        ------
        SceneError
            For the tabletop demo, which has no scene.
        ValueError, KeyError
            As :func:`sim_bridge.stability.check_stability`.
        """
        scene = self.scene
        if scene is None:
            raise SceneError('check_placement_stability: the tabletop demo has no scene; load '
                             'or generate a scene first')
        return check_stability(scene, position, quaternion, object_id=object_id, points=points,
                               duration_s=duration_s, max_displacement_m=max_displacement_m)

    def close(self):
        """Release the PyBullet client."""
        with self._lock:
            self._world.close()
