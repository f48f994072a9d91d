"""The scene description format (version 1): dataclasses, JSON load/save and validation.

A scene is a room (type, floor outline, height, doors), its furniture and the objects
arranged in it. Every item is a set of upright boxes or cylinders ("parts"), each with
its own label, so that a point's ground truth is one of the Cornell RGB-D classes of
thesis Sec. 5.1 (wall, floor, tableTop, ..., laptop) or, for the arrangement objects of
Sec. 5.2 that have no Cornell class (mouse, pen, ...), the object's category.

Conventions (documented in docs/scene_format.md):

* world frame: z up, metres, radians; the floor is z = 0;
* an item's frame has its origin at the centre of the bottom of its bounding box, x
  pointing to the item's front (the side a person uses: a desk's knee space, a chair's
  seat edge, a monitor's screen) and z up; ``yaw`` turns it about world z;
* a part's ``offset`` is the centre of the part in the item frame, ``size`` its full
  extents (a cylinder's diameter is ``size[0]`` and equals ``size[1]``).

The format holds only what a sensor or a person labelling the room could see. Where the
generator imagined people sitting or standing is not part of it.

Examples
--------
>>> scene = load_scene('office_seed0_arr0.json')          # doctest: +SKIP
>>> save_scene(scene, 'copy.json'); load_scene('copy.json') == scene   # doctest: +SKIP
True
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim_bridge.geometry import (UprightBox, boxes_overlap_depth, points_in_polygon,
                                 polygon_signed_area, rectangle_inside_polygon, rotation_z)

#: Name written in every scene file, to recognise the format.
SCENE_FORMAT_NAME = 'hallucinated-humans-scene'
#: Current version of the format; files of another version are refused.
SCENE_FORMAT_VERSION = 1

ROOM_TYPES = ('office', 'kitchen', 'living_room', 'bedroom')

#: Object labels of the Cornell RGB-D scenes (thesis Sec. 5.1).
CORNELL_PART_LABELS = (
    'wall', 'floor', 'tableTop', 'tableLeg', 'tableDrawer', 'chairBackRest', 'chairBase',
    'chairBack', 'sofaBase', 'sofaArm', 'sofaBackRest', 'bed', 'bedSide', 'quilt', 'pillow',
    'shelfRack', 'monitor', 'keyboard', 'cpuTop', 'cpuFront', 'cpuSide', 'printerFront',
    'printerSide', 'book', 'paper', 'laptop')

#: The 19 object categories of the arrangement data set (thesis Sec. 5.2).
ARRANGEMENT_CATEGORIES = (
    'book', 'clean_tool', 'laptop', 'monitor', 'keyboard', 'mouse', 'pen', 'decoration',
    'dishware', 'pan', 'cushion', 'tv', 'desk_light', 'floor_light', 'utensil', 'food',
    'shoe', 'remote_control', 'phone')

#: Objects that are clutter, not one of the arrangement categories.
CLUTTER_CLASSES = ('paper',)

OBJECT_CLASSES = ARRANGEMENT_CATEGORIES + CLUTTER_CLASSES

#: Furniture and equipment that stands in the room and supports objects.
FURNITURE_CLASSES = (
    'desk', 'chair', 'armchair', 'sofa', 'bed', 'shelf', 'counter', 'dining_table',
    'coffee_table', 'tv_stand', 'nightstand', 'cabinet', 'cpu', 'printer')

#: Every part label: the Cornell classes, then the arrangement categories without one.
PART_LABELS = CORNELL_PART_LABELS + tuple(
    c for c in ARRANGEMENT_CATEGORIES if c not in CORNELL_PART_LABELS)

PART_SHAPES = ('box', 'cylinder')

#: Most furniture and objects of a scene: the overlap check compares every pair of parts
#: (500 objects took 78 s to check); generated rooms have 15-40.
MAX_SCENE_ITEMS = 200
#: Largest scene file read, bytes (generated scenes are 10-40 kB).
MAX_SCENE_FILE_BYTES = 16 * 1024 * 1024

#: An object rests on its support when its bottom is this close to the support's top, metres.
SUPPORT_TOLERANCE_M = 0.01
#: Parts of different items may touch; they interpenetrate beyond this depth, metres.
OVERLAP_TOLERANCE_M = 0.002


class SceneError(ValueError):
    """A scene file or description is malformed or physically impossible.

    The message starts with the path of the offending field, e.g.
    ``objects[3].category: unknown class 'vase'``.
    """


@dataclass(frozen=True)
class Part:
    """One labelled solid of an item.

    Attributes
    ----------
    label : str
        One of :data:`PART_LABELS`.
    shape : str
        ``'box'`` or ``'cylinder'`` (upright, axis along z).
    size : (3,) float, metres
        Full extents in the item frame; a cylinder has ``size[0] == size[1]`` (diameter).
    offset : (3,) float, metres
        Centre of the part in the item frame.
    """

    label: str
    shape: str
    size: tuple
    offset: tuple


@dataclass(frozen=True)
class Item:
    """A piece of furniture or an object.

    Attributes
    ----------
    id : str
        Unique within the scene, e.g. ``'desk_0'``, ``'monitor_2'``.
    category : str
        One of :data:`FURNITURE_CLASSES` (furniture) or :data:`OBJECT_CLASSES` (objects).
    position : (3,) float, metres
        World position of the item frame's origin (bottom centre of its bounding box).
    yaw : float, radians
        Direction the item's front faces, about world z.
    size : (3,) float, metres
        Extents of its bounding box in the item frame.
    parts : tuple of Part
    support : str
        ``'floor'`` or the id of the item it stands on.
    """

    id: str
    category: str
    position: tuple
    yaw: float
    size: tuple
    parts: tuple
    support: str = 'floor'

    def part_boxes(self) -> list:
        """World-frame :class:`UprightBox` of each part (cylinders as their bounding box)."""
        rot = rotation_z(self.yaw)
        boxes = []
        for part in self.parts:
            xy = rot @ np.asarray(part.offset[:2], dtype=float) + np.asarray(self.position[:2])
            centre = (float(xy[0]), float(xy[1]), self.position[2] + part.offset[2])
            boxes.append(UprightBox(centre, tuple(part.size), self.yaw))
        return boxes

    def facing(self) -> np.ndarray:
        """(2,) unit vector the item's front faces, world frame."""
        return np.array([math.cos(self.yaw), math.sin(self.yaw)])


@dataclass(frozen=True)
class Door:
    """A doorway in a wall.

    Attributes
    ----------
    wall : int
        Index of the outline edge from vertex ``wall`` to vertex ``wall + 1``.
    offset : float, metres
        Distance from the edge's first vertex to the door's centre.
    width : float, metres
    height : float, metres
    """

    wall: int
    offset: float
    width: float
    height: float = 2.0


@dataclass(frozen=True)
class Room:
    """The room's shell.

    Attributes
    ----------
    type : str
        One of :data:`ROOM_TYPES`.
    outline : tuple of (x, y), metres
        Floor polygon, counter-clockwise, every edge parallel to x or y (rectangles and
        L shapes). Walls stand on its edges, outside it.
    height : float, metres
        Ceiling height.
    doors : tuple of Door
    """

    type: str
    outline: tuple
    height: float
    doors: tuple = ()

    def extent(self) -> tuple:
        """((xmin, ymin), (xmax, ymax)) of the outline, metres."""
        v = np.asarray(self.outline, dtype=float)
        return tuple(v.min(axis=0).tolist()), tuple(v.max(axis=0).tolist())

    def contains(self, points_xy) -> np.ndarray:
        """(n,) bool: which floor points (metres) lie inside the outline."""
        return points_in_polygon(points_xy, np.asarray(self.outline, dtype=float))


@dataclass(frozen=True)
class Scene:
    """A room, its furniture and one arrangement of objects.

    Attributes
    ----------
    scene_id : str
        E.g. ``'office_seed3_arr1'``.
    room : Room
    furniture : tuple of Item
    objects : tuple of Item
    layout_seed : int
        Seed of the room and its furniture.
    arrangement : int
        Which of the room's alternative object arrangements this is.
    appearance_seed : int
        Seed of the colours the world builder gives each part.
    version : int
        Format version, :data:`SCENE_FORMAT_VERSION`.
    """

    scene_id: str
    room: Room
    furniture: tuple = ()
    objects: tuple = ()
    layout_seed: int = 0
    arrangement: int = 0
    appearance_seed: int = 0
    version: int = field(default=SCENE_FORMAT_VERSION)

    @property
    def items(self) -> tuple:
        """Furniture then objects."""
        return tuple(self.furniture) + tuple(self.objects)

    def item(self, item_id: str) -> Item:
        """The item with this id (KeyError if absent)."""
        for it in self.items:
            if it.id == item_id:
                return it
        raise KeyError(item_id)


# ---------------------------------------------------------------------------- to and from dicts

def _vec(value, path, n=3):
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise SceneError(f'{path}: expected a list of {n} numbers (metres), got {value!r}')
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SceneError(f'{path}: expected {n} finite numbers (metres), got {value!r}')
        out.append(float(v))
    return tuple(out)


def _num(value, path, what='a finite number'):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SceneError(f'{path}: expected {what}, got {value!r}')
    return float(value)


def _int(value, path):
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(f'{path}: expected an integer, got {value!r}')
    return int(value)


def _str(value, path):
    if not isinstance(value, str) or not value:
        raise SceneError(f'{path}: expected a non-empty string, got {value!r}')
    return value


def _obj(value, path, required, optional=()):
    if not isinstance(value, dict):
        raise SceneError(f'{path}: expected an object, got {type(value).__name__}')
    missing = [k for k in required if k not in value]
    if missing:
        raise SceneError(f'{path}: missing field(s) {", ".join(missing)}')
    unknown = sorted(set(value) - set(required) - set(optional))
    if unknown:
        raise SceneError(f'{path}: unknown field(s) {", ".join(unknown)}')
    return value


def _list(value, path):
    if not isinstance(value, list):
        raise SceneError(f'{path}: expected a list, got {type(value).__name__}')
    return value


def _part_to_dict(p: Part) -> dict:
    return {'label': p.label, 'shape': p.shape, 'size': list(p.size), 'offset': list(p.offset)}


def _item_to_dict(it: Item) -> dict:
    return {'id': it.id, 'category': it.category, 'position': list(it.position), 'yaw': it.yaw,
            'size': list(it.size), 'support': it.support,
            'parts': [_part_to_dict(p) for p in it.parts]}


def scene_to_dict(scene: Scene) -> dict:
    """Plain JSON-ready dict of a scene (lists, floats, ints, strings)."""
    room = scene.room
    return {
        'format': SCENE_FORMAT_NAME,
        'version': scene.version,
        'scene_id': scene.scene_id,
        'layout_seed': scene.layout_seed,
        'arrangement': scene.arrangement,
        'appearance_seed': scene.appearance_seed,
        'room': {'type': room.type, 'outline': [list(v) for v in room.outline],
                 'height': room.height,
                 'doors': [{'wall': d.wall, 'offset': d.offset, 'width': d.width,
                            'height': d.height} for d in room.doors]},
        'furniture': [_item_to_dict(it) for it in scene.furniture],
        'objects': [_item_to_dict(it) for it in scene.objects],
    }


def _part_from_dict(d, path) -> Part:
    _obj(d, path, ('label', 'shape', 'size', 'offset'))
    label = _str(d['label'], f'{path}.label')
    if label not in PART_LABELS:
        raise SceneError(f'{path}.label: unknown part label {label!r}; expected one of '
                         f'{", ".join(PART_LABELS)}')
    shape = _str(d['shape'], f'{path}.shape')
    if shape not in PART_SHAPES:
        raise SceneError(f'{path}.shape: expected one of {PART_SHAPES}, got {shape!r}')
    return Part(label, shape, _vec(d['size'], f'{path}.size'), _vec(d['offset'], f'{path}.offset'))


def _item_from_dict(d, path, classes, kind) -> Item:
    _obj(d, path, ('id', 'category', 'position', 'yaw', 'size', 'parts'), ('support',))
    category = _str(d['category'], f'{path}.category')
    if category not in classes:
        raise SceneError(f'{path}.category: unknown {kind} class {category!r}; expected one of '
                         f'{", ".join(classes)}')
    parts = tuple(_part_from_dict(p, f'{path}.parts[{i}]')
                  for i, p in enumerate(_list(d['parts'], f'{path}.parts')))
    return Item(_str(d['id'], f'{path}.id'), category, _vec(d['position'], f'{path}.position'),
                _num(d['yaw'], f'{path}.yaw', 'a finite angle (radians)'),
                _vec(d['size'], f'{path}.size'), parts,
                _str(d.get('support', 'floor'), f'{path}.support'))


def item_from_dict(d, kind='object') -> Item:
    """Build one :class:`Item` from a dict of the scene format.

    Parameters
    ----------
    d : dict
        An entry of ``objects`` (``kind='object'``) or ``furniture`` (``kind='furniture'``).

    Raises
    ------
    SceneError
        On missing or unknown fields, wrong types, unknown classes or labels.
    """
    if kind not in ('object', 'furniture'):
        raise ValueError(f"kind: expected 'object' or 'furniture', got {kind!r}")
    classes = OBJECT_CLASSES if kind == 'object' else FURNITURE_CLASSES
    return _item_from_dict(d, 'item', classes, kind)


def scene_from_dict(d) -> Scene:
    """Build a :class:`Scene` from a dict, checking types and vocabulary.

    Raises
    ------
    SceneError
        On a wrong format name or version, missing or unknown fields, wrong types,
        unknown room types, classes or part labels. Geometry is checked by
        :func:`validate_scene`.
    """
    _obj(d, 'scene', ('format', 'version', 'scene_id', 'room', 'furniture', 'objects'),
         ('layout_seed', 'arrangement', 'appearance_seed'))
    if d['format'] != SCENE_FORMAT_NAME:
        raise SceneError(f'scene.format: expected {SCENE_FORMAT_NAME!r}, got {d["format"]!r}')
    version = _int(d['version'], 'scene.version')
    if version != SCENE_FORMAT_VERSION:
        raise SceneError(f'scene.version: this reader handles version {SCENE_FORMAT_VERSION}, '
                         f'the file is version {version}')
    r = _obj(d['room'], 'room', ('type', 'outline', 'height'), ('doors',))
    room_type = _str(r['type'], 'room.type')
    if room_type not in ROOM_TYPES:
        raise SceneError(f'room.type: unknown room type {room_type!r}; expected one of '
                         f'{", ".join(ROOM_TYPES)}')
    outline = tuple(_vec(v, f'room.outline[{i}]', n=2)
                    for i, v in enumerate(_list(r['outline'], 'room.outline')))
    doors = []
    for i, dd in enumerate(_list(r.get('doors', []), 'room.doors')):
        p = f'room.doors[{i}]'
        _obj(dd, p, ('wall', 'offset', 'width'), ('height',))
        doors.append(Door(_int(dd['wall'], f'{p}.wall'), _num(dd['offset'], f'{p}.offset'),
                          _num(dd['width'], f'{p}.width'),
                          _num(dd.get('height', 2.0), f'{p}.height')))
    room = Room(room_type, outline, _num(r['height'], 'room.height', 'a height in metres'),
                tuple(doors))
    furniture = tuple(_item_from_dict(it, f'furniture[{i}]', FURNITURE_CLASSES, 'furniture')
                      for i, it in enumerate(_list(d['furniture'], 'furniture')))
    objects = tuple(_item_from_dict(it, f'objects[{i}]', OBJECT_CLASSES, 'object')
                    for i, it in enumerate(_list(d['objects'], 'objects')))
    return Scene(_str(d['scene_id'], 'scene.scene_id'), room, furniture, objects,
                 _int(d.get('layout_seed', 0), 'scene.layout_seed'),
                 _int(d.get('arrangement', 0), 'scene.arrangement'),
                 _int(d.get('appearance_seed', 0), 'scene.appearance_seed'), version)


def scene_to_json(scene: Scene) -> str:
    """JSON text of a scene (floats written with full round-trip precision)."""
    return json.dumps(scene_to_dict(scene), indent=1, allow_nan=False)


def parse_json(text: str, what: str):
    """Parse JSON text; malformed or absurdly nested text raises SceneError naming ``what``.

    Raises
    ------
    TypeError
        When ``text`` is not a str.
    SceneError
        On malformed JSON (with line and column), nesting deeper than Python's recursion
        limit (a scene is a few levels deep) or text longer than :data:`MAX_SCENE_FILE_BYTES`.
    """
    if not isinstance(text, str):
        raise TypeError(f'text: expected str, got {type(text).__name__}')
    # the bound of a scene file holds for JSON sent in a request too (each character is at
    # least one UTF-8 byte)
    if len(text) > MAX_SCENE_FILE_BYTES:
        raise SceneError(f'{what}: {len(text)} characters of JSON, more than the '
                         f'{MAX_SCENE_FILE_BYTES} bytes accepted for a scene file')
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError(f'{what}: malformed JSON at line {exc.lineno} column {exc.colno}: '
                         f'{exc.msg}') from None
    except RecursionError:
        raise SceneError(f'{what}: JSON nested deeper than any scene file is') from None


def scene_from_json(text: str, validate: bool = True) -> Scene:
    """Parse JSON text into a scene, then (by default) :func:`validate_scene` it.

    Raises
    ------
    SceneError
        On malformed JSON (with line and column) or any error of :func:`scene_from_dict`
        or :func:`validate_scene`.
    """
    scene = scene_from_dict(parse_json(text, 'scene'))
    if validate:
        validate_scene(scene)
    return scene


def save_scene(scene: Scene, path) -> Path:
    """Write a scene as JSON; returns the path."""
    path = Path(path)
    path.write_text(scene_to_json(scene) + '\n', encoding='utf-8')
    return path


def load_scene(path, validate: bool = True) -> Scene:
    """Read and (by default) validate a scene file.

    Raises
    ------
    SceneError
        As :func:`scene_from_json`, with the file name in front; also for a path that is
        not a regular file (a directory, ``/dev/zero``), a file over
        :data:`MAX_SCENE_FILE_BYTES` or one that is not UTF-8 text.
    FileNotFoundError
        When the file does not exist.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        raise SceneError(f'{path}: not a regular file')
    size = path.stat().st_size
    if size > MAX_SCENE_FILE_BYTES:
        raise SceneError(f'{path}: {size} bytes, more than the {MAX_SCENE_FILE_BYTES} '
                         f'accepted for a scene file')
    try:
        text = path.read_text(encoding='utf-8')
    except UnicodeDecodeError as exc:
        raise SceneError(f'{path}: not UTF-8 text ({exc.reason} at byte {exc.start})') from None
    try:
        return scene_from_json(text, validate=validate)
    except SceneError as exc:
        raise SceneError(f'{path.name}: {exc}') from None


# ---------------------------------------------------------------------------- validation

def _check_outline(room: Room):
    v = np.asarray(room.outline, dtype=float)
    if len(v) < 4:
        raise SceneError(f'room.outline: expected at least 4 vertices, got {len(v)}')
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        if not (abs(a[0] - b[0]) < 1e-9) ^ (abs(a[1] - b[1]) < 1e-9):
            raise SceneError(f'room.outline[{i}]: edge {a.tolist()} -> {b.tolist()} is not a '
                             f'non-zero axis-parallel segment')
    if polygon_signed_area(v) <= 0.0:
        raise SceneError('room.outline: vertices must go counter-clockwise (positive area)')
    n = len(v)
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_cross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]):
                raise SceneError(f'room.outline: edges {i} and {j} cross; the outline must '
                                 f'be a simple polygon')
    if not 2.0 <= room.height <= 5.0:
        raise SceneError(f'room.height: expected 2.0-5.0 m, got {room.height}')


def _segments_cross(a, b, c, d) -> bool:
    def orient(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True

    def on_seg(p, q, r):
        return (min(p[0], q[0]) - 1e-12 <= r[0] <= max(p[0], q[0]) + 1e-12
                and min(p[1], q[1]) - 1e-12 <= r[1] <= max(p[1], q[1]) + 1e-12)
    return any(o == 0 and on_seg(p, q, r) for o, p, q, r in
               ((o1, a, b, c), (o2, a, b, d), (o3, c, d, a), (o4, c, d, b)))


def wall_segments(room: Room) -> list:
    """((x0, y0), (x1, y1)) of each outline edge, metres, in outline order."""
    v = [tuple(p) for p in room.outline]
    return [(v[i], v[(i + 1) % len(v)]) for i in range(len(v))]


def _check_item(it: Item, path: str, room: Room):
    if any(s <= 0.0 for s in it.size):
        raise SceneError(f'{path}.size: expected positive extents (metres), got {list(it.size)}')
    if not it.parts:
        raise SceneError(f'{path}.parts: an item needs at least one part')
    for j, p in enumerate(it.parts):
        if any(s <= 0.0 for s in p.size):
            raise SceneError(f'{path}.parts[{j}].size: expected positive extents (metres), '
                             f'got {list(p.size)}')
        if p.shape == 'cylinder' and abs(p.size[0] - p.size[1]) > 1e-9:
            raise SceneError(f'{path}.parts[{j}].size: a cylinder needs size[0] == size[1] '
                             f'(its diameter), got {list(p.size)}')
        for k in range(3):
            lo_part = p.offset[k] - p.size[k] / 2.0
            hi_part = p.offset[k] + p.size[k] / 2.0
            lo_box = -it.size[k] / 2.0 if k < 2 else 0.0
            hi_box = it.size[k] / 2.0 if k < 2 else it.size[2]
            if lo_part < lo_box - 1e-6 or hi_part > hi_box + 1e-6:
                raise SceneError(f'{path}.parts[{j}]: part ({p.label}) sticks out of the '
                                 f'item\'s bounding box along axis {"xyz"[k]}')
    outline = np.asarray(room.outline, dtype=float)
    for j, box in enumerate(it.part_boxes()):
        if not rectangle_inside_polygon(box.corners_xy(), outline, margin=-1e-6):
            raise SceneError(f'{path} ({it.id}): part {j} ({it.parts[j].label}) is outside '
                             f'the room outline')
        if box.z_range[0] < -1e-6 or box.z_range[1] > room.height + 1e-6:
            raise SceneError(f'{path} ({it.id}): part {j} ({it.parts[j].label}) spans z '
                             f'{box.z_range[0]:.3f}-{box.z_range[1]:.3f} m, outside floor to '
                             f'ceiling (0-{room.height} m)')


def support_part(scene: Scene, obj: Item, tolerance: float = SUPPORT_TOLERANCE_M):
    """The part an item rests on.

    Returns
    -------
    (Item or None, int or None)
        The supporting item and the index of its part whose top is within ``tolerance``
        of the item's bottom and whose footprint contains the item's centre;
        ``(None, None)`` for the floor.

    Raises
    ------
    SceneError
        When no such part exists (the item floats or sinks).
    """
    if obj.support == 'floor':
        if abs(obj.position[2]) > tolerance:
            raise SceneError(f'{obj.id}: support is the floor but its bottom is at '
                             f'z = {obj.position[2]:.3f} m')
        return None, None
    try:
        base = scene.item(obj.support)
    except KeyError:
        raise SceneError(f'{obj.id}.support: no item with id {obj.support!r}') from None
    if base.id == obj.id:
        raise SceneError(f'{obj.id}.support: an item cannot support itself')
    centre = np.asarray(obj.position[:2], dtype=float)[None]
    for j, box in enumerate(base.part_boxes()):
        if (abs(box.z_range[1] - obj.position[2]) <= tolerance
                and points_in_polygon(centre, box.corners_xy())[0]):
            return base, j
    raise SceneError(f'{obj.id}: does not rest on {obj.support!r}: no part of it has its top '
                     f'within {tolerance * 100:.0f} cm of z = {obj.position[2]:.3f} m under '
                     f'the item\'s centre')


def find_overlaps(scene: Scene, tolerance: float = OVERLAP_TOLERANCE_M) -> list:
    """Pairs of interpenetrating parts of different items.

    Returns
    -------
    list of (str, int, str, int, float)
        (item id, part index, other item id, part index, depth in metres), for every pair
        deeper than ``tolerance``.
    """
    items = scene.items
    boxes = [it.part_boxes() for it in items]
    # Cheap reject on the bounding circles of the items.
    discs = []
    for it in items:
        r = 0.5 * math.hypot(it.size[0], it.size[1])
        discs.append((np.asarray(it.position[:2]), r, it.position[2], it.position[2] + it.size[2]))
    found = []
    for a in range(len(items)):
        for b in range(a + 1, len(items)):
            ca, ra, za0, za1 = discs[a]
            cb, rb, zb0, zb1 = discs[b]
            if np.linalg.norm(ca - cb) > ra + rb or min(za1, zb1) - max(za0, zb0) <= tolerance:
                continue
            for i, box_a in enumerate(boxes[a]):
                for j, box_b in enumerate(boxes[b]):
                    depth = boxes_overlap_depth(box_a, box_b)
                    if depth > tolerance:
                        found.append((items[a].id, i, items[b].id, j, depth))
    return found


def validate_scene(scene: Scene) -> Scene:
    """Check a scene's geometry and references; return it unchanged when it is valid.

    Checks: format version; at most :data:`MAX_SCENE_ITEMS` items; room type; outline (at least 4 vertices, axis-parallel edges,
    counter-clockwise, simple); ceiling height; doors on existing walls and within them;
    unique ids; known classes and part labels; positive sizes; parts inside their item's
    bounding box; every part inside the room between floor and ceiling; every item resting
    on the floor or on a part of its support to within :data:`SUPPORT_TOLERANCE_M`; no two
    items interpenetrating by more than :data:`OVERLAP_TOLERANCE_M`.

    Raises
    ------
    SceneError
        Naming the first failed check.
    TypeError
        When ``scene`` is not a :class:`Scene`.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f'scene: expected sim_bridge.scene_format.Scene, got {type(scene).__name__}')
    if scene.version != SCENE_FORMAT_VERSION:
        raise SceneError(f'scene.version: expected {SCENE_FORMAT_VERSION}, got {scene.version}')
    n_items = len(scene.furniture) + len(scene.objects)
    if n_items > MAX_SCENE_ITEMS:
        raise SceneError(f'scene: {n_items} furniture and objects, more than the '
                         f'{MAX_SCENE_ITEMS} accepted')
    room = scene.room
    if room.type not in ROOM_TYPES:
        raise SceneError(f'room.type: unknown room type {room.type!r}')
    _check_outline(room)
    segments = wall_segments(room)
    for i, door in enumerate(room.doors):
        if not 0 <= door.wall < len(segments):
            raise SceneError(f'room.doors[{i}].wall: no wall {door.wall} (the outline has '
                             f'{len(segments)} edges)')
        (x0, y0), (x1, y1) = segments[door.wall]
        length = math.hypot(x1 - x0, y1 - y0)
        if door.width <= 0 or door.offset - door.width / 2 < 0 or door.offset + door.width / 2 > length:
            raise SceneError(f'room.doors[{i}]: a {door.width} m door centred {door.offset} m '
                             f'along wall {door.wall} does not fit its {length:.2f} m length')
        if not 0 < door.height <= room.height:
            raise SceneError(f'room.doors[{i}].height: expected 0-{room.height} m, got {door.height}')
    seen = set()
    for kind, items, classes in (('furniture', scene.furniture, FURNITURE_CLASSES),
                                 ('objects', scene.objects, OBJECT_CLASSES)):
        for i, it in enumerate(items):
            path = f'{kind}[{i}]'
            if it.id in seen or it.id == 'floor':
                raise SceneError(f'{path}.id: duplicate or reserved id {it.id!r}')
            seen.add(it.id)
            if it.category not in classes:
                raise SceneError(f'{path}.category: unknown {kind} class {it.category!r}')
            for j, p in enumerate(it.parts):
                if p.label not in PART_LABELS:
                    raise SceneError(f'{path}.parts[{j}].label: unknown part label {p.label!r}')
                if p.shape not in PART_SHAPES:
                    raise SceneError(f'{path}.parts[{j}].shape: unknown shape {p.shape!r}')
            _check_item(it, path, room)
    for it in scene.items:
        support_part(scene, it)
    overlaps = find_overlaps(scene)
    if overlaps:
        a, i, b, j, depth = overlaps[0]
        pa, pb = scene.item(a).parts[i].label, scene.item(b).parts[j].label
        kind = 'furniture' if all(scene.item(x) in scene.furniture for x in (a, b)) else 'items'
        raise SceneError(f'overlapping {kind}: {a!r} ({pa}) and {b!r} ({pb}) interpenetrate by '
                         f'{depth * 100:.1f} cm ({len(overlaps)} overlapping part pair(s) in all)')
    return scene
