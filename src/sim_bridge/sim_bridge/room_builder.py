"""Book-keeping of a room being generated: free floor, furniture, surfaces and objects.

Internal to the generator (room_generator.py). It holds the *use sites*, the places where
the generator imagines a person sitting or standing while it decides where furniture and
objects go. They never leave this module's objects: :meth:`RoomBuilder.scene` returns a
:class:`~sim_bridge.scene_format.Scene` without them.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim_bridge.geometry import (boxes_overlap_depth, points_in_polygon, rectangle_corners,
                                 rectangle_inside_polygon, rectangles_overlap_depth, rotation_z,
                                 wrap_angle)
from sim_bridge.object_models import object_model
from sim_bridge.scene_format import Item, Room, Scene, wall_segments

#: Gap between a piece of furniture's back and its wall, metres.
WALL_GAP_M = 0.02
#: Depth of the zone kept free in front of a door, metres.
DOOR_ZONE_DEPTH_M = 0.9
_PLAN_TOL_M = 1e-3
_OBJECT_TOL_M = 1e-3


class UseSite(NamedTuple):
    """Where an imagined person sits or stands to use something (never exported).

    Attributes
    ----------
    xy : (2,) float, metres
        Position of the person's hips (sitting) or feet (standing).
    yaw : float, radians
        Direction the person faces.
    posture : str
        ``'sitting'`` or ``'standing'``.
    furniture : str
        Id of the furniture the person uses (the desk, not the chair).
    edge : float, metres
        Distance ahead of the person to the near edge of what they use.
    """

    xy: np.ndarray
    yaw: float
    posture: str
    furniture: str
    edge: float

    def to_world(self, forward: float, lateral: float) -> np.ndarray:
        """World xy of a point ``forward`` ahead and ``lateral`` to the left, metres."""
        return self.xy + rotation_z(self.yaw) @ np.array([forward, lateral])


class Surface(NamedTuple):
    """A horizontal face objects can stand on.

    Attributes
    ----------
    item : Item or None
        The furniture (None: the floor).
    corners : (k, 2) float, metres
        Its outline (a rectangle, or the room outline for the floor).
    z : float, metres
        Height of the face.
    """

    item: object
    corners: np.ndarray
    z: float

    @property
    def support(self) -> str:
        return 'floor' if self.item is None else self.item.id


class RoomBuilder:
    """Collect furniture on a free-floor plan, then objects on surfaces.

    Parameters
    ----------
    room : Room
    rng : numpy.random.Generator
        Drives every random choice of the layout (furniture) stage.
    """

    def __init__(self, room: Room, rng: np.random.Generator):
        self.room = room
        self.rng = rng
        self.outline = np.asarray(room.outline, dtype=float)
        self.furniture: list = []
        self.objects: list = []
        self.sites: list = []
        self._solids: list = []   # footprints of furniture on the floor plan
        self._clears: list = []   # zones to keep free of furniture (walkways, doors)
        self._boxes: list = []    # (item, disc centre, radius, z0, z1, part boxes)
        self._counts: dict = {}
        for door in room.doors:
            a, b = (np.asarray(p, dtype=float) for p in wall_segments(room)[door.wall])
            along = (b - a) / np.linalg.norm(b - a)
            inward = np.array([-along[1], along[0]])
            centre = a + along * door.offset + inward * DOOR_ZONE_DEPTH_M / 2.0
            self._clears.append(rectangle_corners(centre, (door.width + 0.1, DOOR_ZONE_DEPTH_M),
                                                  math.atan2(along[1], along[0])))

    # ------------------------------------------------------------------ furniture

    def _new_id(self, category: str) -> str:
        k = self._counts.get(category, 0)
        self._counts[category] = k + 1
        return f'{category}_{k}'

    def footprint_free(self, centre_xy, size_xy, yaw, clears=(), check_clears=True) -> bool:
        """Whether a footprint (and its own clearance zones) fits the plan.

        The footprint must lie inside the room and off every furniture footprint and (when
        ``check_clears``) every clearance zone; its own ``clears`` (list of (k, 2) corner
        arrays) must lie inside the room and off every furniture footprint.
        """
        solid = rectangle_corners(centre_xy, size_xy, yaw)
        if not rectangle_inside_polygon(solid, self.outline, margin=0.005):
            return False
        others = self._solids + (self._clears if check_clears else [])
        if any(rectangles_overlap_depth(solid, o) > _PLAN_TOL_M for o in others):
            return False
        for zone in clears:
            if not rectangle_inside_polygon(zone, self.outline, margin=0.0):
                return False
            if any(rectangles_overlap_depth(zone, o) > _PLAN_TOL_M for o in self._solids):
                return False
        return True

    def wall_poses(self, depth, width, n=40, walls=None):
        """Random poses of a footprint with its back against a wall, front into the room.

        Parameters
        ----------
        depth, width : float, metres
            Footprint extents along the item's x (away from the wall) and y.
        n : int
            Number of poses to draw.
        walls : sequence of int, optional
            Restrict to these outline edges.

        Yields
        ------
        (centre_xy (2,), yaw, wall index)
        """
        segs = wall_segments(self.room)
        idx = [i for i in (range(len(segs)) if walls is None else walls)
               if math.dist(*segs[i]) >= width + 0.1]
        if not idx:
            return
        lengths = np.array([math.dist(*segs[i]) for i in idx])
        for _ in range(n):
            i = idx[self.rng.choice(len(idx), p=lengths / lengths.sum())]
            a, b = (np.asarray(p, dtype=float) for p in segs[i])
            length = np.linalg.norm(b - a)
            along = (b - a) / length
            inward = np.array([-along[1], along[0]])
            t = self.rng.uniform(width / 2.0 + 0.03, length - width / 2.0 - 0.03)
            centre = a + along * t + inward * (depth / 2.0 + WALL_GAP_M)
            yield centre, math.atan2(inward[1], inward[0]), i

    def front_zone(self, centre_xy, depth, width, yaw, clear, side=0.0):
        """Corners of the clearance zone ``clear`` metres deep in front of a footprint."""
        facing = np.array([math.cos(yaw), math.sin(yaw)])
        c = np.asarray(centre_xy, dtype=float) + facing * (depth / 2.0 + clear / 2.0)
        return rectangle_corners(c, (clear, width + 2.0 * side), yaw)

    def place_against_wall(self, category, model, clear, n=60, walls=None, extra_zones=None):
        """Put a piece of furniture against a wall with ``clear`` metres free in front.

        Parameters
        ----------
        category : str
        model : (size, parts)
            From :mod:`sim_bridge.furniture`.
        clear : float, metres
            Depth of the zone kept free in front of it.
        extra_zones : callable, optional
            ``f(centre, yaw) -> list of corner arrays`` of further zones to keep free.

        Returns
        -------
        Item or None
            None when no pose fitted.
        """
        size, _ = model
        for centre, yaw, _wall in self.wall_poses(size[0], size[1], n=n, walls=walls):
            zones = [self.front_zone(centre, size[0], size[1], yaw, clear)]
            if extra_zones is not None:
                zones += extra_zones(centre, yaw)
            if self.footprint_free(centre, size[:2], yaw, zones):
                return self.add_furniture(category, model, centre, yaw, zones)
        return None

    def add_furniture(self, category, model, centre_xy, yaw, clears=(), z=0.0, support='floor'):
        """Add a piece of furniture (no check) and its clearance zones; returns the Item."""
        size, parts = model
        item = Item(self._new_id(category), category,
                    (float(centre_xy[0]), float(centre_xy[1]), float(z)),
                    float(wrap_angle(yaw)), tuple(float(s) for s in size), tuple(parts), support)
        self.furniture.append(item)
        if support == 'floor':
            self._solids.append(rectangle_corners(centre_xy, size[:2], yaw))
        self._clears.extend(clears)
        self._register(item)
        return item

    def remove_last_furniture(self):
        """Undo the last :meth:`add_furniture` (its clearance zones stay reserved)."""
        item = self.furniture.pop()
        self._counts[item.category] -= 1
        if item.support == 'floor':
            self._solids.pop()
        self._boxes = [b for b in self._boxes if b[0] is not item]

    def add_site(self, xy, yaw, posture, furniture, edge):
        """Record a use site (internal to the generator)."""
        self.sites.append(UseSite(np.asarray(xy, dtype=float), float(yaw), posture,
                                  furniture.id, float(edge)))

    def _register(self, item):
        boxes = item.part_boxes()
        r = 0.5 * math.hypot(item.size[0], item.size[1])
        self._boxes.append((item, np.asarray(item.position[:2]), r, item.position[2],
                            item.position[2] + item.size[2], boxes))

    def collides(self, item) -> bool:
        """Whether an item interpenetrates anything already placed (beyond 1 mm)."""
        c, r = np.asarray(item.position[:2]), 0.5 * math.hypot(item.size[0], item.size[1])
        z0, z1 = item.position[2], item.position[2] + item.size[2]
        boxes = None
        for other, oc, orad, oz0, oz1, oboxes in self._boxes:
            if other is item:
                continue
            if np.linalg.norm(c - oc) > r + orad or min(z1, oz1) - max(z0, oz0) <= _OBJECT_TOL_M:
                continue
            boxes = boxes if boxes is not None else item.part_boxes()
            for a in boxes:
                for b in oboxes:
                    if boxes_overlap_depth(a, b) > _OBJECT_TOL_M:
                        return True
        return False

    # ------------------------------------------------------------------ surfaces and objects

    def surfaces(self, furniture, labels=('tableTop', 'shelfRack', 'quilt', 'bed', 'sofaBase',
                                          'chairBase', 'cpuTop', 'printerSide')):
        """Horizontal faces of a piece of furniture, lowest first.

        Only parts at least 15 x 15 cm across whose top is not covered by another part of
        the same item count (so a shelf's side panels and a chair's legs do not).
        """
        boxes = furniture.part_boxes()
        out = []
        for j, (part, box) in enumerate(zip(furniture.parts, boxes)):
            if part.label not in labels or min(part.size[0], part.size[1]) < 0.15:
                continue
            if part.label == 'shelfRack' and part.size[2] > 0.05:
                continue
            top = box.z_range[1]
            covered = any(k != j and abs(o.z_range[0] - top) < 1e-6
                          and rectangles_overlap_depth(o.corners_xy(), box.corners_xy()) > 0.05
                          and o.size[0] * o.size[1] > 0.9 * box.size[0] * box.size[1]
                          for k, o in enumerate(boxes))
            if not covered:
                out.append(Surface(furniture, box.corners_xy(), top))
        return sorted(out, key=lambda s: s.z)

    def floor(self) -> Surface:
        """The floor as a surface."""
        return Surface(None, self.outline, 0.0)

    def place_object(self, rng, category, surface, xy_sampler, yaw_fn, variant='', tries=30,
                     model=None, avoid_clears=False):
        """Put an object on a surface where it fits.

        Parameters
        ----------
        rng : numpy.random.Generator
            Arrangement random state.
        category : str
        surface : Surface
        xy_sampler : callable
            ``f() -> (2,)`` world xy of a candidate centre.
        yaw_fn : callable
            ``f(xy) -> float`` the object's yaw at that place.
        variant : str
            Passed to :func:`sim_bridge.object_models.object_model`.
        model : (size, parts), optional
            Geometry to use instead of drawing one.
        avoid_clears : bool
            Keep it off walkways and door zones (objects on the floor).

        Returns
        -------
        Item or None
        """
        size, parts = model if model is not None else object_model(category, rng, variant)
        for _ in range(tries):
            xy = np.asarray(xy_sampler(), dtype=float)
            yaw = float(wrap_angle(yaw_fn(xy)))
            corners = rectangle_corners(xy, size[:2], yaw)
            if surface.item is None:
                if not rectangle_inside_polygon(corners, surface.corners, margin=0.01):
                    continue
                if avoid_clears and any(rectangles_overlap_depth(corners, z) > 0 for z in self._clears):
                    continue
            elif not points_in_polygon(corners, surface.corners).all():
                continue
            item = Item(f'{category}_{self._counts.get(category, 0)}', category,
                        (float(xy[0]), float(xy[1]), float(surface.z)), yaw,
                        tuple(float(s) for s in size), tuple(parts), surface.support)
            if self.collides(item):
                continue
            self._counts[category] = self._counts.get(category, 0) + 1
            self.objects.append(item)
            self._register(item)
            return item
        return None

    def scene(self, scene_id, layout_seed, arrangement) -> Scene:
        """The scene built so far (furniture and objects, no use sites)."""
        return Scene(scene_id, self.room, tuple(self.furniture), tuple(self.objects),
                     layout_seed=int(layout_seed), arrangement=int(arrangement),
                     appearance_seed=int(layout_seed))


def face(target_xy, noise_rad, rng):
    """Yaw function: the object's front turns to ``target_xy`` with Gaussian noise (rad)."""
    target = np.asarray(target_xy, dtype=float)

    def yaw(xy):
        d = target - xy
        return math.atan2(d[1], d[0]) + rng.normal(0.0, noise_rad)
    return yaw


def fixed(yaw0, noise_rad, rng):
    """Yaw function: a fixed direction with Gaussian noise (rad)."""
    return lambda xy: yaw0 + rng.normal(0.0, noise_rad)


def any_yaw(rng):
    """Yaw function: any direction."""
    return lambda xy: rng.uniform(-math.pi, math.pi)


def near_site(site, forward, lateral, rng):
    """Sampler of points in a rectangle of the site's frame (forward, lateral ranges, m)."""
    def sample():
        return site.to_world(rng.uniform(*forward), rng.uniform(*lateral))
    return sample


def on_surface(surface, rng, margin=0.05):
    """Sampler of points anywhere on a rectangular surface, ``margin`` metres in from its edge."""
    c = np.asarray(surface.corners, dtype=float)
    origin, ex, ey = c[0], c[1] - c[0], c[3] - c[0]
    lx, ly = np.linalg.norm(ex), np.linalg.norm(ey)
    mx, my = min(margin / max(lx, 1e-9), 0.45), min(margin / max(ly, 1e-9), 0.45)

    def sample():
        return origin + ex * rng.uniform(mx, 1 - mx) + ey * rng.uniform(my, 1 - my)
    return sample
