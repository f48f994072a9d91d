"""A small PyBullet room: floor, two walls, a table and a few objects on it.

This is the world of the foundation demo and of the whole-graph tests: the
objects on the table are what segmentation must find. The procedural rooms
of the scene generator replace it for the learning components.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pybullet as pb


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
        self._build()

    def _build(self):
        c = self.client_id
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        floor = _box(c, (8.0, 8.0, 0.02), (0.0, 0.0, -0.01), (0.55, 0.5, 0.45, 1.0))
        self.part_names[floor] = 'floor'
        for position, size in (((3.2, 0.0, 1.25), (0.05, 6.0, 2.5)),
                               ((0.0, 2.2, 1.25), (8.0, 0.05, 2.5))):
            self.part_names[_box(c, size, position, (0.85, 0.85, 0.8, 1.0))] = 'wall'
        tx, ty = TABLE_CENTRE_XY
        lx, ly, lz = TABLE_SIZE_M
        top = _box(c, TABLE_SIZE_M, (tx, ty, TABLE_HEIGHT_M - lz / 2.0), (0.45, 0.3, 0.15, 1.0))
        self.part_names[top] = 'tableTop'
        leg_height = TABLE_HEIGHT_M - lz
        for sx in (-1, 1):
            for sy in (-1, 1):
                leg = _box(c, (0.05, 0.05, leg_height),
                           (tx + sx * (lx / 2 - 0.05), ty + sy * (ly / 2 - 0.05), leg_height / 2.0),
                           (0.3, 0.2, 0.1, 1.0))
                self.part_names[leg] = 'tableLeg'
        for name, size, (ox, oy), rgba in _OBJECTS:
            centre = (tx + ox, ty + oy, TABLE_HEIGHT_M + size[2] / 2.0)
            if name == 'mug':
                uid = _cylinder(c, size[0] / 2.0, size[2], centre, rgba)
            else:
                uid = _box(c, size, centre, rgba)
            self.part_names[uid] = name
            self.objects.append(TabletopObject(name, uid, centre, size))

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
