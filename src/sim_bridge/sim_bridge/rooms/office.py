"""Offices: desks with chairs against the walls, shelves, a cabinet with the printer;
monitors, keyboards and mice in front of the seated person (docs/room_generation_rules.md)."""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.geometry import polygon_signed_area
from sim_bridge.room_builder import RoomBuilder, any_yaw, fixed, on_surface
from sim_bridge.rooms.common import (corner_spots, desk_objects, desk_with_chair, inside_top,
                                     shelf, shelf_objects, sites_of)


def layout(b: RoomBuilder) -> bool:
    """Furniture of an office and its use sites; False when the room cannot hold a desk."""
    area = polygon_signed_area(b.outline)
    n_desks = 1 if area < 10 else int(b.rng.integers(1, 3)) if area < 16 else int(b.rng.integers(2, 4))
    desks = []
    for _ in range(n_desks):
        desk = desk_with_chair(b)
        if desk is None:
            break
        desks.append(desk)
    if not desks:
        return False
    for _ in range(int(b.rng.integers(1, 3))):
        shelf(b)
    if b.rng.uniform() < 0.6:
        cab = b.place_against_wall('cabinet', fm.cabinet_block(0.5, b.rng.uniform(0.6, 1.0), 0.7),
                                   clear=0.7)
        if cab is not None:
            b.add_site(np.asarray(cab.position[:2]) + cab.facing() * 0.6, cab.yaw + math.pi,
                       'standing', cab, edge=0.35)
            printer = b.add_furniture('printer', fm.printer(), cab.position[:2],
                                      cab.yaw + b.rng.normal(0, math.radians(5)),
                                      z=cab.size[2], support=cab.id)
            if not inside_top(printer, cab):
                b.remove_last_furniture()
    return True


def arrange(b: RoomBuilder, rng):
    """Objects of one arrangement: desk work, shelves, the cabinet, a floor light, a bucket."""
    for f in b.furniture:
        if f.category == 'desk':
            for site in sites_of(b, f):
                desk_objects(b, rng, f, site)
        elif f.category == 'shelf':
            shelf_objects(b, rng, f, ('book', 'book', 'book', 'decoration', 'paper'))
        elif f.category == 'cabinet':
            top = b.surfaces(f)[-1]
            for category in ('paper', 'book', 'decoration'):
                if rng.uniform() < 0.4:
                    b.place_object(rng, category, top, on_surface(top, rng),
                                   fixed(f.yaw, math.radians(20), rng))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'floor_light', b.floor(), corner_spots(b, rng), any_yaw(rng),
                       avoid_clears=True)
    if rng.uniform() < 0.25:
        b.place_object(rng, 'clean_tool', b.floor(), corner_spots(b, rng), any_yaw(rng),
                       variant='floor', avoid_clears=True)
