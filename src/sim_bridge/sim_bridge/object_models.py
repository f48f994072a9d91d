"""Object models: the 19 arrangement categories (thesis Sec. 5.2) and paper, as parts.

:func:`object_model` draws one instance of a category with realistic dimensions (several
shapes per category where real ones differ: plates, mugs and bowls are all dishware) and
returns ``(size, parts)`` in the item frame (origin at the bottom centre, front +x).
"""
from __future__ import annotations

import numpy as np

from sim_bridge.scene_format import OBJECT_CLASSES, Part


def _box(label, size, centre):
    return Part(label, 'box', tuple(float(s) for s in size), tuple(float(c) for c in centre))


def _cyl(label, diameter, height, centre):
    d = float(diameter)
    return Part(label, 'cylinder', (d, d, float(height)), tuple(float(c) for c in centre))


def _single_box(label, size):
    return tuple(float(s) for s in size), (_box(label, size, (0.0, 0.0, size[2] / 2.0)),)


def _single_cyl(label, diameter, height):
    return (float(diameter), float(diameter), float(height)), (
        _cyl(label, diameter, height, (0.0, 0.0, height / 2.0)),)


def object_model(category: str, rng: np.random.Generator, variant: str = ''):
    """Draw the geometry of one object.

    Parameters
    ----------
    category : str
        One of :data:`sim_bridge.scene_format.OBJECT_CLASSES`.
    rng : numpy.random.Generator
    variant : str
        Shape variant where it matters to placement: books ``'upright'`` (on a shelf) or
        ``''`` (lying); dishware ``'plate'``, ``'mug'``, ``'bowl'`` or ``''`` (any);
        clean tools ``'floor'`` (a bucket) or ``''`` (a spray bottle).

    Returns
    -------
    size : (3,) tuple of float, metres
    parts : tuple of Part
    """
    if category not in OBJECT_CLASSES:
        raise ValueError(f'category: expected one of {OBJECT_CLASSES}, got {category!r}')
    u = rng.uniform
    label = category
    if category == 'book':
        if variant == 'upright':
            return _single_box('book', (u(0.14, 0.22), u(0.02, 0.05), u(0.19, 0.28)))
        return _single_box('book', (u(0.17, 0.28), u(0.12, 0.2), u(0.015, 0.05)))
    if category == 'paper':
        return _single_box('paper', (0.297, 0.21, u(0.002, 0.015)))
    if category == 'clean_tool':
        if variant == 'floor':
            return _single_cyl(label, u(0.26, 0.32), u(0.26, 0.32))
        return _single_cyl(label, u(0.06, 0.08), u(0.2, 0.26))
    if category == 'laptop':
        d, w = u(0.22, 0.26), u(0.32, 0.38)
        screen_h = u(0.2, 0.24)
        return (d, w, 0.02 + screen_h), (
            _box(label, (d - 0.012, w, 0.02), (0.006, 0.0, 0.01)),
            _box(label, (0.012, w, screen_h), (-d / 2.0 + 0.006, 0.0, 0.02 + screen_h / 2.0)))
    if category in ('monitor', 'tv'):
        if category == 'monitor':
            w, h, lift = u(0.48, 0.62), u(0.3, 0.38), u(0.08, 0.14)
        else:
            w, h, lift = u(0.9, 1.3), u(0.52, 0.75), u(0.05, 0.08)
        screen_d, base_d = 0.05, 0.2
        return (base_d, w, 0.02 + lift + h), (
            _box(label, (base_d, min(0.3, w * 0.4), 0.02), (0.0, 0.0, 0.01)),
            _box(label, (0.03, 0.05, lift), (-0.03, 0.0, 0.02 + lift / 2.0)),
            _box(label, (screen_d, w, h), (0.0, 0.0, 0.02 + lift + h / 2.0)))
    if category == 'keyboard':
        return _single_box(label, (u(0.13, 0.17), u(0.42, 0.46), u(0.02, 0.03)))
    if category == 'mouse':
        return _single_box(label, (u(0.09, 0.12), u(0.055, 0.07), u(0.03, 0.04)))
    if category == 'pen':
        return _single_box(label, (u(0.13, 0.15), 0.012, 0.012))
    if category == 'decoration':
        kind = rng.integers(3)
        if kind == 0:   # vase
            return _single_cyl(label, u(0.08, 0.16), u(0.18, 0.35))
        if kind == 1:   # picture frame
            return _single_box(label, (u(0.04, 0.08), u(0.15, 0.3), u(0.18, 0.3)))
        return _single_cyl(label, u(0.12, 0.22), u(0.12, 0.2))   # pot
    if category == 'dishware':
        kind = variant or ('plate', 'mug', 'bowl')[rng.integers(3)]
        if kind == 'plate':
            return _single_cyl(label, u(0.2, 0.27), u(0.02, 0.03))
        if kind == 'mug':
            return _single_cyl(label, u(0.07, 0.09), u(0.09, 0.12))
        return _single_cyl(label, u(0.13, 0.18), u(0.06, 0.08))
    if category == 'pan':
        dia, h, handle = u(0.22, 0.3), u(0.05, 0.08), u(0.17, 0.22)
        return (dia + handle, dia, h), (
            _cyl(label, dia, h, (-handle / 2.0, 0.0, h / 2.0)),
            _box(label, (handle, 0.03, 0.025), (dia / 2.0, 0.0, h - 0.0125)))
    if category == 'cushion':
        s = u(0.35, 0.48)
        return _single_box(label, (s, s, u(0.1, 0.16)))
    if category == 'desk_light':
        base, pole, head = u(0.12, 0.17), u(0.3, 0.42), u(0.15, 0.2)
        d = max(base, head)
        return (d, base, 0.02 + pole + 0.06), (
            _cyl(label, base, 0.02, (-d / 2.0 + base / 2.0, 0.0, 0.01)),
            _box(label, (0.02, 0.02, pole), (-d / 2.0 + base / 2.0, 0.0, 0.02 + pole / 2.0)),
            _box(label, (head, 0.1, 0.06), (-d / 2.0 + head / 2.0, 0.0, 0.02 + pole + 0.03)))
    if category == 'floor_light':
        base, pole, shade = u(0.26, 0.32), u(1.3, 1.6), u(0.3, 0.4)
        d = max(base, shade)
        return (d, d, 0.03 + pole + 0.25), (
            _cyl(label, base, 0.03, (0.0, 0.0, 0.015)),
            _box(label, (0.03, 0.03, pole), (0.0, 0.0, 0.03 + pole / 2.0)),
            _cyl(label, shade, 0.25, (0.0, 0.0, 0.03 + pole + 0.125)))
    if category == 'utensil':
        return _single_box(label, (u(0.17, 0.3), u(0.02, 0.05), 0.015))
    if category == 'food':
        kind = rng.integers(3)
        if kind == 0:   # cereal box
            return _single_box(label, (u(0.06, 0.08), u(0.18, 0.22), u(0.24, 0.3)))
        if kind == 1:   # can or jar
            return _single_cyl(label, u(0.07, 0.1), u(0.1, 0.16))
        return _single_cyl(label, u(0.07, 0.09), u(0.06, 0.08))   # fruit
    if category == 'shoe':
        length, width, height = u(0.25, 0.3), u(0.09, 0.11), u(0.08, 0.12)
        return (length, 2 * width + 0.03, height), (
            _box(label, (length, width, height), (0.0, -(width + 0.03) / 2.0, height / 2.0)),
            _box(label, (length, width, height), (0.0, (width + 0.03) / 2.0, height / 2.0)))
    if category == 'remote_control':
        return _single_box(label, (u(0.15, 0.2), u(0.04, 0.055), u(0.02, 0.03)))
    if category == 'phone':
        return _single_box(label, (u(0.13, 0.16), u(0.065, 0.078), 0.009))
    raise AssertionError(category)   # every class is handled above
