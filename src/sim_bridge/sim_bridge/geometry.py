"""Planar and yaw-only box geometry shared by the scene format, the generator and the world.

Every box in a scene is upright: it may turn about the world z axis (yaw) but never tilt.
That keeps intersection tests exact and cheap: two upright boxes are separated iff they
are separated along z or along one of the four horizontal face normals (the separating
axis theorem; the edge-edge cross products of two upright boxes are again z or a face
normal, so they add nothing).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class UprightBox(NamedTuple):
    """A box that may turn about z only.

    Attributes
    ----------
    centre : (3,) float, metres
        Centre of the box, world frame.
    size : (3,) float, metres
        Full extents along the box's own x, y and z axes.
    yaw : float, radians
        Rotation about world z of the box's x axis.
    """

    centre: tuple
    size: tuple
    yaw: float

    @property
    def z_range(self) -> tuple:
        """(bottom, top) heights, metres."""
        return (self.centre[2] - self.size[2] / 2.0, self.centre[2] + self.size[2] / 2.0)

    def corners_xy(self) -> np.ndarray:
        """(4, 2) float64: footprint corners, counter-clockwise, metres."""
        return rectangle_corners(self.centre[:2], self.size[:2], self.yaw)


def rotation_z(yaw: float) -> np.ndarray:
    """(2, 2) rotation matrix of a planar angle ``yaw`` (radians)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def rectangle_corners(centre_xy, size_xy, yaw: float) -> np.ndarray:
    """Corners of a rotated rectangle.

    Parameters
    ----------
    centre_xy : (2,) float, metres
    size_xy : (2,) float, metres
        Full extents along the rectangle's own axes.
    yaw : float, radians

    Returns
    -------
    (4, 2) float64, metres, counter-clockwise.
    """
    hx, hy = size_xy[0] / 2.0, size_xy[1] / 2.0
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return local @ rotation_z(yaw).T + np.asarray(centre_xy, dtype=float)[:2]


def _projection_overlap(corners_a: np.ndarray, corners_b: np.ndarray, axis: np.ndarray) -> float:
    pa, pb = corners_a @ axis, corners_b @ axis
    return min(pa.max(), pb.max()) - max(pa.min(), pb.min())


def rectangles_overlap_depth(corners_a: np.ndarray, corners_b: np.ndarray) -> float:
    """Penetration depth of two convex quadrilaterals (metres); <= 0 when separated.

    The depth is the smallest overlap of the projections on the four edge normals
    (separating axis theorem), so a depth of 2 mm means the shapes would have to move
    2 mm apart along some direction to touch.
    """
    depth = math.inf
    for corners in (corners_a, corners_b):
        for i in range(2):
            edge = corners[i + 1] - corners[i]
            norm = math.hypot(edge[0], edge[1])
            if norm < 1e-12:
                continue
            axis = np.array([-edge[1], edge[0]]) / norm
            depth = min(depth, _projection_overlap(corners_a, corners_b, axis))
    return depth


def boxes_overlap_depth(a: UprightBox, b: UprightBox) -> float:
    """Penetration depth of two upright boxes, metres; <= 0 when they do not intersect."""
    za, zb = a.z_range, b.z_range
    dz = min(za[1], zb[1]) - max(za[0], zb[0])
    if dz <= 0.0:
        return dz
    return min(dz, rectangles_overlap_depth(a.corners_xy(), b.corners_xy()))


def polygon_signed_area(vertices: np.ndarray) -> float:
    """Signed area (m^2) of a polygon, positive when counter-clockwise."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def points_in_polygon(points_xy: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Even-odd test of points against a simple polygon.

    Parameters
    ----------
    points_xy : (n, 2) float, metres
    vertices : (m, 2) float, metres

    Returns
    -------
    (n,) bool
        True strictly inside (points on the boundary may go either way).
    """
    p = np.atleast_2d(np.asarray(points_xy, dtype=float))
    v = np.asarray(vertices, dtype=float)
    w = np.roll(v, -1, axis=0)
    x, y = p[:, 0:1], p[:, 1:2]                     # (n, 1) against the (m,) edges
    x0, y0, x1, y1 = v[:, 0], v[:, 1], w[:, 0], w[:, 1]
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide='ignore', invalid='ignore'):
        x_at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return (np.count_nonzero(crosses & (x < x_at), axis=1) % 2).astype(bool)


def rectangle_inside_polygon(corners: np.ndarray, vertices: np.ndarray, margin: float = 0.0) -> bool:
    """Whether a convex quadrilateral lies inside a simple polygon.

    All corners must be inside, and no polygon vertex may lie inside the rectangle
    (which catches a rectangle that spans the notch of an L-shaped room).
    ``margin`` (metres) shrinks the test: corners must be that far from every edge.
    """
    corners = np.asarray(corners, dtype=float)
    vertices = np.asarray(vertices, dtype=float)
    if not points_in_polygon(corners, vertices).all():
        return False
    for corner in corners:
        if distance_to_polygon_boundary(corner, vertices) < margin:
            return False
    centre = corners.mean(axis=0)
    shrunk = centre + (corners - centre) * (1.0 - 1e-6)
    return not points_in_polygon(vertices, shrunk).any()


def distance_to_polygon_boundary(point_xy, vertices: np.ndarray) -> float:
    """Distance (metres) from a point to the nearest polygon edge."""
    p = np.asarray(point_xy, dtype=float)[:2]
    a = np.asarray(vertices, dtype=float)
    ab = np.roll(a, -1, axis=0) - a
    t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-18), 0.0, 1.0)
    d = a + t[:, None] * ab - p
    return float(np.sqrt((d * d).sum(axis=1)).min())


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi), radians."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
