"""A scene file as a PyBullet world, with per-pixel ground truth for the simulated Kinect.

Each item becomes one multi-body with one link per part (the first part is the base, part
j > 0 is link j - 1, fixed joints), so PyBullet's segmentation mask (body uid, link index)
tells the part label and the object instance of every pixel. Walls (one body per wall
piece, split around doors) and the floor are built from the room outline. Colours follow
the part's class with per-instance variation drawn from the scene's ``appearance_seed``;
large surfaces (floor, walls, table tops, fabrics) also get a procedural texture.
"""
from __future__ import annotations

import colorsys
import math
import struct
import tempfile
import zlib
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pybullet as pb

from sim_bridge.geometry import points_in_polygon
from sim_bridge.kinect import KinectFrame
from sim_bridge.scene_format import (PART_LABELS, Item, Scene, SceneError, validate_scene,
                                     wall_segments)

#: Label index of a pixel without a return (as in scene_interfaces/SceneGroundTruth).
NO_LABEL = np.iinfo(np.uint16).max
#: Instance index of a pixel without a return.
NO_INSTANCE = -1
WALL_THICKNESS_M = 0.1

# Base colour of each part class, RGB in [0, 1].
_CLASS_RGB = {
    'wall': (0.86, 0.85, 0.80), 'floor': (0.55, 0.45, 0.35), 'tableTop': (0.58, 0.40, 0.24),
    'tableLeg': (0.36, 0.26, 0.16), 'tableDrawer': (0.66, 0.52, 0.36),
    'chairBackRest': (0.22, 0.28, 0.50), 'chairBase': (0.28, 0.28, 0.34),
    'chairBack': (0.16, 0.16, 0.22), 'sofaBase': (0.50, 0.32, 0.30), 'sofaArm': (0.44, 0.28, 0.27),
    'sofaBackRest': (0.55, 0.36, 0.34), 'bed': (0.82, 0.80, 0.84), 'bedSide': (0.46, 0.31, 0.20),
    'quilt': (0.32, 0.46, 0.66), 'pillow': (0.95, 0.94, 0.90), 'shelfRack': (0.68, 0.53, 0.37),
    'monitor': (0.08, 0.08, 0.10), 'keyboard': (0.16, 0.16, 0.17), 'cpuTop': (0.22, 0.22, 0.24),
    'cpuFront': (0.32, 0.32, 0.34), 'cpuSide': (0.26, 0.26, 0.28), 'printerFront': (0.86, 0.86, 0.86),
    'printerSide': (0.76, 0.76, 0.77), 'book': (0.70, 0.16, 0.16), 'paper': (0.97, 0.97, 0.96),
    'laptop': (0.62, 0.62, 0.64), 'clean_tool': (0.20, 0.60, 0.85), 'mouse': (0.12, 0.12, 0.13),
    'pen': (0.10, 0.20, 0.70), 'decoration': (0.30, 0.62, 0.35), 'dishware': (0.93, 0.93, 0.90),
    'pan': (0.18, 0.18, 0.19), 'cushion': (0.80, 0.55, 0.25), 'tv': (0.05, 0.05, 0.06),
    'desk_light': (0.85, 0.82, 0.70), 'floor_light': (0.80, 0.78, 0.68), 'utensil': (0.72, 0.72, 0.75),
    'food': (0.90, 0.55, 0.15), 'shoe': (0.30, 0.20, 0.12), 'remote_control': (0.10, 0.10, 0.11),
    'phone': (0.06, 0.06, 0.08)}
# Classes whose instances differ in hue (books, cushions, ...), not only in shade.
_ANY_HUE = {'book', 'cushion', 'decoration', 'food', 'quilt', 'clean_tool', 'chairBackRest',
            'sofaBase', 'sofaArm', 'sofaBackRest', 'dishware', 'shoe'}
# Texture pattern per class; other classes are plain.
_TEXTURES = {'floor': 'planks', 'tableTop': 'grain', 'shelfRack': 'grain', 'bedSide': 'grain',
             'tableDrawer': 'grain', 'wall': 'plaster', 'quilt': 'weave', 'sofaBase': 'weave',
             'sofaBackRest': 'weave', 'sofaArm': 'weave', 'bed': 'weave'}


def part_label_index(label: str) -> int:
    """Index of a part label in :data:`sim_bridge.scene_format.PART_LABELS`."""
    return PART_LABELS.index(label)


class GroundTruth(NamedTuple):
    """Per-pixel truth of one Kinect frame.

    Attributes
    ----------
    labels : (h, w) uint16
        Index into ``PART_LABELS``; :data:`NO_LABEL` where the sensor has no return.
    instances : (h, w) int32
        Index into the world's ``instance_names``; -1 where there is no return.
    """

    labels: np.ndarray
    instances: np.ndarray


class LabelledCloud(NamedTuple):
    """Several views stitched into one world-frame cloud with per-point truth.

    Attributes
    ----------
    points : (n, 3) float32, metres, world frame
    rgb : (n, 3) uint8
    labels : (n,) uint16
        Index into ``PART_LABELS``.
    instances : (n,) int32
        Index into ``instance_names``.
    view : (n,) uint16
        Which view each point came from.
    camera_to_world : (k, 4, 4) float64
        The poses of the k views.
    """

    points: np.ndarray
    rgb: np.ndarray
    labels: np.ndarray
    instances: np.ndarray
    view: np.ndarray
    camera_to_world: np.ndarray


class CameraPoseError(ValueError):
    """A camera pose outside the room or inside furniture."""


def _quat_z(yaw):
    return pb.getQuaternionFromEuler((0.0, 0.0, yaw))


def _jitter_rgb(label, rng):
    r, g, b = _CLASS_RGB[label]
    h, s, v = colorsys.rgb_to_hsv(r, g, b)
    if label in _ANY_HUE:
        h = rng.uniform()
        s = np.clip(s + rng.uniform(-0.15, 0.2), 0.1, 0.9)
    v = float(np.clip(v * rng.uniform(0.85, 1.15), 0.03, 1.0))
    return colorsys.hsv_to_rgb(h, s, v)


def _texture_image(pattern, rng, size=64):
    """A small grey-level pattern (uint8 RGB), multiplied with the part's colour."""
    y, x = np.mgrid[0:size, 0:size] / size
    if pattern == 'planks':
        plank = np.floor(y * 4)
        img = 0.8 + 0.15 * np.sin(2 * np.pi * (x * 3 + plank * 0.37) + 6 * y) + 0.1 * (plank % 2)
        img[(y * 4) % 1 < 0.04] = 0.45
    elif pattern == 'grain':
        img = 0.85 + 0.12 * np.sin(2 * np.pi * (9 * y + 0.6 * np.sin(2 * np.pi * x)))
    elif pattern == 'weave':
        img = 0.85 + 0.12 * ((np.floor(x * 16) + np.floor(y * 16)) % 2)
    else:   # plaster: soft blotches
        phase = rng.uniform(0, 2 * np.pi, size=3)
        img = (0.93 + 0.02 * np.sin(2 * np.pi * 2 * x + phase[0]) * np.sin(2 * np.pi * 3 * y + phase[1])
               + 0.015 * np.sin(2 * np.pi * 5 * (x + y) + phase[2]))
    img = np.clip(img + rng.uniform(-0.03, 0.03, size=img.shape), 0, 1)
    return (np.repeat(img[..., None], 3, axis=2) * 255).astype(np.uint8)


def _png_bytes(img: np.ndarray) -> bytes:
    """Encode an (h, w, 3) uint8 image as PNG (PyBullet loads textures from files only)."""
    h, w, _ = img.shape
    raw = b''.join(b'\x00' + img[r].tobytes() for r in range(h))

    def chunk(kind, data):
        return (struct.pack('>I', len(data)) + kind + data
                + struct.pack('>I', zlib.crc32(kind + data) & 0xFFFFFFFF))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
            + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))


class SceneWorld:
    """Own a PyBullet client holding a scene's room, furniture and objects.

    Parameters
    ----------
    scene : Scene
        Validated on entry.
    gui : bool
        Open the PyBullet GUI instead of DIRECT.
    textures : bool
        Give large surfaces procedural textures (a little slower to render).

    Attributes
    ----------
    client_id : int
    instance_names : list of str
        ``'floor'``, ``'wall_<i>'`` (one per outline edge), then the item ids; ground-truth
        instance indices index into it.
    body_uids : dict of str to int
        Instance name to PyBullet body id (walls with doors have several bodies; the
        first is listed).
    """

    def __init__(self, scene: Scene, gui=False, textures=True):
        validate_scene(scene)
        self.scene = scene
        self.textures = bool(textures)
        self.client_id = pb.connect(pb.GUI if gui else pb.DIRECT)
        self.instance_names: list = []
        self.body_uids: dict = {}
        self._rng = np.random.default_rng(scene.appearance_seed)
        self._texture_ids: dict = {}
        self._tmp = tempfile.TemporaryDirectory(prefix='sim_bridge_tex_')
        # (body uid, link index + 1) -> (label index, instance index)
        self._lut_label = np.full((1, 1), NO_LABEL, dtype=np.uint16)
        self._lut_instance = np.full((1, 1), NO_INSTANCE, dtype=np.int32)
        pb.setGravity(0, 0, -9.81, physicsClientId=self.client_id)
        self._build_shell()
        for item in scene.items:
            self._add_item(item)

    # ------------------------------------------------------------------ building

    def _texture(self, pattern):
        if pattern not in self._texture_ids:
            path = Path(self._tmp.name) / f'{pattern}.png'
            path.write_bytes(_png_bytes(_texture_image(pattern, self._rng)))
            self._texture_ids[pattern] = pb.loadTexture(str(path), physicsClientId=self.client_id)
        return self._texture_ids[pattern]

    def _set_lut(self, uid, link, label, instance):
        rows, cols = self._lut_label.shape
        if uid >= rows or link + 1 >= cols:
            grow = (max(rows, uid + 1), max(cols, link + 2))
            lab = np.full(grow, NO_LABEL, dtype=np.uint16)
            ins = np.full(grow, NO_INSTANCE, dtype=np.int32)
            lab[:rows, :cols], ins[:rows, :cols] = self._lut_label, self._lut_instance
            self._lut_label, self._lut_instance = lab, ins
        self._lut_label[uid, link + 1] = label
        self._lut_instance[uid, link + 1] = instance

    def _static_box(self, size, centre, yaw, label, instance):
        c = self.client_id
        half = [s / 2.0 for s in size]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half,
                                   rgbaColor=list(_jitter_rgb(label, self._rng)) + [1.0],
                                   physicsClientId=c)
        uid = pb.createMultiBody(0.0, col, vis, list(centre), _quat_z(yaw), physicsClientId=c)
        self._apply_texture(uid, -1, label)
        self._set_lut(uid, -1, part_label_index(label), instance)
        return uid

    def _apply_texture(self, uid, link, label):
        if self.textures and label in _TEXTURES:
            pb.changeVisualShape(uid, link, textureUniqueId=self._texture(_TEXTURES[label]),
                                 physicsClientId=self.client_id)

    def _build_shell(self):
        room = self.scene.room
        (x0, y0), (x1, y1) = room.extent()
        self.instance_names.append('floor')
        self.body_uids['floor'] = self._static_box(
            (x1 - x0 + 2 * WALL_THICKNESS_M, y1 - y0 + 2 * WALL_THICKNESS_M, 0.02),
            ((x0 + x1) / 2, (y0 + y1) / 2, -0.01), 0.0, 'floor', 0)
        doors = {d.wall: d for d in room.doors}
        for i, (a, b) in enumerate(wall_segments(room)):
            a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
            length = float(np.linalg.norm(b - a))
            along = (b - a) / length
            outward = np.array([along[1], -along[0]])
            yaw = math.atan2(along[1], along[0])
            name = f'wall_{i}'
            index = len(self.instance_names)
            self.instance_names.append(name)
            t = WALL_THICKNESS_M
            # Extend each wall by its thickness at both ends so that corners close.
            pieces = [(-t, length + t, 0.0, room.height)]
            if i in doors:
                d = doors[i]
                lo, hi = d.offset - d.width / 2.0, d.offset + d.width / 2.0
                pieces = [(-t, lo, 0.0, room.height), (hi, length + t, 0.0, room.height),
                          (lo, hi, d.height, room.height)]
            for s0, s1, z0, z1 in pieces:
                if s1 - s0 < 1e-6 or z1 - z0 < 1e-6:
                    continue
                centre = a + along * (s0 + s1) / 2.0 + outward * t / 2.0
                uid = self._static_box((s1 - s0, t, z1 - z0), (centre[0], centre[1], (z0 + z1) / 2),
                                       yaw, 'wall', index)
                self.body_uids.setdefault(name, uid)

    def _add_item(self, item: Item, mass=0.0):
        c = self.client_id
        cols, viss, labels = [], [], []
        for part in item.parts:
            rgba = list(_jitter_rgb(part.label, self._rng)) + [1.0]
            if part.shape == 'box':
                half = [s / 2.0 for s in part.size]
                col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
                vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                           physicsClientId=c)
            else:
                r, h = part.size[0] / 2.0, part.size[2]
                col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=h,
                                              physicsClientId=c)
                vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=h, rgbaColor=rgba,
                                           physicsClientId=c)
            cols.append(col)
            viss.append(vis)
            labels.append(part.label)
        base = np.asarray(item.parts[0].offset)
        rest = item.parts[1:]
        n = len(rest)
        # The base link sits at the first part's centre; the others hang off it.
        rot = np.array([[math.cos(item.yaw), -math.sin(item.yaw)], [math.sin(item.yaw), math.cos(item.yaw)]])
        base_xy = rot @ base[:2] + np.asarray(item.position[:2])
        base_pos = [float(base_xy[0]), float(base_xy[1]), item.position[2] + float(base[2])]
        part_mass = mass / len(item.parts)
        uid = pb.createMultiBody(
            baseMass=part_mass, baseCollisionShapeIndex=cols[0], baseVisualShapeIndex=viss[0],
            basePosition=base_pos, baseOrientation=_quat_z(item.yaw),
            linkMasses=[part_mass] * n, linkCollisionShapeIndices=cols[1:],
            linkVisualShapeIndices=viss[1:],
            linkPositions=[(np.asarray(p.offset) - base).tolist() for p in rest],
            linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
            linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
            linkParentIndices=[0] * n, linkJointTypes=[pb.JOINT_FIXED] * n,
            linkJointAxis=[(0.0, 0.0, 1.0)] * n, physicsClientId=c)
        if item.id in self.instance_names:
            index = self.instance_names.index(item.id)
        else:
            index = len(self.instance_names)
            self.instance_names.append(item.id)
        self.body_uids[item.id] = uid
        for j, label in enumerate(labels):
            self._apply_texture(uid, j - 1, label)
            self._set_lut(uid, j - 1, part_label_index(label), index)
        return uid

    # ------------------------------------------------------------------ editing

    def add_object(self, item: Item) -> 'SceneWorld':
        """Add an object (validated against the scene as it stands) and return self.

        Raises
        ------
        SceneError
            When the scene with the object is invalid (unknown class, floating, overlapping).
        """
        if any(it.id == item.id for it in self.scene.items):
            raise SceneError(f'item id {item.id!r} is already in the scene')
        scene = replace(self.scene, objects=tuple(self.scene.objects) + (item,))
        validate_scene(scene)
        self.scene = scene
        self._add_item(item)
        return self

    def remove_object(self, item_id: str) -> 'SceneWorld':
        """Remove an object; refused while something rests on it.

        Raises
        ------
        KeyError
            When no object has that id.
        SceneError
            When another item rests on it.
        """
        if not any(o.id == item_id for o in self.scene.objects):
            furniture = any(f.id == item_id for f in self.scene.furniture)
            note = f' ({item_id!r} is furniture: only objects are removed)' if furniture else ''
            raise KeyError(f'object_id: no object {item_id!r} in scene {self.scene.scene_id}'
                           f'{note}')
        resting = [it.id for it in self.scene.items if it.support == item_id]
        if resting:
            raise SceneError(f'cannot remove {item_id!r}: {", ".join(resting)} rest(s) on it')
        self.scene = replace(self.scene, objects=tuple(o for o in self.scene.objects
                                                       if o.id != item_id))
        uid = self.body_uids.pop(item_id)
        pb.removeBody(uid, physicsClientId=self.client_id)
        self._lut_label[uid, :] = NO_LABEL
        self._lut_instance[uid, :] = NO_INSTANCE
        return self

    # ------------------------------------------------------------------ truth and views

    def ground_truth(self, frame: KinectFrame) -> GroundTruth:
        """Part label and instance of every pixel of a frame rendered from this world."""
        uid = np.asarray(frame.body_uid)
        link = np.asarray(frame.link_index)
        seen = (uid >= 0) & frame.valid
        rows, cols = self._lut_label.shape
        inside = seen & (uid < rows) & (link + 1 < cols)
        labels = np.full(uid.shape, NO_LABEL, dtype=np.uint16)
        instances = np.full(uid.shape, NO_INSTANCE, dtype=np.int32)
        labels[inside] = self._lut_label[uid[inside], link[inside] + 1]
        instances[inside] = self._lut_instance[uid[inside], link[inside] + 1]
        return GroundTruth(labels, instances)

    def check_camera_pose(self, camera_to_world) -> np.ndarray:
        """Refuse a camera outside the room, outside floor-to-ceiling or inside furniture.

        Returns
        -------
        (4, 4) float64
            The pose, when it is acceptable.

        Raises
        ------
        CameraPoseError
        """
        return check_camera_pose(self.scene, camera_to_world)

    def close(self):
        """Disconnect the PyBullet client and delete the textures."""
        if self.client_id is not None and pb.isConnected(physicsClientId=self.client_id):
            pb.disconnect(physicsClientId=self.client_id)
        self.client_id = None
        self._tmp.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


#: Closest a camera may come to the floor or the ceiling (or the tabletop room's walls), metres.
CAMERA_CLEARANCE_M = 0.05


def camera_position(camera_to_world):
    """Check that a camera pose is a finite rigid transform and give its position.

    Parameters
    ----------
    camera_to_world : (4, 4) float
        Optical-frame pose.

    Returns
    -------
    pose : (4, 4) float64
    eye : (3,) float64, metres
        The camera position.
    where : str
        The position as the refusals print it, ``'(x, y, z) m'``.

    Raises
    ------
    CameraPoseError
    """
    pose = np.asarray(camera_to_world, dtype=float)
    if pose.shape != (4, 4) or not np.isfinite(pose).all():
        raise CameraPoseError(f'camera_to_world: expected a finite (4, 4) transform, got shape '
                              f'{pose.shape}')
    rot = pose[:3, :3]
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
        raise CameraPoseError('camera_to_world: the rotation block is not a rotation')
    eye = pose[:3, 3]
    return pose, eye, f'({eye[0]:.2f}, {eye[1]:.2f}, {eye[2]:.2f}) m'


def check_camera_pose(scene: Scene, camera_to_world) -> np.ndarray:
    """Check that a camera is inside a scene's room and not inside any item.

    Parameters
    ----------
    scene : Scene
    camera_to_world : (4, 4) float
        Optical-frame pose.

    Returns
    -------
    (4, 4) float64

    Raises
    ------
    CameraPoseError
        Naming the problem and the camera position.
    """
    pose, eye, where = camera_position(camera_to_world)
    if not points_in_polygon(eye[None, :2], np.asarray(scene.room.outline))[0]:
        raise CameraPoseError(f'camera at {where} is outside the room outline of '
                              f'{scene.scene_id}')
    z_lo, z_hi = CAMERA_CLEARANCE_M, scene.room.height - CAMERA_CLEARANCE_M
    if not z_lo <= eye[2] <= z_hi:
        # the accepted heights, not the room's 0 to height: a camera 3 cm high is refused too
        raise CameraPoseError(f'camera at {where} is not between floor and ceiling '
                              f'(z {z_lo:.2f} to {z_hi:.2f} m)')
    for item in scene.items:
        for part, box in zip(item.parts, item.part_boxes()):
            z0, z1 = box.z_range
            if z0 <= eye[2] <= z1 and points_in_polygon(eye[None, :2], box.corners_xy())[0]:
                raise CameraPoseError(f'camera at {where} is inside {item.id} ({part.label})')
    return pose


def stitch(frames, truths, voxel_m=0.01) -> LabelledCloud:
    """Merge the valid points of several frames into one labelled world-frame cloud.

    Parameters
    ----------
    frames : sequence of KinectFrame
    truths : sequence of GroundTruth
        One per frame, from :meth:`SceneWorld.ground_truth`.
    voxel_m : float, metres
        Keep one point per cubic voxel of this side (the first in view order), as stitched
        scenes are thinned where views overlap; 0 keeps every point.

    Returns
    -------
    LabelledCloud
    """
    if len(frames) != len(truths) or not frames:
        raise ValueError(f'frames, truths: expected equal non-zero lengths, got '
                         f'{len(frames)} and {len(truths)}')
    if voxel_m < 0:
        raise ValueError(f'voxel_m: expected >= 0 metres, got {voxel_m}')
    pts, rgb, lab, ins, view = [], [], [], [], []
    for k, (frame, truth) in enumerate(zip(frames, truths)):
        ok = frame.valid & (truth.labels != NO_LABEL)
        pts.append(frame.points_world[ok])
        rgb.append(frame.rgb[ok])
        lab.append(truth.labels[ok])
        ins.append(truth.instances[ok])
        view.append(np.full(int(ok.sum()), k, dtype=np.uint16))
    points = np.concatenate(pts).astype(np.float32)
    keep = slice(None)
    if voxel_m > 0 and len(points):
        cells = np.floor(points / voxel_m).astype(np.int64)
        cells -= cells.min(axis=0)
        span = cells.max(axis=0) + 1
        keys = (cells[:, 0] * span[1] + cells[:, 1]) * span[2] + cells[:, 2]
        _, first = np.unique(keys, return_index=True)
        keep = np.sort(first)
    return LabelledCloud(points[keep], np.concatenate(rgb)[keep], np.concatenate(lab)[keep],
                         np.concatenate(ins)[keep], np.concatenate(view)[keep],
                         np.stack([f.camera_to_world for f in frames]))
