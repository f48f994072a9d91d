"""Living rooms: a sofa facing the TV on the opposite wall, a coffee table, an armchair,
a shelf; what people on the sofa use within reach (docs/room_generation_rules.md)."""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.object_models import object_model
from sim_bridge.room_builder import RoomBuilder, any_yaw, face, fixed, near_site, on_surface
from sim_bridge.rooms.common import floor_spot_near, shelf, shelf_objects, shoes_by_door, sites_of


def layout(b: RoomBuilder) -> bool:
    """Sofa, the TV stand it faces, coffee table, armchair, shelf; False when no TV wall fits."""
    u = b.rng.uniform
    depth, width = u(0.85, 0.95), u(1.6, 2.4)
    coffee_d = u(0.5, 0.65)
    gap = u(0.35, 0.5)
    sofa = b.place_against_wall('sofa', fm.sofa(depth, width), clear=gap + coffee_d + 0.45)
    if sofa is None:
        return False
    # The TV stands on the wall the sofa faces, across from the sofa.
    facing = sofa.facing()
    stand_d, stand_w = u(0.4, 0.5), u(1.0, 1.8)
    stand_model = fm.cabinet_block(stand_d, stand_w, u(0.45, 0.6))
    best = None
    for centre, yaw, wall in b.wall_poses(stand_d, stand_w, n=200):
        normal = np.array([math.cos(yaw), math.sin(yaw)])
        if normal @ facing > -0.99:
            continue
        offset = centre - np.asarray(sofa.position[:2])
        distance = offset @ facing
        lateral = abs(offset @ np.array([-facing[1], facing[0]]))
        if not 2.0 <= distance <= 6.5 or lateral > 0.4:
            continue
        if b.footprint_free(centre, (stand_d, stand_w), yaw,
                            [b.front_zone(centre, stand_d, stand_w, yaw, 0.5)]):
            if best is None or lateral < best[0]:
                best = (lateral, centre, yaw)
    if best is None:
        return False
    _, centre, yaw = best
    stand = b.add_furniture('tv_stand', stand_model, centre, yaw,
                            [b.front_zone(centre, stand_d, stand_w, yaw, 0.5)])
    n_seats = 2 if width < 2.0 else 3
    left = np.array([-facing[1], facing[0]])
    inner = width - 0.4
    for k in range(n_seats):
        lateral = (k + 0.5) / n_seats * inner - inner / 2.0
        xy = np.asarray(sofa.position[:2]) + facing * 0.1 + left * lateral
        b.add_site(xy, sofa.yaw, 'sitting', stand, edge=depth / 2.0 - 0.1 + gap)
    if u() < 0.85:
        xy = np.asarray(sofa.position[:2]) + facing * (depth / 2.0 + gap + coffee_d / 2.0)
        cw = u(0.8, min(1.3, width - 0.3))
        table = b.add_furniture('coffee_table', fm.table(coffee_d, cw, u(0.38, 0.46)), xy,
                                sofa.yaw)
        if b.collides(table):
            b.remove_last_furniture()
    if u() < 0.5:
        chair = b.place_against_wall('armchair', fm.armchair(u(0.75, 0.85), u(0.75, 0.85)),
                                     clear=0.8)
        if chair is not None:
            b.add_site(np.asarray(chair.position[:2]) + chair.facing() * 0.1, chair.yaw, 'sitting',
                       chair, edge=0.5)
    if u() < 0.7:
        shelf(b)
    return True


def arrange(b: RoomBuilder, rng):
    """Objects of one arrangement: the TV, things within reach of the sofa, cushions, shelves."""
    n = math.radians
    sofa = next(f for f in b.furniture if f.category == 'sofa')
    stand = next(f for f in b.furniture if f.category == 'tv_stand')
    seats = sites_of(b, stand)
    viewer = np.mean([s.xy for s in seats], axis=0)
    stand_top = b.surfaces(stand)[-1]
    tv_model = object_model('tv', rng)
    while tv_model[0][1] > stand.size[1] - 0.04:   # a TV no wider than its stand
        tv_model = object_model('tv', rng)
    left = np.array([-stand.facing()[1], stand.facing()[0]])
    centre = np.asarray(stand.position[:2]) - stand.facing() * 0.02
    b.place_object(rng, 'tv', stand_top, lambda: centre + left * rng.normal(0, 0.05),
                   face(viewer, n(3), rng), tries=40, model=tv_model)
    for category, p in (('decoration', 0.6), ('decoration', 0.3), ('remote_control', 0.2),
                        ('book', 0.3), ('dishware', 0.2)):
        if rng.uniform() < p:
            b.place_object(rng, category, stand_top, on_surface(stand_top, rng),
                           fixed(stand.yaw, n(15), rng))
    seat_surface = b.surfaces(sofa)[-1]
    for _ in range(int(rng.integers(1, 4))):   # cushions against the back rest
        left = np.array([-sofa.facing()[1], sofa.facing()[0]])
        back = np.asarray(sofa.position[:2]) + sofa.facing() * (-sofa.size[0] / 2.0 + 0.2 + 0.24)
        w = sofa.size[1] - 0.4
        b.place_object(rng, 'cushion', seat_surface,
                       lambda: back + left * rng.uniform(-w / 2, w / 2),
                       fixed(sofa.yaw, n(12), rng))
    table = next((f for f in b.furniture if f.category == 'coffee_table'), None)
    site = seats[int(rng.integers(len(seats)))]
    if table is not None:
        top = b.surfaces(table)[-1]
        e = site.edge
        b.place_object(rng, 'remote_control', top, near_site(site, (e, e + 0.3), (-0.4, 0.4), rng),
                       face(site.xy, n(30), rng))
        for category, p, variant in (('dishware', 0.7, 'mug'), ('dishware', 0.3, 'mug'),
                                     ('food', 0.5, ''), ('book', 0.6, ''), ('phone', 0.5, ''),
                                     ('decoration', 0.4, ''), ('laptop', 0.25, ''),
                                     ('paper', 0.3, ''), ('pen', 0.2, '')):
            if rng.uniform() < p:
                target = seats[int(rng.integers(len(seats)))]
                b.place_object(rng, category, top,
                               near_site(target, (e, e + table.size[0]), (-0.5, 0.5), rng),
                               face(target.xy, n(25), rng), variant=variant)
    else:
        b.place_object(rng, 'remote_control', seat_surface,
                       near_site(site, (-0.05, 0.15), (-0.5, 0.5), rng), any_yaw(rng))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'phone', seat_surface, near_site(site, (-0.05, 0.15), (-0.5, 0.5), rng),
                       any_yaw(rng))
    if rng.uniform() < 0.6:   # a floor light at an end of the sofa
        side = float(rng.choice([-1.0, 1.0]))
        left = np.array([-sofa.facing()[1], sofa.facing()[0]])
        spot = (np.asarray(sofa.position[:2]) + left * side * (sofa.size[1] / 2.0 + 0.25)
                - sofa.facing() * 0.15)
        b.place_object(rng, 'floor_light', b.floor(), floor_spot_near(b, rng, spot, 0.15),
                       any_yaw(rng))
    for f in b.furniture:
        if f.category == 'shelf':
            shelf_objects(b, rng, f, ('book', 'book', 'decoration', 'dishware'))
        elif f.category == 'armchair' and rng.uniform() < 0.4:
            seat = b.surfaces(f)[-1]
            b.place_object(rng, 'cushion', seat, on_surface(seat, rng, margin=0.1),
                           fixed(f.yaw, n(10), rng))
    shoes_by_door(b, rng, 0.5)
