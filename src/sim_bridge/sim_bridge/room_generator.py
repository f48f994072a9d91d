"""Procedural rooms arranged for human use: offices, kitchens, living rooms and bedrooms.

:func:`generate_room` turns (room type, layout seed, arrangement index) into a validated
:class:`~sim_bridge.scene_format.Scene`. The layout seed fixes the room's shape, size,
door and furniture; the arrangement index fixes where the objects are, so that one room
has several alternative arrangements, as the thesis's rooms were each arranged by three
to five people (Sec. 5.2).

The rules are common sense about rooms, written down in docs/room_generation_rules.md:
furniture stands against walls with walkways kept free, chairs stand at desks and tables,
sofas face the TV; each object goes where a person sitting or standing at a *use site*
would use or store it. The use sites exist only inside the generator (see
:mod:`sim_bridge.room_builder`); they are not in the scene. No formula of the model that
is evaluated on these rooms (thesis Chapter 3) is used here.
"""
from __future__ import annotations

import math

import numpy as np

from sim_bridge import furniture as fm
from sim_bridge.geometry import (points_in_polygon, polygon_signed_area, rectangle_corners,
                                 rotation_z)
from sim_bridge.object_models import object_model
from sim_bridge.room_builder import (RoomBuilder, any_yaw, face, fixed, near_site,
                                     on_surface)
from sim_bridge.scene_format import (ROOM_TYPES, Door, Room, Scene, SceneError, validate_scene,
                                     wall_segments)

#: Alternative arrangements per room used by the data set export (the thesis had 3-5).
DEFAULT_ARRANGEMENTS = 3

# Floor size ranges (x, y) per room type, metres.
_ROOM_SIZES = {'office': ((3.0, 6.0), (2.8, 5.0)), 'kitchen': ((3.0, 5.5), (2.6, 4.5)),
               'living_room': ((3.8, 7.0), (3.3, 5.5)), 'bedroom': ((3.0, 5.0), (2.9, 4.5))}
_L_SHAPE_PROBABILITY = 0.35
_LAYOUT_ATTEMPTS = 60


class GenerationError(RuntimeError):
    """No layout satisfying the rules was found for this seed."""


def scene_id_of(room_type: str, seed: int, arrangement: int) -> str:
    """Identifier of a generated scene, e.g. ``'office_seed3_arr1'``."""
    return f'{room_type}_seed{seed}_arr{arrangement}'


def generate_room(room_type: str, seed: int, arrangement: int = 0) -> Scene:
    """Generate a furnished and arranged room.

    Parameters
    ----------
    room_type : str
        ``'office'``, ``'kitchen'``, ``'living_room'`` or ``'bedroom'``.
    seed : int >= 0
        Layout seed: the room and its furniture.
    arrangement : int >= 0
        Which alternative arrangement of the objects (same furniture for every value).

    Returns
    -------
    Scene
        Validated (:func:`sim_bridge.scene_format.validate_scene`); the same arguments
        always give the same scene.

    Raises
    ------
    ValueError
        On an unknown room type or a negative or non-integer seed or arrangement.
    GenerationError
        If no valid layout is found (not observed for seeds 0-199).
    """
    if room_type not in ROOM_TYPES:
        raise ValueError(f'room_type: expected one of {", ".join(ROOM_TYPES)}, got {room_type!r}')
    for name, value in (('seed', seed), ('arrangement', arrangement)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f'{name}: expected an integer >= 0, got {value!r}')
    seed, arrangement = int(seed), int(arrangement)
    type_index = ROOM_TYPES.index(room_type)
    layout_rng = np.random.default_rng(np.random.SeedSequence([type_index, seed]))
    layout, arrange = _LAYOUTS[room_type]
    for _ in range(_LAYOUT_ATTEMPTS):
        builder = RoomBuilder(_room_shell(room_type, layout_rng), layout_rng)
        if not layout(builder):
            continue
        rng = np.random.default_rng(np.random.SeedSequence([type_index, seed, 1 + arrangement]))
        arrange(builder, rng)
        _clutter(builder, rng)
        scene = builder.scene(scene_id_of(room_type, seed, arrangement), seed, arrangement)
        try:
            return validate_scene(scene)
        except SceneError:   # a rule the builder does not check itself; draw again
            continue
    raise GenerationError(f'no valid {room_type} layout for seed {seed} in '
                          f'{_LAYOUT_ATTEMPTS} attempts')


# ---------------------------------------------------------------------------- the shell

def _room_shell(room_type, rng) -> Room:
    (x0, x1), (y0, y1) = _ROOM_SIZES[room_type]
    sx, sy = round(rng.uniform(x0, x1), 2), round(rng.uniform(y0, y1), 2)
    outline = [(0.0, 0.0), (sx, 0.0), (sx, sy), (0.0, sy)]
    if rng.uniform() < _L_SHAPE_PROBABILITY and min(sx, sy) > 3.2:
        # Cut a rectangle off one corner: an L-shaped room.
        cx, cy = round(rng.uniform(0.25, 0.4) * sx, 2), round(rng.uniform(0.25, 0.4) * sy, 2)
        corner = int(rng.integers(4))
        full = outline
        px, py = full[corner]
        dx = cx if px == 0.0 else -cx
        dy = cy if py == 0.0 else -cy
        # Replace the corner by three vertices, keeping counter-clockwise order.
        before, after = (px, py + dy), (px + dx, py)
        if corner in (0, 2):
            new = [before, (px + dx, py + dy), after]
        else:
            new = [after, (px + dx, py + dy), before]
        outline = full[:corner] + new + full[corner + 1:]
    height = round(rng.uniform(2.5, 2.9), 2)
    room = Room(room_type, tuple(outline), height)
    segs = [(outline[i], outline[(i + 1) % len(outline)]) for i in range(len(outline))]
    long_walls = [i for i, s in enumerate(segs) if math.dist(*s) >= 1.3]
    wall = int(long_walls[rng.integers(len(long_walls))])
    length = math.dist(*segs[wall])
    width = round(rng.uniform(0.8, 0.95), 2)
    offset = round(rng.uniform(0.1 + width / 2.0, length - 0.1 - width / 2.0), 2)
    return Room(room_type, room.outline, height, (Door(wall, offset, width, 2.05),))


# ---------------------------------------------------------------------------- shared pieces

def _desk_with_chair(b: RoomBuilder, clear=1.1):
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
        if b.collides(tower) or not _inside_top(tower, desk):
            b.remove_last_furniture()
    return desk


def _inside_top(item, desk) -> bool:
    top = desk.part_boxes()[0].corners_xy()
    return bool(points_in_polygon(rectangle_corners(item.position[:2], item.size[:2], item.yaw),
                                  top).all())


def _shelf(b: RoomBuilder, max_height=2.0):
    u = b.rng.uniform
    height = u(0.8, max_height)
    levels = max(2, int(round(height / 0.36)))
    shelf = b.place_against_wall('shelf', fm.shelf(u(0.28, 0.4), u(0.6, 1.2), height, levels),
                                 clear=0.8)
    if shelf is not None:
        b.add_site(np.asarray(shelf.position[:2]) + shelf.facing() * (shelf.size[0] / 2.0 + 0.4),
                   shelf.yaw + math.pi, 'standing', shelf, edge=0.4)
    return shelf


def _sites_of(b, item):
    return [s for s in b.sites if s.furniture == item.id]


def _desk_objects(b, rng, desk, site, primary=None):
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


def _shelf_objects(b, rng, shelf, categories=('book', 'book', 'book', 'decoration')):
    """Stored things on a shelf: rows of upright books, a few other objects."""
    for surface in b.surfaces(shelf):
        if rng.uniform() < 0.25:
            continue   # an empty board
        category = categories[int(rng.integers(len(categories)))]
        if category == 'book':
            _book_row(b, rng, shelf, surface)
        else:
            b.place_object(rng, category, surface, on_surface(surface, rng),
                           fixed(shelf.yaw, math.radians(10), rng))


def _book_row(b, rng, shelf, surface):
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


def _floor_spot_near(b, rng, xy, radius):
    """Sampler of floor points within ``radius`` metres of ``xy``."""
    def sample():
        a, r = rng.uniform(-math.pi, math.pi), radius * math.sqrt(rng.uniform())
        return np.asarray(xy) + r * np.array([math.cos(a), math.sin(a)])
    return sample


def _corner_spots(b, rng):
    """Sampler of floor points near a room corner."""
    outline = b.outline

    def sample():
        corner = outline[int(rng.integers(len(outline)))]
        inward = np.sign(outline.mean(axis=0) - corner)
        return corner + inward * rng.uniform(0.2, 0.5, size=2)
    return sample


def _clutter(b, rng):
    """A few things left where they do not belong: some realistic mess."""
    n = int(rng.integers(0, 4))
    surfaces = [s for f in b.furniture for s in b.surfaces(f)] + [b.floor()]
    for _ in range(n):
        category = ('paper', 'book', 'dishware', 'pen', 'phone', 'shoe')[int(rng.integers(6))]
        if category == 'shoe':
            surface = b.floor()
        else:
            surface = surfaces[int(rng.integers(len(surfaces)))]
        sampler = (_floor_spot_near(b, rng, b.outline.mean(axis=0), 2.5) if surface.item is None
                   else on_surface(surface, rng))
        b.place_object(rng, category, surface, sampler, any_yaw(rng), avoid_clears=True)


# ---------------------------------------------------------------------------- office

def _office_layout(b: RoomBuilder) -> bool:
    area = polygon_signed_area(b.outline)
    n_desks = 1 if area < 10 else int(b.rng.integers(1, 3)) if area < 16 else int(b.rng.integers(2, 4))
    desks = []
    for _ in range(n_desks):
        desk = _desk_with_chair(b)
        if desk is None:
            break
        desks.append(desk)
    if not desks:
        return False
    for _ in range(int(b.rng.integers(1, 3))):
        _shelf(b)
    if b.rng.uniform() < 0.6:
        cab = b.place_against_wall('cabinet', fm.cabinet_block(0.5, b.rng.uniform(0.6, 1.0), 0.7),
                                   clear=0.7)
        if cab is not None:
            b.add_site(np.asarray(cab.position[:2]) + cab.facing() * 0.6, cab.yaw + math.pi,
                       'standing', cab, edge=0.35)
            printer = b.add_furniture('printer', fm.printer(), cab.position[:2],
                                      cab.yaw + b.rng.normal(0, math.radians(5)),
                                      z=cab.size[2], support=cab.id)
            if not _inside_top(printer, cab):
                b.remove_last_furniture()
    return True


def _office_arrange(b: RoomBuilder, rng):
    for f in b.furniture:
        if f.category == 'desk':
            for site in _sites_of(b, f):
                _desk_objects(b, rng, f, site)
        elif f.category == 'shelf':
            _shelf_objects(b, rng, f, ('book', 'book', 'book', 'decoration', 'paper'))
        elif f.category == 'cabinet':
            top = b.surfaces(f)[-1]
            for category in ('paper', 'book', 'decoration'):
                if rng.uniform() < 0.4:
                    b.place_object(rng, category, top, on_surface(top, rng),
                                   fixed(f.yaw, math.radians(20), rng))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'floor_light', b.floor(), _corner_spots(b, rng), any_yaw(rng),
                       avoid_clears=True)
    if rng.uniform() < 0.25:
        b.place_object(rng, 'clean_tool', b.floor(), _corner_spots(b, rng), any_yaw(rng),
                       variant='floor', avoid_clears=True)


# ---------------------------------------------------------------------------- kitchen

def _kitchen_layout(b: RoomBuilder) -> bool:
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
        _dining_table(b, chairs=(2, 5))
    if u() < 0.5:
        _shelf(b, max_height=1.9)
    return True


def _dining_table(b: RoomBuilder, chairs=(2, 5)):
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


def _kitchen_arrange(b: RoomBuilder, rng):
    n = math.radians
    for f in b.furniture:
        if f.category == 'counter':
            top = b.surfaces(f)[-1]
            sites = _sites_of(b, f)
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
            for site in _sites_of(b, f):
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
                    b.place_object(rng, category, top, _floor_spot_near(b, rng, centre, 0.2),
                                   any_yaw(rng))
        elif f.category == 'shelf':
            _shelf_objects(b, rng, f, ('dishware', 'food', 'book', 'decoration'))
    if rng.uniform() < 0.5:
        b.place_object(rng, 'clean_tool', b.floor(), _corner_spots(b, rng), any_yaw(rng),
                       variant='floor', avoid_clears=True)


# ---------------------------------------------------------------------------- living room

def _living_layout(b: RoomBuilder) -> bool:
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
        _shelf(b)
    return True


def _living_arrange(b: RoomBuilder, rng):
    n = math.radians
    sofa = next(f for f in b.furniture if f.category == 'sofa')
    stand = next(f for f in b.furniture if f.category == 'tv_stand')
    seats = _sites_of(b, stand)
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
        b.place_object(rng, 'floor_light', b.floor(), _floor_spot_near(b, rng, spot, 0.15),
                       any_yaw(rng))
    for f in b.furniture:
        if f.category == 'shelf':
            _shelf_objects(b, rng, f, ('book', 'book', 'decoration', 'dishware'))
        elif f.category == 'armchair' and rng.uniform() < 0.4:
            seat = b.surfaces(f)[-1]
            b.place_object(rng, 'cushion', seat, on_surface(seat, rng, margin=0.1),
                           fixed(f.yaw, n(10), rng))
    _shoes_by_door(b, rng, 0.5)


def _shoes_by_door(b, rng, p):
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
            b.place_object(rng, 'shoe', b.floor(), _floor_spot_near(b, rng, spot, 0.2),
                           fixed(math.atan2(inward[1], inward[0]) + math.pi, math.radians(25), rng),
                           avoid_clears=False)


# ---------------------------------------------------------------------------- bedroom

def _bedroom_layout(b: RoomBuilder) -> bool:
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
        _desk_with_chair(b, clear=1.0)
    if u() < 0.6:
        _shelf(b)
    return True


def _bedroom_arrange(b: RoomBuilder, rng):
    n = math.radians
    bed = next(f for f in b.furniture if f.category == 'bed')
    bed_sites = _sites_of(b, bed)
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
            site = _sites_of(b, f)[0]
            for category, p in (('desk_light', 0.7), ('phone', 0.5), ('book', 0.45),
                                ('dishware', 0.35), ('decoration', 0.3), ('remote_control', 0.1)):
                if rng.uniform() < p:
                    b.place_object(rng, category, top, on_surface(top, rng, margin=0.04),
                                   face(site.xy, n(30), rng),
                                   variant='mug' if category == 'dishware' else '')
        elif f.category == 'desk':
            for site in _sites_of(b, f):
                _desk_objects(b, rng, f, site, primary='laptop' if rng.uniform() < 0.6 else 'monitor')
        elif f.category == 'shelf':
            _shelf_objects(b, rng, f, ('book', 'book', 'decoration', 'cushion'))
    if rng.uniform() < 0.3:
        b.place_object(rng, 'floor_light', b.floor(), _corner_spots(b, rng), any_yaw(rng),
                       avoid_clears=True)
    _shoes_by_door(b, rng, 0.3)


_LAYOUTS = {'office': (_office_layout, _office_arrange),
            'kitchen': (_kitchen_layout, _kitchen_arrange),
            'living_room': (_living_layout, _living_arrange),
            'bedroom': (_bedroom_layout, _bedroom_arrange)}


