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


def _item_boxes(item):
    yaw = float(item['yaw'])
    c, s = np.cos(yaw), np.sin(yaw)
    pos = np.asarray(item['position'], dtype=np.float64)
    labels, centers, sizes = [], [], []
    for part in item['parts']:
        off = np.asarray(part['offset'], dtype=np.float64)
        centers.append([pos[0] + c * off[0] - s * off[1], pos[1] + s * off[0] + c * off[1],
                        pos[2] + off[2]])
        sizes.append(part['size'])
        labels.append(part['label'])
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
    """
    if not isinstance(data, dict) or data.get('format') != SCENE_FORMAT_NAME:
        raise ValueError(f'data: expected a {SCENE_FORMAT_NAME!r} scene dict')
    labels, centers, sizes, yaws = [], [], [], []
    for item in data['furniture']:
        for acc, new in zip((labels, centers, sizes, yaws), _item_boxes(item)):
            acc.extend(new)
    outline = np.asarray(data['room']['outline'], dtype=np.float64)
    extent = np.stack([outline.min(axis=0), outline.max(axis=0)])
    name = f"{data['room']['type']}_seed{data.get('layout_seed', 0)}"
    room = Room(name, data['room']['type'], extent,
                SceneParts(labels, np.reshape(centers, (-1, 3)), np.reshape(sizes, (-1, 3)),
                           np.asarray(yaws, dtype=np.float64)),
                height=float(data['room']['height']), outline=outline)
    objs = [o for o in data['objects'] if o['category'] in categories]
    arrangement = Arrangement([o['category'] for o in objs],
                              np.reshape([o['position'] for o in objs], (-1, 3)),
                              np.array([o['yaw'] for o in objs], dtype=np.float64))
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
