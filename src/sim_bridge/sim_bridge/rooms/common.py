"""Pieces shared by the room types: desks with chairs, shelves, what people keep on them,
floor spots, clutter and shoes by the door (rules in docs/room_generation_rules.md)."""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.geometry import points_in_polygon, rectangle_corners, rotation_z
from sim_bridge.object_models import object_model
from sim_bridge.room_builder import (RoomBuilder, any_yaw, face, fixed, near_site,
                                     on_surface)
from sim_bridge.scene_format import wall_segments


def desk_with_chair(b: RoomBuilder, clear=1.1):
    """A desk against a wall, a chair at it and the seated use site. Returns the desk."""
    u = b.rng.uniform
    depth, width, height = u(0.6, 0.8), u(1.1, 1.8), u(0.72, 0.76)
    drawer = int(b.rng.choice([-1, 0, 1]))
    desk = b.place_against_wall('desk', fm.table(depth, width, height, drawer_side=drawer),
                                clear=clear)
    if desk is None:
        return None
    seat = u(0.42, 0.5)
    gap = u(0.05, 0.2)
    lateral = u(-0.12, 0.12) * width
    facing = desk.facing()
    left = np.array([-facing[1], facing[0]])
    xy = np.asarray(desk.position[:2]) + facing * (depth / 2.0 + gap + seat / 2.0) + left * lateral
    chair_yaw = desk.yaw + math.pi + b.rng.normal(0.0, math.radians(8))
    chair = b.add_furniture('chair', fm.chair(seat=seat, seat_height=u(0.43, 0.48),
                                              back_height=u(0.4, 0.5)), xy, chair_yaw)
    if b.collides(chair):
        b.remove_last_furniture()   # the chair
        b.remove_last_furniture()   # and the desk it belongs to
        return None
    # The person sits on the chair (or on where a chair would be) facing the desk.
    b.add_site(xy, desk.yaw + math.pi, 'sitting', desk, edge=gap + seat / 2.0)
    # A computer tower on the floor under the desk, away from the drawer, or on the desk.
    r = b.rng.uniform()
    if r < 0.55:
        side = -drawer if drawer else int(b.rng.choice([-1, 1]))
        local = np.array([-depth / 2.0 + 0.04 + 0.225, side * (width / 2.0 - 0.2)])
        cxy = np.asarray(desk.position[:2]) + rotation_z(desk.yaw) @ local
        tower = b.add_furniture('cpu', fm.cpu(), cxy, desk.yaw)
        if b.collides(tower):
            b.remove_last_furniture()
    elif r < 0.75:
        side = int(b.rng.choice([-1, 1]))
        local = np.array([-depth / 2.0 + 0.03 + 0.225, side * (width / 2.0 - 0.12)])
        cxy = np.asarray(desk.position[:2]) + rotation_z(desk.yaw) @ local
        tower = b.add_furniture('cpu', fm.cpu(), cxy, desk.yaw, z=desk.size[2], support=desk.id)
        if b.collides(tower) or not inside_top(tower, desk):
            b.remove_last_furniture()
    return desk


def inside_top(item, desk) -> bool:
    """Whether an item's footprint lies on the top (first part) of a piece of furniture."""
    top = desk.part_boxes()[0].corners_xy()
    return bool(points_in_polygon(rectangle_corners(item.position[:2], item.size[:2], item.yaw),
                                  top).all())


def shelf(b: RoomBuilder, max_height=2.0):
    """A shelf against a wall and the standing use site in front of it (or None)."""
    u = b.rng.uniform
    height = u(0.8, max_height)
    levels = max(2, int(round(height / 0.36)))
    shelf = b.place_against_wall('shelf', fm.shelf(u(0.28, 0.4), u(0.6, 1.2), height, levels),
                                 clear=0.8)
    if shelf is not None:
        b.add_site(np.asarray(shelf.position[:2]) + shelf.facing() * (shelf.size[0] / 2.0 + 0.4),
                   shelf.yaw + math.pi, 'standing', shelf, edge=0.4)
    return shelf


def sites_of(b, item):
    """The use sites of a piece of furniture."""
    return [s for s in b.sites if s.furniture == item.id]


def desk_objects(b, rng, desk, site, primary=None):
    """What a person seated at a desk works with, within reach."""
    e, d, w = site.edge, desk.size[0], desk.size[1]
    top = b.surfaces(desk)[-1]
    n = math.radians
    primary = primary or ('monitor' if rng.uniform() < 0.75 else 'laptop')
    if primary == 'monitor':
        n_mon = 2 if rng.uniform() < 0.25 and w > 1.3 else 1
        for k in range(n_mon):
            lat = 0.0 if n_mon == 1 else (k - 0.5) * 0.58
            b.place_object(rng, 'monitor', top,
                           near_site(site, (e + 0.5 * d, e + d - 0.12), (lat - 0.1, lat + 0.1), rng),
                           face(site.xy, n(8), rng))
        b.place_object(rng, 'keyboard', top, near_site(site, (e + 0.1, e + 0.25), (-0.08, 0.08), rng),
                       face(site.xy, n(5), rng))
    else:
        b.place_object(rng, 'laptop', top, near_site(site, (e + 0.15, e + 0.35), (-0.12, 0.12), rng),
                       face(site.xy, n(8), rng))
    if primary == 'monitor' or rng.uniform() < 0.5:
        hand = -1.0 if rng.uniform() < 0.88 else 1.0   # most people use the mouse on the right
        b.place_object(rng, 'mouse', top,
                       near_site(site, (e + 0.08, e + 0.3), sorted((hand * 0.26, hand * 0.4)), rng),
                       fixed(site.yaw + math.pi, n(15), rng))
    side = float(rng.choice([-1.0, 1.0]))
    if rng.uniform() < 0.5:
        b.place_object(rng, 'desk_light', top,
                       near_site(site, (e + d - 0.3, e + d - 0.1),
                                 sorted((side * 0.4, side * (w / 2.0 - 0.1))), rng),
                       face(site.xy, n(20), rng))
    if rng.uniform() < 0.6:
        b.place_object(rng, 'dishware', top,
                       near_site(site, (e + 0.1, e + 0.4), sorted((-side * 0.3, -side * 0.55)), rng),
                       any_yaw(rng), variant='mug')
    for _ in range(int(rng.integers(0, 3))):
        b.place_object(rng, 'pen', top, near_site(site, (e + 0.05, e + 0.45), (-0.5, 0.5), rng),
                       any_yaw(rng))
    for _ in range(int(rng.integers(0, 3))):
        b.place_object(rng, 'paper', top,
                       near_site(site, (e + 0.05, e + 0.4), (-0.6, 0.6), rng),
                       face(site.xy, n(20), rng))
    if rng.uniform() < 0.6:
        b.place_object(rng, 'phone', top, near_site(site, (e + 0.05, e + 0.35), (-0.55, 0.55), rng),
                       face(site.xy, n(30), rng))
    for _ in range(int(rng.integers(0, 3))):
        b.place_object(rng, 'book', top, near_site(site, (e + 0.1, e + d - 0.1), (-w / 2, w / 2), rng),
                       face(site.xy, n(25), rng))
    if rng.uniform() < 0.2:
        b.place_object(rng, 'food', top, near_site(site, (e + 0.1, e + 0.4), (-0.6, 0.6), rng),
                       any_yaw(rng))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'decoration', top,
                       near_site(site, (e + d - 0.2, e + d - 0.05), (-w / 2, w / 2), rng),
                       face(site.xy, n(20), rng))


def shelf_objects(b, rng, shelf, categories=('book', 'book', 'book', 'decoration')):
    """Stored things on a shelf: rows of upright books, a few other objects."""
    for surface in b.surfaces(shelf):
        if rng.uniform() < 0.25:
            continue   # an empty board
        category = categories[int(rng.integers(len(categories)))]
        if category == 'book':
            book_row(b, rng, shelf, surface)
        else:
            b.place_object(rng, category, surface, on_surface(surface, rng),
                           fixed(shelf.yaw, math.radians(10), rng))


def book_row(b, rng, shelf, surface):
    """Upright books side by side from one end of a board, spines to the front."""
    width = shelf.size[1] - 0.04
    left = np.array([-math.sin(shelf.yaw), math.cos(shelf.yaw)])
    start = -width / 2.0 + 0.01 if rng.uniform() < 0.5 else None
    n_books = int(rng.integers(1, 5))
    y = start if start is not None else rng.uniform(-width / 2.0 + 0.01, 0.0)
    centre = np.asarray(surface.corners, dtype=float).mean(axis=0)
    for _ in range(n_books):
        size, parts = object_model('book', rng, 'upright')
        y_mid = y + size[1] / 2.0
        xy = centre + left * y_mid + shelf.facing() * rng.uniform(-0.01, 0.01)
        placed = b.place_object(rng, 'book', surface, lambda xy=xy: xy,
                                fixed(shelf.yaw, math.radians(2), rng), model=(size, parts),
                                tries=1)
        if placed is None:
            break
        y += size[1] + rng.uniform(0.0, 0.01)


def floor_spot_near(b, rng, xy, radius):
    """Sampler of floor points within ``radius`` metres of ``xy``."""
    def sample():
        a, r = rng.uniform(-math.pi, math.pi), radius * math.sqrt(rng.uniform())
        return np.asarray(xy) + r * np.array([math.cos(a), math.sin(a)])
    return sample


def corner_spots(b, rng):
    """Sampler of floor points near a room corner."""
    outline = b.outline

    def sample():
        corner = outline[int(rng.integers(len(outline)))]
        inward = np.sign(outline.mean(axis=0) - corner)
        return corner + inward * rng.uniform(0.2, 0.5, size=2)
    return sample


def clutter(b, rng):
    """A few things left where they do not belong: some realistic mess."""
    n = int(rng.integers(0, 4))
    surfaces = [s for f in b.furniture for s in b.surfaces(f)] + [b.floor()]
    for _ in range(n):
        category = ('paper', 'book', 'dishware', 'pen', 'phone', 'shoe')[int(rng.integers(6))]
        if category == 'shoe':
            surface = b.floor()
        else:
            surface = surfaces[int(rng.integers(len(surfaces)))]
        sampler = (floor_spot_near(b, rng, b.outline.mean(axis=0), 2.5) if surface.item is None
                   else on_surface(surface, rng))
        b.place_object(rng, category, surface, sampler, any_yaw(rng), avoid_clears=True)


def shoes_by_door(b, rng, p):
    """Shoes on the floor beside the door, where people take them off."""
    for door in b.room.doors:
        if rng.uniform() >= p:
            continue
        a, c = (np.asarray(q, dtype=float) for q in wall_segments(b.room)[door.wall])
        along = (c - a) / np.linalg.norm(c - a)
        inward = np.array([-along[1], along[0]])
        side = float(rng.choice([-1.0, 1.0]))
        spot = a + along * (door.offset + side * (door.width / 2.0 + 0.35)) + inward * 0.25
        for _ in range(int(rng.integers(1, 3))):
            b.place_object(rng, 'shoe', b.floor(), floor_spot_near(b, rng, spot, 0.2),
                           fixed(math.atan2(inward[1], inward[0]) + math.pi, math.radians(25), rng),
                           avoid_clears=False)
