"""Plain-data rooms and labelled arrangements, the learner's only view of a scene.

A room is its floor rectangle plus labelled scene parts, each an oriented box
(centre, full size along its own axes, yaw about z).  The part labels fall into
roles that the model understands:

* ``SUPPORT_LABELS``: horizontal surfaces objects can be placed on (the floor
  is always one);
* ``SEAT_LABELS``: surfaces a sitting pose can sit on (Sec. 3.3.3, dynamics);
* every part except the floor is an obstacle for the collision check
  (Sec. 3.3.3, kinematics).

An arrangement is what a labeller placed: object classes, positions (the
object's base point, metres) and yaws (its front direction, radians).  The
adapter from the sim_bridge scene files lives in :mod:`ilcrf_node.scene_adapter`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: Part labels (the Cornell RGB-D classes of Sec. 5.1 and a few generic names)
#: whose top face objects can rest on.
SUPPORT_LABELS = frozenset({'floor', 'tableTop', 'shelfRack', 'sofaBase', 'chairBase', 'bed',
                            'quilt', 'cpuTop', 'counter', 'shelf', 'sofaSeat', 'chairSeat'})
#: Part labels a sitting pose can sit on.
SEAT_LABELS = frozenset({'chairBase', 'sofaBase', 'bed', 'chairSeat', 'sofaSeat', 'stool'})
FLOOR_LABEL = 'floor'
#: The object classes of the Cornell RGB-D scenes (Sec. 5.1), the vocabulary of labelled
#: segments (sim_bridge's scene files use the same names).
CORNELL_LABELS = frozenset({
    'wall', 'floor', 'tableTop', 'tableLeg', 'tableDrawer', 'chairBackRest', 'chairBase',
    'chairBack', 'sofaBase', 'sofaArm', 'sofaBackRest', 'bed', 'bedSide', 'quilt', 'pillow',
    'shelfRack', 'monitor', 'keyboard', 'cpuTop', 'cpuFront', 'cpuSide', 'printerFront',
    'printerSide', 'book', 'paper', 'laptop'})


def _as_array(value, shape, name, units):
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f'{name}: expected {shape} float {units}, got {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name}: expected finite {units}, got NaN or inf')
    return arr


@dataclass(frozen=True)
class SceneParts:
    """Labelled oriented boxes of a room's furniture, walls and surfaces.

    Attributes
    ----------
    labels : tuple of str, length p
    centers : (p, 3) float64, metres
    sizes : (p, 3) float64, metres, full extents along the box axes (all > 0)
    yaws : (p,) float64, radians
    """

    labels: tuple
    centers: np.ndarray
    sizes: np.ndarray
    yaws: np.ndarray

    def __post_init__(self):
        labels = tuple(str(s) for s in self.labels)
        p = len(labels)
        object.__setattr__(self, 'labels', labels)
        object.__setattr__(self, 'centers', _as_array(self.centers, (p, 3), 'centers', 'metres'))
        sizes = _as_array(self.sizes, (p, 3), 'sizes', 'metres')
        if np.any(sizes <= 0):
            raise ValueError('sizes: expected positive box extents in metres')
        object.__setattr__(self, 'sizes', sizes)
        object.__setattr__(self, 'yaws', _as_array(self.yaws, (p,), 'yaws', 'radians'))

    def __len__(self):
        return len(self.labels)

    def mask(self, labels):
        """(p,) bool: parts whose label is in ``labels``."""
        return np.array([s in labels for s in self.labels], dtype=bool)

    def top_heights(self):
        """(p,) float64, metres: the height of each box's top face."""
        return self.centers[:, 2] + 0.5 * self.sizes[:, 2]


@dataclass(frozen=True)
class Room:
    """A room: a floor rectangle, a ceiling height and labelled parts.

    Attributes
    ----------
    name : str
    room_type : str
        e.g. 'office', 'kitchen', 'living'.
    extent : (2, 2) float64, metres
        ``[[xmin, ymin], [xmax, ymax]]`` of the floor.
    parts : SceneParts
    height : float, metres
    outline : (v, 2) float64, metres, optional
        Floor polygon (walls stand on its edges); the ``extent`` rectangle if None.
    """

    name: str
    room_type: str
    extent: np.ndarray
    parts: SceneParts
    height: float = 2.6
    outline: np.ndarray = None

    def __post_init__(self):
        extent = _as_array(self.extent, (2, 2), 'extent', 'metres')
        if np.any(extent[1] <= extent[0]):
            raise ValueError(f'extent: expected [[xmin, ymin], [xmax, ymax]] with max > min, '
                             f'got {extent.tolist()}')
        object.__setattr__(self, 'extent', extent)
        if self.outline is None:
            (x0, y0), (x1, y1) = extent
            outline = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        else:
            outline = np.asarray(self.outline, dtype=np.float64)
            if outline.ndim != 2 or outline.shape[1] != 2 or len(outline) < 3:
                raise ValueError(f'outline: expected (v >= 3, 2) metres, got {outline.shape}')
        object.__setattr__(self, 'outline', outline)
        if not isinstance(self.parts, SceneParts):
            raise TypeError(f'parts: expected SceneParts, got {type(self.parts).__name__}')
        if not self.height > 0:
            raise ValueError(f'height: expected a positive ceiling height in metres, '
                             f'got {self.height}')

    @property
    def area(self):
        """Floor area in square metres (shoelace formula on the outline)."""
        x, y = self.outline[:, 0], self.outline[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    def contains(self, xy):
        """Bool array of ``xy.shape[:-1]``: floor points (metres) inside the outline."""
        xy = np.asarray(xy, dtype=np.float64)
        px, py = xy[..., 0, None], xy[..., 1, None]
        a, b = self.outline, np.roll(self.outline, -1, axis=0)
        crosses = (a[:, 1] > py) != (b[:, 1] > py)
        with np.errstate(divide='ignore', invalid='ignore'):
            xint = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        return (np.count_nonzero(crosses & (px < xint), axis=-1) % 2) == 1


@dataclass(frozen=True)
class Arrangement:
    """Objects placed in a room.

    Attributes
    ----------
    classes : tuple of str, length n
    positions : (n, 3) float64, metres (object base point)
    yaws : (n,) float64, radians (object front direction)
    """

    classes: tuple
    positions: np.ndarray
    yaws: np.ndarray

    def __post_init__(self):
        classes = tuple(str(c) for c in self.classes)
        n = len(classes)
        object.__setattr__(self, 'classes', classes)
        object.__setattr__(self, 'positions',
                           _as_array(self.positions, (n, 3), 'positions', 'metres'))
        object.__setattr__(self, 'yaws', _as_array(self.yaws, (n,), 'yaws', 'radians'))

    def __len__(self):
        return len(self.classes)

    def subset(self, keep):
        """The arrangement restricted to the boolean or index selection ``keep``."""
        idx = np.arange(len(self))[keep]
        return Arrangement(tuple(self.classes[i] for i in idx), self.positions[idx],
                           self.yaws[idx])

    @classmethod
    def empty(cls):
        return cls((), np.zeros((0, 3)), np.zeros(0))


@dataclass(frozen=True)
class LabelledRoom:
    """A room with the arrangements several labellers made of it."""

    room: Room
    arrangements: tuple = field(default_factory=tuple)


def room_to_dict(room):
    return {'name': room.name, 'room_type': room.room_type, 'extent': room.extent.tolist(),
            'height': room.height, 'outline': room.outline.tolist(),
            'parts': [{'label': s, 'center': c.tolist(), 'size': z.tolist(), 'yaw': float(y)}
                      for s, c, z, y in zip(room.parts.labels, room.parts.centers,
                                            room.parts.sizes, room.parts.yaws)]}


def room_from_dict(data):
    parts = data.get('parts', [])
    return Room(name=str(data.get('name', '')), room_type=str(data.get('room_type', '')),
                extent=data['extent'], height=float(data.get('height', 2.6)),
                outline=data.get('outline'),
                parts=SceneParts(labels=[p['label'] for p in parts],
                                 centers=np.reshape([p['center'] for p in parts], (-1, 3)),
                                 sizes=np.reshape([p['size'] for p in parts], (-1, 3)),
                                 yaws=[p.get('yaw', 0.0) for p in parts]))


def arrangement_to_dict(arr):
    return {'objects': [{'class': c, 'position': p.tolist(), 'yaw': float(y)}
                        for c, p, y in zip(arr.classes, arr.positions, arr.yaws)]}


def arrangement_from_dict(data):
    objs = data.get('objects', [])
    return Arrangement([o['class'] for o in objs],
                       np.reshape([o['position'] for o in objs], (-1, 3)),
                       [o.get('yaw', 0.0) for o in objs])


def save_labelled_rooms(path, rooms):
    """Write labelled rooms as JSON."""
    Path(path).write_text(json.dumps([{'room': room_to_dict(r.room),
                                       'arrangements': [arrangement_to_dict(a)
                                                        for a in r.arrangements]}
                                      for r in rooms]))


def load_labelled_rooms(path):
    """Read labelled rooms written by :func:`save_labelled_rooms`."""
    return [LabelledRoom(room_from_dict(d['room']),
                         tuple(arrangement_from_dict(a) for a in d['arrangements']))
            for d in json.loads(Path(path).read_text())]
