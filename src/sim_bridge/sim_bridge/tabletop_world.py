"""A small PyBullet room: floor, two walls, a table and a few objects on it.

This is the world of the foundation demo and of the whole-graph tests: the
objects on the table are what segmentation must find. The procedural rooms
of the scene generator replace it for the learning components.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pybullet as pb

from sim_bridge.world import CAMERA_CLEARANCE_M, CameraPoseError, camera_position


class TabletopObject(NamedTuple):
    """An object standing on the table top.

    Attributes
    ----------
    name : str
        Object class, e.g. ``'book'``.
    body_uid : int
        PyBullet body id.
    position : (3,) float, metres
        Centre of its bounding box, world frame.
    size : (3,) float, metres
        Axis-aligned extent.
    """

    name: str
    body_uid: int
    position: tuple
    size: tuple


#: The floor: an 8 m square around the origin, top at z = 0.
FLOOR_HALF_M = 4.0
#: The two walls (centre, size), metres, 2.5 m high: along x = 3.2 and along y = 2.2. The room
#: has no ceiling; a camera is accepted up to the walls' top.
WALLS = (((3.2, 0.0, 1.25), (0.05, 6.0, 2.5)), ((0.0, 2.2, 1.25), (8.0, 0.05, 2.5)))
WALL_HEIGHT_M = 2.5
#: Table top height (upper surface), metres; a common desk height.
TABLE_HEIGHT_M = 0.74
TABLE_SIZE_M = (1.2, 0.7, 0.03)
TABLE_CENTRE_XY = (2.0, 0.0)
#: The default view of the demo room: 1.6 m high, about 1.8 m from the table, looking at it.
DEFAULT_CAMERA_EYE = (TABLE_CENTRE_XY[0] - 1.7, TABLE_CENTRE_XY[1] - 0.3, 1.6)
DEFAULT_CAMERA_TARGET = (TABLE_CENTRE_XY[0], TABLE_CENTRE_XY[1], TABLE_HEIGHT_M)

# (class, size (m), offset from the table centre (m), rgba)
_OBJECTS = (
    ('book', (0.22, 0.16, 0.05), (-0.35, -0.12), (0.7, 0.1, 0.1, 1.0)),
    ('mug', (0.09, 0.09, 0.11), (0.0, 0.15), (0.1, 0.3, 0.8, 1.0)),
    ('box', (0.18, 0.14, 0.2), (0.35, -0.05), (0.1, 0.6, 0.2, 1.0)),
)


def _box(client, size, position, rgba, mass=0.0):
    half = [s / 2.0 for s in size]
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=client)
    return pb.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                              basePosition=list(position), physicsClientId=client)


def _cylinder(client, radius, height, position, rgba, mass=0.0):
    col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=radius, height=height,
                                  physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=rgba,
                               physicsClientId=client)
    return pb.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                              basePosition=list(position), physicsClientId=client)


class TabletopWorld:
    """Own a PyBullet client holding a floor, two walls, a table and objects.

    Parameters
    ----------
    gui : bool
        Open the PyBullet GUI instead of running headless (DIRECT).

    Attributes
    ----------
    client_id : int
        The PyBullet client; every call passes it.
    objects : list of TabletopObject
        The objects on the table.
    part_names : dict of int to str
        Body id to part label (``'floor'``, ``'wall'``, ``'tableTop'``,
        ``'tableLeg'`` or the object class).
    """

    def __init__(self, gui=False):
        self.client_id = pb.connect(pb.GUI if gui else pb.DIRECT)
        self.part_names: dict[int, str] = {}
        self.objects: list[TabletopObject] = []
        # (part label, lower corner, upper corner) of the table's parts and the objects
        self._solid_boxes: list[tuple] = []
        self._build()

    def _build(self):
        c = self.client_id
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        floor = _box(c, (2 * FLOOR_HALF_M, 2 * FLOOR_HALF_M, 0.02), (0.0, 0.0, -0.01),
                     (0.55, 0.5, 0.45, 1.0))
        self.part_names[floor] = 'floor'
        for position, size in WALLS:
            self.part_names[_box(c, size, position, (0.85, 0.85, 0.8, 1.0))] = 'wall'
        tx, ty = TABLE_CENTRE_XY
        lx, ly, lz = TABLE_SIZE_M
        centre = (tx, ty, TABLE_HEIGHT_M - lz / 2.0)
        self._solid(_box(c, TABLE_SIZE_M, centre, (0.45, 0.3, 0.15, 1.0)), 'tableTop', centre,
                    TABLE_SIZE_M)
        leg_height = TABLE_HEIGHT_M - lz
        for sx in (-1, 1):
            for sy in (-1, 1):
                size = (0.05, 0.05, leg_height)
                centre = (tx + sx * (lx / 2 - 0.05), ty + sy * (ly / 2 - 0.05), leg_height / 2.0)
                self._solid(_box(c, size, centre, (0.3, 0.2, 0.1, 1.0)), 'tableLeg', centre, size)
        for name, size, (ox, oy), rgba in _OBJECTS:
            centre = (tx + ox, ty + oy, TABLE_HEIGHT_M + size[2] / 2.0)
            if name == 'mug':
                uid = _cylinder(c, size[0] / 2.0, size[2], centre, rgba)
            else:
                uid = _box(c, size, centre, rgba)
            self._solid(uid, name, centre, size)
            self.objects.append(TabletopObject(name, uid, centre, size))

    def _solid(self, uid, name, centre, size):
        """Record a body of the table or an object: its label and its bounding box."""
        self.part_names[uid] = name
        half = np.asarray(size) / 2.0
        self._solid_boxes.append((name, np.asarray(centre) - half, np.asarray(centre) + half))

    def check_camera_pose(self, camera_to_world) -> np.ndarray:
        """Refuse a camera off the floor, behind a wall, above the walls or inside a body.

        The room is the floor square up to the walls' inner faces, from the floor to the
        walls' top, each less :data:`CAMERA_CLEARANCE_M`; the table's parts and the objects
        count with their bounding boxes.

        Parameters
        ----------
        camera_to_world : (4, 4) float
            Optical-frame pose.

        Returns
        -------
        (4, 4) float64
            The pose, when it is acceptable.

        Raises
        ------
        CameraPoseError
            Naming the problem and the camera position.
        """
        pose, eye, where = camera_position(camera_to_world)
        lo = np.array([-FLOOR_HALF_M, -FLOOR_HALF_M]) + CAMERA_CLEARANCE_M
        hi = np.array([WALLS[0][0][0] - WALLS[0][1][0] / 2.0,
                       WALLS[1][0][1] - WALLS[1][1][1] / 2.0]) - CAMERA_CLEARANCE_M
        if not ((lo <= eye[:2]) & (eye[:2] <= hi)).all():
            raise CameraPoseError(f'camera at {where} is outside the tabletop demo room (x '
                                  f'{lo[0]:.2f} to {hi[0]:.2f} m, y {lo[1]:.2f} to {hi[1]:.2f} m)')
        z_lo, z_hi = CAMERA_CLEARANCE_M, WALL_HEIGHT_M - CAMERA_CLEARANCE_M
        if not z_lo <= eye[2] <= z_hi:
            # the accepted heights, not the walls' 0-2.5 m: a camera 3 cm high is refused too
            raise CameraPoseError(f'camera at {where} is not between the floor and the top of '
                                  f'the walls of the tabletop demo room (z {z_lo:.2f} to '
                                  f'{z_hi:.2f} m)')
        for name, box_lo, box_hi in self._solid_boxes:
            if ((box_lo <= eye) & (eye <= box_hi)).all():
                raise CameraPoseError(f'camera at {where} is inside the {name} of the tabletop '
                                      f'demo room')
        return pose

    def default_camera_eye_target(self):
        """The default view (:data:`DEFAULT_CAMERA_EYE`, :data:`DEFAULT_CAMERA_TARGET`).

        Returns
        -------
        eye, target : (3,) float64, metres
        """
        return np.array(DEFAULT_CAMERA_EYE), np.array(DEFAULT_CAMERA_TARGET)

    def close(self):
        """Disconnect the PyBullet client."""
        if self.client_id is not None and pb.isConnected(physicsClientId=self.client_id):
            pb.disconnect(physicsClientId=self.client_id)
        self.client_id = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
