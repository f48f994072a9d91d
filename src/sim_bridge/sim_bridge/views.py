"""Where to put the simulated Kinect in a room: views for stitched scenes.

The Cornell scenes of thesis Sec. 5.1 were stitched from several RGB-D views taken while
the sensor turned around in the room. :func:`default_views` does the same: from a free spot
near the middle of the room it turns the camera through a full circle, looking slightly
down, and adds one view from each room corner looking at the middle, so that the near
side of furniture (inside the 0.8 m minimum range from the middle) is also seen.
"""
from __future__ import annotations

import math

import numpy as np

from sim_bridge.geometry import distance_to_polygon_boundary, points_in_polygon
from sim_bridge.kinect import look_at
from sim_bridge.world import CameraPoseError, check_camera_pose

#: Height of the camera above the floor, metres (a Kinect on a robot's head or a tripod).
DEFAULT_CAMERA_HEIGHT_M = 1.5


def _clear_of_items(scene, xy, height):
    for item in scene.items:
        for box in item.part_boxes():
            z0, z1 = box.z_range
            if z1 > height - 0.3 and z0 < height + 0.3:
                grown = box._replace(size=(box.size[0] + 0.3, box.size[1] + 0.3, box.size[2]))
                if points_in_polygon(np.asarray(xy)[None], grown.corners_xy())[0]:
                    return False
    return True


def free_spot(scene, near_xy, height=DEFAULT_CAMERA_HEIGHT_M, max_radius=2.0):
    """The free floor point nearest to ``near_xy`` at least 0.3 m from walls and tall items.

    Returns
    -------
    (2,) float64, metres

    Raises
    ------
    CameraPoseError
        When there is no such point within ``max_radius``.
    """
    outline = np.asarray(scene.room.outline, dtype=float)
    near = np.asarray(near_xy, dtype=float)
    for radius in np.arange(0.0, max_radius + 1e-9, 0.1):
        n = max(1, int(2 * math.pi * radius / 0.1))
        for k in range(n):
            a = 2 * math.pi * k / n
            xy = near + radius * np.array([math.cos(a), math.sin(a)])
            if (points_in_polygon(xy[None], outline)[0]
                    and distance_to_polygon_boundary(xy, outline) >= 0.3
                    and _clear_of_items(scene, xy, height)):
                return xy
    raise CameraPoseError(f'no free camera position within {max_radius} m of '
                          f'{near.round(2).tolist()} in {scene.scene_id}')


def default_views(scene, n_turn=6, corners=True, height=DEFAULT_CAMERA_HEIGHT_M,
                  pitch_deg=-25.0):
    """Camera poses that together see most of a room.

    Parameters
    ----------
    scene : Scene
    n_turn : int
        Views turning around a free spot near the room's middle.
    corners : bool
        Add a view from each convex corner of the room towards the middle.
    height : float, metres
    pitch_deg : float, degrees
        Downward tilt of the turning views (negative looks down).

    Returns
    -------
    list of (4, 4) float64
        Optical-frame poses, each accepted by :func:`sim_bridge.world.check_camera_pose`.
    """
    if n_turn < 0:
        raise ValueError(f'n_turn: expected >= 0 views, got {n_turn}')
    outline = np.asarray(scene.room.outline, dtype=float)
    middle = _middle(outline)
    centre = free_spot(scene, middle, height)
    eye = np.array([centre[0], centre[1], height])
    poses = []
    pitch = math.radians(pitch_deg)
    for k in range(n_turn):
        a = 2 * math.pi * k / n_turn
        d = np.array([math.cos(a) * math.cos(pitch), math.sin(a) * math.cos(pitch), math.sin(pitch)])
        poses.append(look_at(eye, eye + d))
    if corners:
        for i, v in enumerate(outline):
            prev, nxt = outline[i - 1], outline[(i + 1) % len(outline)]
            a, b = v - prev, nxt - v
            turn = a[0] * b[1] - a[1] * b[0]
            if turn <= 0:
                continue   # the inner corner of an L: no view from there
            inward = np.sign(middle - v)
            try:
                spot = free_spot(scene, v + inward * 0.45, height, max_radius=1.0)
            except CameraPoseError:
                continue
            target = np.array([middle[0], middle[1], 0.5])
            poses.append(look_at(np.array([spot[0], spot[1], height]), target))
    return [check_camera_pose(scene, p) for p in poses]


def _middle(outline):
    """A point inside the outline near its centroid (the centroid of an L may be outside)."""
    centre = outline.mean(axis=0)
    if points_in_polygon(centre[None], outline)[0]:
        return centre
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    grid = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 21), np.linspace(lo[1], hi[1], 21)),
                    axis=-1).reshape(-1, 2)
    inside = grid[points_in_polygon(grid, outline)]
    return inside[np.argmin(np.linalg.norm(inside - centre, axis=1))]
