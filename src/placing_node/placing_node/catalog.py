"""The 8 objects and 7 placing areas of thesis Sec. 7.5.1, built by code.

Objects are expressed in their centre-of-mass frame with their upright axis
along +z; areas are expressed in a frame whose origin is the centre of their
footprint at floor height.  Sizes are those of common household items, in
metres; masses in kilograms.  ``PAIRS`` lists the 27 object-area pairs of
Table 7.2.
"""

from dataclasses import dataclass

import numpy as np

from placing_node import geometry as g


@dataclass(frozen=True)
class ShapeModel:
    """A rigid model made of convex parts.

    Attributes
    ----------
    name : str
    parts : tuple of (m, 3) float arrays, metres, in the model frame
    mass : float, kilograms (0 for static placing areas)
    up : (3,) float, unit upright axis in the model frame
    long : (3,) float, unit long axis in the model frame (equal to ``up`` for round objects)
    """

    name: str
    parts: tuple
    mass: float
    up: tuple = (0.0, 0.0, 1.0)
    long: tuple = (0.0, 0.0, 1.0)

    @property
    def bounds(self):
        return g.part_bounds(self.parts)


def _centred(name, parts, mass, up=(0.0, 0.0, 1.0), long=(0.0, 0.0, 1.0)):
    _, com = g.mass_properties(parts)
    return ShapeModel(name, tuple(p - com for p in parts), mass, up, long)


def mug():
    parts = g.revolve([(0.04, 0.006), (0.04, 0.10)], thickness=0.005, n_sectors=12)
    parts.append(g.solid_cylinder(0.0425, 0.0, 0.008))
    handle = g.arc((0.0425, 0.0, 0.055), 0.025, -np.pi / 2, np.pi / 2, n=6)
    parts += g.tube(handle, 0.005, n_sides=6)
    return _centred('mug', parts, 0.30)


def martini_glass():
    parts = [g.solid_cylinder(0.035, 0.0, 0.006), g.solid_cylinder(0.004, 0.006, 0.09, n_sides=8)]
    parts += g.revolve([(0.004, 0.09), (0.06, 0.15)], thickness=0.003, n_sectors=12)
    return _centred('martini_glass', parts, 0.15)


def plate():
    parts = g.revolve([(0.0, 0.002), (0.08, 0.002), (0.12, 0.016), (0.13, 0.019)],
                      thickness=0.004, n_sectors=12)
    return _centred('plate', parts, 0.40)


def bowl():
    parts = g.revolve([(0.0, 0.0025), (0.04, 0.0025), (0.065, 0.03), (0.075, 0.065)],
                      thickness=0.005, n_sectors=12)
    return _centred('bowl', parts, 0.30)


def spoon():
    parts = [g.box((-0.06, 0.0, 0.0), (0.065, 0.006, 0.002))]
    a = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    ring = np.column_stack([0.03 + 0.022 * np.cos(a), 0.016 * np.sin(a), np.zeros(12)])
    parts.append(np.concatenate([ring + (0, 0, 0.008), 0.6 * (ring - (0.03, 0, 0)) + (0.03, 0, -0.003)]))
    return _centred('spoon', parts, 0.04, long=(1.0, 0.0, 0.0))


def candy_cane():
    shaft = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.08], [0.0, 0.0, 0.15]])
    crook = g.arc((0.025, 0.0, 0.15), 0.025, np.pi, 0.0, n=7)
    tip = np.array([[0.05, 0.0, 0.13]])
    parts = g.tube(np.concatenate([shaft, crook[1:], tip]), 0.006, n_sides=8)
    return _centred('candy_cane', parts, 0.05)


def disc():
    parts = g.revolve([(0.012, 0.0), (0.06, 0.0)], thickness=0.004, n_sectors=12)
    return _centred('disc', parts, 0.08)


def tuning_fork():
    parts = [g.solid_cylinder(0.004, 0.0, 0.08, n_sides=8)]
    parts += g.tube(g.arc((0.0, 0.0, 0.088), 0.008, -np.pi, 0.0, n=5), 0.003, n_sides=6)
    parts += [g.box((-0.008, 0.0, 0.135), (0.0025, 0.003, 0.047)),
              g.box((0.008, 0.0, 0.135), (0.0025, 0.003, 0.047))]
    return _centred('tuning_fork', parts, 0.06)


def _tine_rows(xs, ys, height, radius=0.003, tilt=0.0):
    parts = []
    for y in ys:
        for x in xs:
            top = np.array([x, y + height * np.sin(tilt), height * np.cos(tilt)])
            parts += g.tube(np.array([[x, y, 0.0], top]), radius, n_sides=6)
    return parts


def rack1():
    """A plastic dish-rack: a tray with four lines of vertical tines along x."""
    parts = [g.box((0.0, 0.0, -0.005), (0.2, 0.15, 0.005))]
    parts += _tine_rows(np.linspace(-0.17, 0.17, 7), (-0.075, -0.035, 0.005, 0.045), 0.11)
    return ShapeModel('rack1', tuple(parts), 0.0)


def rack2():
    """A wire dish-rack: low side walls and two lines of tines tilted by 15 degrees."""
    parts = [g.box((0.0, 0.0, -0.005), (0.22, 0.16, 0.005)),
             g.box((0.0, -0.16, 0.03), (0.22, 0.004, 0.03)), g.box((0.0, 0.16, 0.03), (0.22, 0.004, 0.03)),
             g.box((-0.22, 0.0, 0.03), (0.004, 0.16, 0.03)), g.box((0.22, 0.0, 0.03), (0.004, 0.16, 0.03))]
    parts += _tine_rows(np.linspace(-0.18, 0.18, 6), (-0.06, 0.0), 0.13, tilt=np.deg2rad(15))
    return ShapeModel('rack2', tuple(parts), 0.0)


def rack3():
    """A basket rack: a floor of round rods and vertical slats forming 4 cm slots."""
    parts = [g.tube(np.array([[-0.18, y, 0.004], [0.18, y, 0.004]]), 0.004, n_sides=6)[0]
             for y in np.linspace(-0.14, 0.14, 8)]
    parts += [g.box((x, 0.0, 0.045), (0.002, 0.12, 0.045)) for x in np.arange(-0.16, 0.17, 0.04)]
    return ShapeModel('rack3', tuple(parts), 0.0)


def flat_surface():
    return ShapeModel('flat', (g.box((0.0, 0.0, -0.01), (0.3, 0.225, 0.01)),), 0.0)


def pen_holder():
    parts = g.revolve([(0.04, 0.006), (0.04, 0.11)], thickness=0.004, n_sectors=14)
    parts.append(g.solid_cylinder(0.042, 0.0, 0.006))
    return ShapeModel('pen_holder', tuple(parts), 0.0)


def stemware_holder():
    """A drying stand: a base board with six vertical posts for upside-down glasses."""
    parts = [g.box((0.0, 0.0, -0.005), (0.18, 0.12, 0.005))]
    parts += [g.solid_cylinder(0.0125, 0.0, 0.12, n_sides=10, center=(x, y))
              for x in (-0.12, 0.0, 0.12) for y in (-0.06, 0.06)]
    return ShapeModel('stemware_holder', tuple(parts), 0.0)


def hook():
    """A wall board (the xz plane) with two J-shaped hooks sticking out along +y."""
    parts = [g.box((0.0, -0.005, 0.15), (0.12, 0.005, 0.15))]
    for x in (-0.06, 0.06):
        path = np.concatenate([[[x, 0.0, 0.2]], g.arc((x, 0.07, 0.215), 0.015, -np.pi / 2, 0.0, n=4,
                                                       plane='yz') , [[x, 0.085, 0.235]]])
        parts += g.tube(path, 0.004, n_sides=6)
    return ShapeModel('hook', tuple(parts), 0.0)


OBJECT_BUILDERS = {'mug': mug, 'martini_glass': martini_glass, 'plate': plate, 'bowl': bowl,
                   'spoon': spoon, 'candy_cane': candy_cane, 'disc': disc, 'tuning_fork': tuning_fork}
AREA_BUILDERS = {'rack1': rack1, 'rack2': rack2, 'rack3': rack3, 'flat': flat_surface,
                 'pen_holder': pen_holder, 'stemware_holder': stemware_holder, 'hook': hook}

_RACKS = ('rack1', 'rack2', 'rack3')
PAIRS = tuple(
    [(o, a) for o in ('plate', 'mug', 'martini_glass', 'bowl') for a in ('flat',) + _RACKS]
    + [('martini_glass', 'stemware_holder')]
    + [(o, a) for o in ('candy_cane', 'disc') for a in ('flat', 'hook', 'pen_holder')]
    + [(o, a) for o in ('spoon', 'tuning_fork') for a in ('flat', 'pen_holder')])


def build_object(name):
    """Return the :class:`ShapeModel` of object ``name`` (one of ``OBJECT_BUILDERS``)."""
    if name not in OBJECT_BUILDERS:
        raise ValueError(f'name: expected one of {sorted(OBJECT_BUILDERS)}, got {name!r}')
    return OBJECT_BUILDERS[name]()


def build_area(name):
    """Return the :class:`ShapeModel` of placing area ``name`` (one of ``AREA_BUILDERS``)."""
    if name not in AREA_BUILDERS:
        raise ValueError(f'name: expected one of {sorted(AREA_BUILDERS)}, got {name!r}')
    return AREA_BUILDERS[name]()
