"""Does an object stay where it is released? A rigid-body drop test in a scene.

The placing chapter (thesis Sec. 7.5) verifies a placement by rigid-body simulation before
executing it: the object is released at the placement pose and the placement counts as
stable when the object neither moves nor turns much. :func:`check_stability` does that in
a private PyBullet client holding the scene's room and items as static bodies, so the world
the camera renders is never disturbed.

The object is either one of the scene's objects (its parts, moved to the release pose and
taken out of the static scene) or a point cloud, turned into its convex hull.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import pybullet as pb
from scipy.spatial import ConvexHull

from sim_bridge.geometry import points_in_polygon
from sim_bridge.scene_format import Item, Scene
from sim_bridge.world import SceneWorld

#: Simulated time after the release, seconds (as the placing labeller of placing_node).
DEFAULT_DURATION_S = 2.0
#: Displacement beyond which the object has not stayed, metres.
DEFAULT_MAX_DISPLACEMENT_M = 0.03
#: Rotation beyond which the object has not stayed, radians (30 degrees).
DEFAULT_MAX_ROTATION_RAD = math.radians(30.0)
#: Density of the dropped objects, kg/m^3 (the mass only matters relative to nothing else:
#: the scene is static).
_DENSITY_KG_M3 = 400.0
_STEP_S = 1.0 / 240.0
#: Longest simulated time a request may ask for, seconds (a drop settles in well under 1 s;
#: 10 s are 2,400 steps, about a second of work).
MAX_DURATION_S = 10.0


class StabilityResult(NamedTuple):
    """Outcome of a drop test.

    Attributes
    ----------
    stable : bool
    displacement_m : float
        Distance between the release and final positions of the object's frame, metres.
    rotation_rad : float
        Angle between the release and final orientations, radians.
    final_position : (3,) float64, metres
    final_quaternion : (4,) float64, (x, y, z, w)
    """

    stable: bool
    displacement_m: float
    rotation_rad: float
    final_position: np.ndarray
    final_quaternion: np.ndarray


def _check_pose(position, quaternion):
    position = np.asarray(position, dtype=float)
    quaternion = np.asarray(quaternion, dtype=float)
    if position.shape != (3,) or not np.isfinite(position).all():
        raise ValueError(f'position: expected (3,) finite metres, got {position.tolist()}')
    if quaternion.shape != (4,) or not np.isfinite(quaternion).all():
        raise ValueError(f'quaternion: expected (4,) finite (x, y, z, w), got {quaternion.tolist()}')
    norm = np.linalg.norm(quaternion)
    if norm < 1e-6:
        raise ValueError('quaternion: the zero quaternion is not a rotation')
    return position, quaternion / norm


def _check_in_room(scene: Scene, position):
    """Refuse a release position outside the room: the object would fall without end."""
    room = scene.room
    where = f'({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f}) m'
    if not points_in_polygon(position[None, :2], np.asarray(room.outline))[0]:
        raise ValueError(f'position: {where} is outside the room outline of {scene.scene_id}')
    if not -0.05 <= position[2] <= room.height:
        raise ValueError(f'position: {where} is not between floor and ceiling '
                         f'(0-{room.height} m) of {scene.scene_id}')


def _check_cloud_fits(scene: Scene, points):
    """Refuse a cloud no room of this size holds: its points are metres in its own frame.

    A cloud in millimetres, or one with a point at 1e30 m, otherwise became a body larger
    than the room (or far outside it) whose fall was reported as an ordinary 'unstable'.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f'points: expected (n, 3) float metres, got shape {pts.shape}')
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts):
        return  # _cloud_body says that there are too few points
    dx, dy = np.ptp(np.asarray(scene.room.outline, dtype=float), axis=0)
    diagonal = math.sqrt(dx * dx + dy * dy + scene.room.height ** 2)
    reach = float(np.linalg.norm(pts, axis=1).max())
    if reach > diagonal:
        raise ValueError(f'points: a point {reach:.3g} m from the object\'s frame, farther than '
                         f'the {diagonal:.2f} m diagonal of the room of {scene.scene_id} '
                         f'(points are metres in the object\'s own frame)')


def _item_body(client, item: Item, position, quaternion):
    """A dynamic body of an item's parts; its frame is the item frame (bottom centre)."""
    cols, masses, offsets = [], [], []
    for part in item.parts:
        if part.shape == 'box':
            cols.append(pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[s / 2 for s in part.size],
                                                physicsClientId=client))
            volume = part.size[0] * part.size[1] * part.size[2]
        else:
            r = part.size[0] / 2.0
            cols.append(pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=part.size[2],
                                                physicsClientId=client))
            volume = math.pi * r * r * part.size[2]
        masses.append(max(0.02, _DENSITY_KG_M3 * volume))
        offsets.append(list(part.offset))
    # The base is a massless point at the item frame; every part hangs off it.
    n = len(cols)
    return pb.createMultiBody(
        baseMass=0.001, baseCollisionShapeIndex=-1, basePosition=list(position),
        baseOrientation=list(quaternion), linkMasses=masses, linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=[-1] * n, linkPositions=offsets,
        linkOrientations=[(0, 0, 0, 1)] * n, linkInertialFramePositions=[(0, 0, 0)] * n,
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=[0] * n,
        linkJointTypes=[pb.JOINT_FIXED] * n, linkJointAxis=[(0, 0, 1)] * n,
        physicsClientId=client)


def _cloud_body(client, points, position, quaternion):
    """A dynamic convex hull of a cloud given in the object's own frame."""
    pts = np.asarray(points, dtype=float)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < 4:
        raise ValueError(f'points: expected at least 4 finite (x, y, z) points (metres), got {len(pts)}')
    extent = np.ptp(pts, axis=0)
    if (extent < 1e-3).sum() > 1:
        raise ValueError(f'points: the cloud is degenerate (extent {extent.round(4).tolist()} m)')
    # PyBullet builds the hull itself but fails on more than about 131,000 vertices: hand it
    # the hull's own vertices (QJ joggles a flat cloud into a thin solid instead of failing)
    pts = pts[ConvexHull(pts, qhull_options='QJ').vertices]
    col = pb.createCollisionShape(pb.GEOM_MESH, vertices=pts.tolist(), physicsClientId=client)
    mass = max(0.02, _DENSITY_KG_M3 * float(np.prod(np.maximum(extent, 0.005))) * 0.5)
    return pb.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col,
                              basePosition=list(position), baseOrientation=list(quaternion),
                              physicsClientId=client)


def check_stability(scene: Scene, position, quaternion, object_id=None, points=None,
                    duration_s=DEFAULT_DURATION_S, max_displacement_m=DEFAULT_MAX_DISPLACEMENT_M,
                    max_rotation_rad=DEFAULT_MAX_ROTATION_RAD) -> StabilityResult:
    """Release an object at a pose in the scene and see whether it stays.

    Parameters
    ----------
    scene : Scene
    position : (3,) float, metres
        Release position of the object's frame (a scene object's frame is the bottom centre
        of its bounding box; a cloud's frame is the frame its points are given in).
    quaternion : (4,) float
        Release orientation (x, y, z, w), world frame.
    object_id : str, optional
        A scene object to drop (exactly one of ``object_id`` and ``points``).
    points : (n, 3) float, metres, optional
        A cloud of the object in its own frame; its convex hull is dropped.
    duration_s : float, seconds
        At most :data:`MAX_DURATION_S`.
    max_displacement_m : float, metres
    max_rotation_rad : float, radians

    Returns
    -------
    StabilityResult

    Raises
    ------
    ValueError
        On a bad pose or one outside the room, both or neither object given, a degenerate
        cloud or one with a point farther from its frame than the room's diagonal,
        thresholds that are not finite and positive, or ``duration_s`` above
        :data:`MAX_DURATION_S`.
    KeyError
        When ``object_id`` is not an object of the scene.
    """
    position, quaternion = _check_pose(position, quaternion)
    if (object_id is None) == (points is None):
        raise ValueError('object_id, points: give exactly one of them')
    for name, value in (('duration_s', duration_s), ('max_displacement_m', max_displacement_m),
                        ('max_rotation_rad', max_rotation_rad)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f'{name}: expected a finite value > 0, got {value}')
    if duration_s > MAX_DURATION_S:
        raise ValueError(f'duration_s: expected at most {MAX_DURATION_S} s of simulated time, '
                         f'got {duration_s}')
    _check_in_room(scene, position)
    if points is not None:
        _check_cloud_fits(scene, points)
    item = None
    if object_id is not None:
        item = next((o for o in scene.objects if o.id == object_id), None)
        if item is None:
            raise KeyError(f'object_id: no object {object_id!r} in scene {scene.scene_id}')
        # The object is tested alone: whatever rests on it (directly or not) goes with it.
        gone = {object_id}
        while True:
            more = {o.id for o in scene.objects if o.support in gone} - gone
            if not more:
                break
            gone |= more
        scene = replace(scene, objects=tuple(o for o in scene.objects if o.id not in gone))
    world = SceneWorld(scene, textures=False)
    try:
        c = world.client_id
        body = (_item_body(c, item, position, quaternion) if item is not None
                else _cloud_body(c, points, position, quaternion))
        for _ in range(int(round(duration_s / _STEP_S))):
            pb.stepSimulation(physicsClientId=c)
        final_pos, final_quat = pb.getBasePositionAndOrientation(body, physicsClientId=c)
    finally:
        world.close()
    final_pos, final_quat = np.asarray(final_pos), np.asarray(final_quat)
    displacement = float(np.linalg.norm(final_pos - position))
    dot = abs(float(np.dot(final_quat, quaternion)))
    rotation = 2.0 * math.acos(min(1.0, dot))
    stable = displacement <= max_displacement_m and rotation <= max_rotation_rad
    return StabilityResult(bool(stable), displacement, rotation, final_pos, final_quat)
