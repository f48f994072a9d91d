"""Bedrooms: a bed with its head board against a wall, nightstands, a desk, a shelf;
things used sitting on the bed and shoes where one gets up (docs/room_generation_rules.md)."""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.geometry import rectangle_corners
from sim_bridge.room_builder import RoomBuilder, any_yaw, face, fixed, near_site, on_surface
from sim_bridge.rooms.common import (corner_spots, desk_objects, desk_with_chair, shelf,
                                     shelf_objects, shoes_by_door, sites_of)


def layout(b: RoomBuilder) -> bool:
    """Bed, nightstands, desk, shelf and their use sites; False when no bed fits."""
    u = b.rng.uniform
    widths = [w for w in (0.9, 1.2, 1.4, 1.6, 1.8)
              if w + 1.2 < float(np.ptp(b.outline, axis=0).min())]
    if not widths:
        return False
    width = float(b.rng.choice(widths))
    length = u(1.95, 2.1)
    model = fm.bed(length, width, mattress_top=u(0.45, 0.55), head_height=u(0.8, 1.1))
    chosen = {}

    def side_zones(centre, yaw):
        # Room to get in on at least one side, away from the head board.
        side = 1.0 if b.rng.uniform() < 0.5 else -1.0
        chosen['side'] = side
        f = np.array([math.cos(yaw), math.sin(yaw)])
        left = np.array([-f[1], f[0]])
        c = np.asarray(centre) + f * 0.25 + left * side * (width / 2.0 + 0.3)
        return [rectangle_corners(c, (length - 0.5, 0.6), yaw)]

    bed = b.place_against_wall('bed', model, clear=0.6, extra_zones=side_zones)
    if bed is None:
        return False
    facing = bed.facing()
    left = np.array([-facing[1], facing[0]])
    free_side = chosen['side']
    for s in (1.0, -1.0):
        if s != free_side and b.rng.uniform() < 0.4:
            continue
        nd, nw = u(0.38, 0.45), u(0.4, 0.5)
        xy = (np.asarray(bed.position[:2]) + facing * (-length / 2.0 + nd / 2.0)
              + left * s * (width / 2.0 + 0.05 + nw / 2.0))
        if b.footprint_free(xy, (nd, nw), bed.yaw):
            stand = b.add_furniture('nightstand', fm.cabinet_block(nd, nw, u(0.5, 0.62)), xy,
                                    bed.yaw)
            b.add_site(np.asarray(bed.position[:2]) + facing * (-length / 2.0 + 0.5)
                       + left * s * (width / 2.0 - 0.25), bed.yaw, 'sitting', stand, edge=0.3)
    # Sitting on the edge of the bed, and sitting up against the head board.
    b.add_site(np.asarray(bed.position[:2]) + facing * u(-0.2, 0.4)
               + left * free_side * (width / 2.0 - 0.2), bed.yaw + free_side * math.pi / 2.0,
               'sitting', bed, edge=0.25)
    b.add_site(np.asarray(bed.position[:2]) + facing * (-length / 2.0 + 0.45), bed.yaw, 'sitting',
               bed, edge=0.3)
    if u() < 0.5:
        desk_with_chair(b, clear=1.0)
    if u() < 0.6:
        shelf(b)
    return True


def arrange(b: RoomBuilder, rng):
    """Objects of one arrangement: on the bed, the nightstands, the desk, shoes, shelves."""
    n = math.radians
    bed = next(f for f in b.furniture if f.category == 'bed')
    bed_sites = sites_of(b, bed)
    edge_site, head_site = bed_sites[0], bed_sites[1]
    quilt = b.surfaces(bed)[-1]   # the highest face of the bed is the quilt
    for _ in range(int(rng.integers(0, 3))):
        b.place_object(rng, 'cushion', quilt, near_site(head_site, (0.3, 0.7), (-0.5, 0.5), rng),
                       fixed(bed.yaw + math.pi, n(15), rng))
    for category, p, site in (('laptop', 0.3, head_site), ('book', 0.35, head_site),
                              ('phone', 0.2, edge_site), ('paper', 0.1, head_site)):
        if rng.uniform() < p:
            b.place_object(rng, category, quilt, near_site(site, (0.3, 0.9), (-0.4, 0.4), rng),
                           face(site.xy, n(20), rng))
    if rng.uniform() < 0.75:   # shoes in front of the feet of the person getting up
        b.place_object(rng, 'shoe', b.floor(), near_site(edge_site, (0.3, 0.5), (-0.25, 0.25), rng),
                       fixed(edge_site.yaw, n(20), rng))
    for f in b.furniture:
        if f.category == 'nightstand':
            top = b.surfaces(f)[-1]
            site = sites_of(b, f)[0]
            for category, p in (('desk_light', 0.7), ('phone', 0.5), ('book', 0.45),
                                ('dishware', 0.35), ('decoration', 0.3), ('remote_control', 0.1)):
                if rng.uniform() < p:
                    b.place_object(rng, category, top, on_surface(top, rng, margin=0.04),
                                   face(site.xy, n(30), rng),
                                   variant='mug' if category == 'dishware' else '')
        elif f.category == 'desk':
            for site in sites_of(b, f):
                desk_objects(b, rng, f, site, primary='laptop' if rng.uniform() < 0.6 else 'monitor')
        elif f.category == 'shelf':
            shelf_objects(b, rng, f, ('book', 'book', 'decoration', 'cushion'))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'floor_light', b.floor(), corner_spots(b, rng), any_yaw(rng),
                       avoid_clears=True)
    shoes_by_door(b, rng, 0.3)
