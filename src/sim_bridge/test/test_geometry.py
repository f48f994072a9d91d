"""Upright-box and polygon geometry."""
import math

import numpy as np
import pytest

from sim_bridge.geometry import (UprightBox, boxes_overlap_depth, distance_to_polygon_boundary,
                                 points_in_polygon, polygon_signed_area, rectangle_corners,
                                 rectangle_inside_polygon, wrap_angle)

L_SHAPE = np.array([(0, 0), (4, 0), (4, 2), (2, 2), (2, 4), (0, 4)], dtype=float)


def test_points_in_an_l_shaped_polygon():
    pts = np.array([(1, 1), (3, 1), (1, 3), (3, 3), (5, 1), (-1, 1)], dtype=float)
    np.testing.assert_array_equal(points_in_polygon(pts, L_SHAPE),
                                  [True, True, True, False, False, False])
    assert points_in_polygon((1.0, 1.0), L_SHAPE).shape == (1,)


def test_signed_area_and_boundary_distance():
    assert polygon_signed_area(L_SHAPE) == pytest.approx(12.0)
    assert polygon_signed_area(L_SHAPE[::-1]) == pytest.approx(-12.0)
    assert distance_to_polygon_boundary((1.0, 1.0), L_SHAPE) == pytest.approx(1.0)
    assert distance_to_polygon_boundary((3.0, 3.0), L_SHAPE) == pytest.approx(1.0)
    assert distance_to_polygon_boundary((5.0, 3.0), L_SHAPE) == pytest.approx(math.sqrt(2))
    assert distance_to_polygon_boundary((3.5, 1.0), L_SHAPE) == pytest.approx(0.5)
    assert distance_to_polygon_boundary((1.5, 1.9), L_SHAPE) == pytest.approx(math.hypot(0.5, 0.1))


def test_rectangle_inside_polygon_catches_the_notch_and_margins():
    assert rectangle_inside_polygon(rectangle_corners((1, 1), (1, 1), 0.0), L_SHAPE)
    # All four corners inside, but the rectangle spans the notch corner (2, 2).
    spanning = np.array([(1.0, 1.5), (3.5, 1.5), (3.5, 1.9), (1.5, 3.5)])
    assert points_in_polygon(spanning, L_SHAPE).all()
    assert not rectangle_inside_polygon(spanning, L_SHAPE)
    near_wall = rectangle_corners((0.6, 1.0), (1.0, 1.0), 0.0)
    assert rectangle_inside_polygon(near_wall, L_SHAPE, margin=0.05)
    assert not rectangle_inside_polygon(near_wall, L_SHAPE, margin=0.2)


def test_box_overlap_depth():
    a = UprightBox((0.0, 0.0, 0.5), (1.0, 1.0, 1.0), 0.0)
    assert boxes_overlap_depth(a, UprightBox((0.9, 0.0, 0.5), (1.0, 1.0, 1.0), 0.0)) == \
        pytest.approx(0.1)
    assert boxes_overlap_depth(a, UprightBox((0.0, 0.0, 1.5), (1.0, 1.0, 1.0), 0.0)) <= 0.0
    # A box turned 45 degrees whose corner just reaches into the other.
    turned = UprightBox((0.5 + math.sqrt(0.5) - 0.05, 0.0, 0.5), (1.0, 1.0, 1.0), math.pi / 4)
    assert boxes_overlap_depth(a, turned) == pytest.approx(0.05, abs=1e-9)
    far = UprightBox((0.5 + math.sqrt(0.5) + 0.05, 0.0, 0.5), (1.0, 1.0, 1.0), math.pi / 4)
    assert boxes_overlap_depth(a, far) < 0


def test_wrap_angle():
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert -math.pi <= wrap_angle(math.pi) < math.pi
