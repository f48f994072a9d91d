"""Adapter from sim_bridge scene files (format v1, docs/scene_format.md) to :mod:`scene_data`.

Only what a scene file holds is read: the room outline and height, every
furniture part as a labelled box (cylinders as their bounding box) and the
objects' categories, positions (bottom centre) and yaws.  Objects whose class
is not one of the arrangement categories (clutter such as ``paper``) are left
out of the arrangement.  Several files of one room (same type and layout seed,
different arrangement index) become one :class:`LabelledRoom` with several
arrangements, like the three to five labellers per room of Sec. 5.2.
"""

from __future__ import annotations

import json
from collections import OrderedDict
from pathlib import Path

import numpy as np

from .scene_data import Arrangement, LabelledRoom, Room, SceneParts

SCENE_FORMAT_NAME = 'hallucinated-humans-scene'

#: The 19 object categories of the arrangement data set (Sec. 5.2).
ARRANGEMENT_CATEGORIES = (
    'book', 'clean_tool', 'laptop', 'monitor', 'keyboard', 'mouse', 'pen', 'decoration',
    'dishware', 'pan', 'cushion', 'tv', 'desk_light', 'floor_light', 'utensil', 'food',
    'shoe', 'remote_control', 'phone')


def _field(data, key, where):
    """``data[key]``, or a ValueError naming the missing field and where it is missing."""
    if not isinstance(data, dict):
        raise ValueError(f'{where}: expected an object, got {type(data).__name__}')
    if key not in data:
        raise ValueError(f'{where}: missing field {key!r}')
    return data[key]


def _numbers(value, shape, where, units='metres'):
    """A float64 array of ``shape`` (None: any length) from a scene field, or a ValueError."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or (shape is not None and arr.shape != shape):
        raise ValueError(f'{where}: expected {"a number" if shape == () else "numbers"} of shape '
                         f'{shape} ({units}), got {value!r:.80}')
    return arr


def _item_boxes(item, where):
    yaw = float(_numbers(_field(item, 'yaw', where), (), f'{where}.yaw', 'radians'))
    c, s = np.cos(yaw), np.sin(yaw)
    pos = _numbers(_field(item, 'position', where), (3,), f'{where}.position')
    labels, centers, sizes = [], [], []
    parts = _field(item, 'parts', where)
    if not isinstance(parts, list):
        raise ValueError(f'{where}.parts: expected a list, got {type(parts).__name__}')
    for k, part in enumerate(parts):
        off = _numbers(_field(part, 'offset', f'{where}.parts[{k}]'), (3,),
                       f'{where}.parts[{k}].offset')
        centers.append([pos[0] + c * off[0] - s * off[1], pos[1] + s * off[0] + c * off[1],
                        pos[2] + off[2]])
        sizes.append(_numbers(_field(part, 'size', f'{where}.parts[{k}]'), (3,),
                              f'{where}.parts[{k}].size'))
        labels.append(str(_field(part, 'label', f'{where}.parts[{k}]')))
    return labels, centers, sizes, [yaw] * len(labels)


def scene_dict_to_room(data, categories=ARRANGEMENT_CATEGORIES):
    """Convert one scene (the dict of a scene JSON file) to a Room and its Arrangement.

    Parameters
    ----------
    data : dict
        A parsed sim_bridge scene file.
    categories : sequence of str
        Object classes kept in the arrangement.

    Returns
    -------
    room : Room
    arrangement : Arrangement

    Raises
    ------
    ValueError
        Naming the missing or malformed field (``furniture[2].position``, ``room.outline``)
        or, from :class:`Room`, what is wrong with the room.
    """
    if not isinstance(data, dict) or data.get('format') != SCENE_FORMAT_NAME:
        raise ValueError(f'data: expected a {SCENE_FORMAT_NAME!r} scene dict')
    labels, centers, sizes, yaws = [], [], [], []
    furniture, objects = _field(data, 'furniture', 'scene'), _field(data, 'objects', 'scene')
    for name, items in (('furniture', furniture), ('objects', objects)):
        if not isinstance(items, list):
            raise ValueError(f'scene.{name}: expected a list, got {type(items).__name__}')
    for k, item in enumerate(furniture):
        for acc, new in zip((labels, centers, sizes, yaws), _item_boxes(item, f'furniture[{k}]')):
            acc.extend(new)
    room_data = _field(data, 'room', 'scene')
    outline = _numbers(_field(room_data, 'outline', 'room'), None, 'room.outline')
    if outline.ndim != 2 or outline.shape[1] != 2 or len(outline) < 3:
        raise ValueError(f'room.outline: expected at least 3 [x, y] corners (metres), got '
                         f'shape {outline.shape}')
    extent = np.stack([outline.min(axis=0), outline.max(axis=0)])
    room_type = str(_field(room_data, 'type', 'room'))
    name = f"{room_type}_seed{data.get('layout_seed', 0)}"
    room = Room(name, room_type, extent,
                SceneParts(labels, np.reshape(centers, (-1, 3)), np.reshape(sizes, (-1, 3)),
                           np.asarray(yaws, dtype=np.float64)),
                height=float(_numbers(_field(room_data, 'height', 'room'), (), 'room.height')),
                outline=outline)
    objs = [(k, o) for k, o in enumerate(objects)
            if _field(o, 'category', f'objects[{k}]') in categories]
    arrangement = Arrangement(
        [o['category'] for _, o in objs],
        np.reshape([_numbers(_field(o, 'position', f'objects[{k}]'), (3,),
                             f'objects[{k}].position') for k, o in objs], (-1, 3)),
        np.array([_numbers(_field(o, 'yaw', f'objects[{k}]'), (), f'objects[{k}].yaw',
                           'radians') for k, o in objs], dtype=np.float64))
    return room, arrangement


def group_scenes(scene_dicts, categories=ARRANGEMENT_CATEGORIES):
    """Group scene dicts by room (type and layout seed) into LabelledRooms, in input order."""
    rooms = OrderedDict()
    for data in scene_dicts:
        room, arrangement = scene_dict_to_room(data, categories)
        key = room.name
        if key not in rooms:
            rooms[key] = (room, [])
        rooms[key][1].append(arrangement)
    return [LabelledRoom(room, tuple(arrs)) for room, arrs in rooms.values()]


def load_scene_files(paths, categories=ARRANGEMENT_CATEGORIES):
    """Read scene JSON files and group them into LabelledRooms."""
    return group_scenes([json.loads(Path(p).read_text()) for p in sorted(map(str, paths))],
                        categories)


def generate_labelled_rooms(room_counts=(('office', 7), ('kitchen', 7), ('living_room', 6)),
                            n_arrangements=4, first_seed=0, categories=ARRANGEMENT_CATEGORIES):
    """Generate rooms with the sim_bridge generator (its public API only) and convert them.

    Parameters
    ----------
    room_counts : sequence of (room type, number of rooms)
        The thesis had 7 offices, 7 kitchens and 6 living rooms (Sec. 5.2).
    n_arrangements : int
        Arrangements per room (the thesis had three to five labellers per room).
    first_seed : int
        Layout seeds ``first_seed, first_seed + 1, ...`` are used for every type.

    Returns
    -------
    list of LabelledRoom
    """
    from sim_bridge.room_generator import generate_room  # the generator is a sibling package
    from sim_bridge.scene_format import scene_to_dict

    scenes = [scene_to_dict(generate_room(room_type, first_seed + k, a))
              for room_type, count in room_counts for k in range(count)
              for a in range(n_arrangements)]
    return group_scenes(scenes, categories)


def segments_to_room(labels, centers, sizes, rotations, categories=ARRANGEMENT_CATEGORIES,
                     name='segments', room_type='', height=None):
    """A Room and its objects from labelled segments with oriented bounding boxes.

    Each segment becomes an upright box: its yaw is that of the first bounding
    box axis projected on the floor, its extents those of the oriented box seen
    in that yawed frame.  Segments of an arrangement category are the objects
    already in the room; all others are scene parts.  The floor extent is that
    of the ``floor`` segments, or of all segments if none is labelled floor.

    Parameters
    ----------
    labels : sequence of str, length s
    centers : (s, 3) float64, metres
    sizes : (s, 3) float64, metres, full edge lengths along the box axes
    rotations : (s, 3, 3) float64, box axes as columns
    height : float, optional
        Ceiling height (metres); default the highest segment top, at least 2.2 m.

    Returns
    -------
    room : Room
    existing : Arrangement
    """
    labels = [str(s) for s in labels]
    n = len(labels)
    centers = np.asarray(centers, dtype=np.float64).reshape(n, 3)
    sizes = np.asarray(sizes, dtype=np.float64).reshape(n, 3)
    rotations = np.asarray(rotations, dtype=np.float64).reshape(n, 3, 3)
    if n == 0:
        raise ValueError('labels: expected at least one labelled segment (empty scene)')
    axis = rotations[:, :2, 0]
    yaws = np.arctan2(axis[:, 1], axis[:, 0])
    c, s = np.cos(yaws), np.sin(yaws)
    to_yawed = np.zeros((n, 3, 3))
    to_yawed[:, 0, 0], to_yawed[:, 0, 1], to_yawed[:, 1, 0], to_yawed[:, 1, 1] = c, s, -s, c
    to_yawed[:, 2, 2] = 1.0
    extents = np.einsum('nij,nj->ni', np.abs(to_yawed @ rotations), sizes)
    extents = np.maximum(extents, 0.01)
    is_obj = np.array([lab in categories for lab in labels], dtype=bool)
    floor = np.array([lab == 'floor' for lab in labels], dtype=bool)
    ref = floor if floor.any() else np.ones(n, dtype=bool)
    # half extents of each box's axis-aligned footprint
    reach = 0.5 * np.stack([np.abs(c) * extents[:, 0] + np.abs(s) * extents[:, 1],
                            np.abs(s) * extents[:, 0] + np.abs(c) * extents[:, 1]], -1)
    lo = (centers[ref, :2] - reach[ref]).min(axis=0)
    hi = (centers[ref, :2] + reach[ref]).max(axis=0)
    top = centers[:, 2] + 0.5 * extents[:, 2]
    keep = ~is_obj & ~floor
    ceiling = float(height) if height is not None else max(2.2, float(top.max()) + 0.05)
    room = Room(name, room_type, np.stack([lo, hi]),
                SceneParts([lab for lab, k in zip(labels, keep) if k], centers[keep],
                           extents[keep], yaws[keep]), height=ceiling)
    base = centers[is_obj].copy()
    base[:, 2] -= 0.5 * extents[is_obj, 2]
    existing = Arrangement([lab for lab, k in zip(labels, is_obj) if k], base, yaws[is_obj])
    return room, existing
