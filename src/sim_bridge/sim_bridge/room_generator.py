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

from sim_bridge.room_builder import RoomBuilder
from sim_bridge.rooms import bedroom, kitchen, living_room, office
from sim_bridge.rooms.common import clutter
from sim_bridge.scene_format import ROOM_TYPES, Door, Room, Scene, SceneError, validate_scene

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
        clutter(builder, rng)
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


_LAYOUTS = {'office': (office.layout, office.arrange),
            'kitchen': (kitchen.layout, kitchen.arrange),
            'living_room': (living_room.layout, living_room.arrange),
            'bedroom': (bedroom.layout, bedroom.arrange)}
