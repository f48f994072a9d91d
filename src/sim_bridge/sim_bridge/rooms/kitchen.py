"""Kitchens: counter runs with standing use sites, a dining table with chairs, a shelf;
cooking, preparing, cleaning and storing along the counters (docs/room_generation_rules.md)."""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.geometry import rectangle_corners
from sim_bridge.room_builder import RoomBuilder, any_yaw, fixed, near_site, on_surface
from sim_bridge.rooms.common import corner_spots, floor_spot_near, shelf, shelf_objects, sites_of
from sim_bridge.scene_format import wall_segments


def layout(b: RoomBuilder) -> bool:
    """Counters, a dining table with chairs, a shelf and their use sites; False without a counter."""
    u = b.rng.uniform
    runs = []
    for k in range(2 if u() < 0.55 else 1):
        segs = [math.dist(*s) for s in wall_segments(b.room)]
        walls = sorted(range(len(segs)), key=lambda i: -segs[i])[:3]
        length = u(1.8, 3.6) if k == 0 else u(1.2, 2.4)
        length = min(length, max(segs) - 0.3)
        depth = u(0.58, 0.65)
        counter = b.place_against_wall('counter', fm.cabinet_block(depth, length, u(0.88, 0.92)),
                                       clear=1.0, walls=walls if k == 0 else None)
        if counter is None:
            if k == 0:
                return False
            break
        runs.append(counter)
        n_sites = max(1, int(length // 0.9))
        left = np.array([-counter.facing()[1], counter.facing()[0]])
        for j in range(n_sites):
            lateral = (j + 0.5) / n_sites * length - length / 2.0
            xy = (np.asarray(counter.position[:2]) + counter.facing() * (depth / 2.0 + 0.35)
                  + left * lateral)
            b.add_site(xy, counter.yaw + math.pi, 'standing', counter, edge=0.35)
    if u() < 0.85:
        dining_table(b, chairs=(2, 5))
    if u() < 0.5:
        shelf(b, max_height=1.9)
    return True


def dining_table(b: RoomBuilder, chairs=(2, 5)):
    """A free-standing table with chairs around it, 0.6 m free all round."""
    u = b.rng.uniform
    depth, width, height = u(0.75, 0.95), u(1.0, 1.6), u(0.73, 0.77)
    (x0, y0), (x1, y1) = b.outline.min(axis=0), b.outline.max(axis=0)
    for _ in range(150):
        yaw = float(b.rng.choice([0.0, math.pi / 2.0]))
        centre = np.array([u(x0, x1), u(y0, y1)])
        zone = rectangle_corners(centre, (depth + 1.2, width + 1.2), yaw)
        if b.footprint_free(centre, (depth, width), yaw, [zone]):
            table = b.add_furniture('dining_table', fm.table(depth, width, height), centre, yaw,
                                    [zone])
            break
    else:
        return None
    n_chairs = int(b.rng.integers(*chairs))
    spots = [(s, lat) for s in (1, -1) for lat in ((-0.3, 0.3) if width >= 1.3 else (0.0,))]
    b.rng.shuffle(spots)
    facing = table.facing()
    left = np.array([-facing[1], facing[0]])
    for s, lat in spots[:n_chairs]:
        seat = u(0.42, 0.48)
        gap = u(0.0, 0.15)
        xy = (np.asarray(table.position[:2]) + s * facing * (depth / 2.0 + gap + seat / 2.0)
              + left * lat * width)
        yaw_in = table.yaw + (math.pi if s > 0 else 0.0)
        chair = b.add_furniture('chair', fm.chair(seat=seat), xy,
                                yaw_in + b.rng.normal(0, math.radians(6)))
        if b.collides(chair):
            b.remove_last_furniture()
            continue
        b.add_site(xy, yaw_in, 'sitting', table, edge=gap + seat / 2.0)
    return table


def arrange(b: RoomBuilder, rng):
    """Objects of one arrangement: counter tasks, laid places at the table, stored things."""
    n = math.radians
    for f in b.furniture:
        if f.category == 'counter':
            top = b.surfaces(f)[-1]
            sites = sites_of(b, f)
            order = list(range(len(sites)))
            rng.shuffle(order)
            for rank, j in enumerate(order):
                site = sites[j]
                e = site.edge
                task = ('cook', 'prepare', 'clean', 'store')[rank % 4]
                reach = (e + 0.1, e + 0.5)
                if task == 'cook':
                    b.place_object(rng, 'pan', top, near_site(site, reach, (-0.35, 0.35), rng),
                                   fixed(site.yaw + math.pi + rng.choice([-1, 1]) * n(60), n(20), rng))
                    b.place_object(rng, 'utensil', top, near_site(site, reach, (-0.45, 0.45), rng),
                                   any_yaw(rng))
                elif task == 'prepare':
                    for variant in ('plate', 'bowl', ''):
                        if rng.uniform() < 0.7:
                            b.place_object(rng, 'dishware', top,
                                           near_site(site, reach, (-0.4, 0.4), rng),
                                           any_yaw(rng), variant=variant)
                    b.place_object(rng, 'utensil', top, near_site(site, reach, (-0.4, 0.4), rng),
                                   any_yaw(rng))
                    b.place_object(rng, 'food', top, near_site(site, reach, (-0.4, 0.4), rng),
                                   any_yaw(rng))
                elif task == 'clean':
                    b.place_object(rng, 'clean_tool', top,
                                   near_site(site, (e + 0.3, e + 0.55), (-0.4, 0.4), rng),
                                   any_yaw(rng))
                    b.place_object(rng, 'dishware', top, near_site(site, reach, (-0.4, 0.4), rng),
                                   any_yaw(rng), variant='mug')
                else:
                    for _ in range(int(rng.integers(1, 4))):
                        b.place_object(rng, 'food', top,
                                       near_site(site, (e + 0.35, e + 0.55), (-0.45, 0.45), rng),
                                       fixed(f.yaw, n(15), rng))
            if rng.uniform() < 0.4:
                b.place_object(rng, 'decoration', top, on_surface(top, rng), any_yaw(rng))
            if rng.uniform() < 0.3:
                b.place_object(rng, 'phone', top, on_surface(top, rng), any_yaw(rng))
            if rng.uniform() < 0.25:
                b.place_object(rng, 'book', top, on_surface(top, rng), any_yaw(rng))
        elif f.category == 'dining_table':
            top = b.surfaces(f)[-1]
            for site in sites_of(b, f):
                if rng.uniform() < 0.25:
                    continue   # nobody eats here now
                e = site.edge
                b.place_object(rng, 'dishware', top, near_site(site, (e + 0.15, e + 0.25),
                                                               (-0.05, 0.05), rng),
                               any_yaw(rng), variant='plate')
                b.place_object(rng, 'utensil', top, near_site(site, (e + 0.1, e + 0.3),
                                                              (-0.24, -0.16), rng),
                               fixed(site.yaw, n(8), rng))
                if rng.uniform() < 0.5:
                    b.place_object(rng, 'dishware', top, near_site(site, (e + 0.3, e + 0.4),
                                                                   (-0.3, -0.15), rng),
                                   any_yaw(rng), variant='mug')
            centre = np.asarray(f.position[:2])
            for category, p in (('food', 0.7), ('decoration', 0.4), ('food', 0.3)):
                if rng.uniform() < p:
                    b.place_object(rng, category, top, floor_spot_near(b, rng, centre, 0.2),
                                   any_yaw(rng))
        elif f.category == 'shelf':
            shelf_objects(b, rng, f, ('dishware', 'food', 'book', 'decoration'))
    if rng.uniform() < 0.5:
        b.place_object(rng, 'clean_tool', b.floor(), corner_spots(b, rng), any_yaw(rng),
                       variant='floor', avoid_clears=True)
