"""Preferred-orientation rules for each object-area pair (thesis Sec. 7.4.1, 7.5.1).

The simulator knows nothing of preferences; the thesis labelled stable but
non-preferred placements negative by hand.  These rules do the same from the
object's final orientation.  ``up`` is the object's upright axis (the opening
of a mug, bowl or glass; the shaft of a candy cane towards its crook; the
handle-to-prongs axis of a tuning fork) and ``long`` its long axis (a spoon's
handle-to-bowl axis).  Components are taken along world +z.

==============  ===================  =========================================
object          area                 preferred when
==============  ===================  =========================================
plate           flat                 face up, up_z >= cos 25 deg
plate           racks                vertical, abs(up_z) <= sin 30 deg
mug             flat                 upright, up_z >= cos 25 deg
mug             racks                opening down, up_z <= -0.5
martini_glass   flat                 upright, up_z >= cos 25 deg
martini_glass   racks                opening down, up_z <= -0.5
martini_glass   stemware_holder      upside down, up_z <= -cos 25 deg
bowl            flat                 upright, up_z >= cos 25 deg
bowl            racks                vertical or upside down, up_z <= 0.5
spoon           flat                 lying, abs(long_z) <= sin 20 deg
spoon           pen_holder           bowl up, long_z >= cos 45 deg
candy_cane      flat                 lying, abs(up_z) <= sin 20 deg
candy_cane      hook, pen_holder     crook up, up_z >= cos 45 deg
disc            flat, pen_holder     lying flat, abs(up_z) >= cos 20 deg
disc            hook                 hanging, abs(up_z) <= sin 30 deg
tuning_fork     flat                 lying, abs(up_z) <= sin 20 deg
tuning_fork     pen_holder           handle down, up_z >= cos 45 deg
==============  ===================  =========================================

The disc is wider than the pen holder, so the only sensible placement is flat
on its rim.
"""

import numpy as np

_C = lambda deg: np.cos(np.deg2rad(deg))  # noqa: E731
_S = lambda deg: np.sin(np.deg2rad(deg))  # noqa: E731
_RACKS = ('rack1', 'rack2', 'rack3')


def _rule(obj, area):
    upright = ('up', lambda z: z >= _C(25))
    if obj == 'plate':
        return upright if area == 'flat' else ('up', lambda z: np.abs(z) <= _S(30))
    if obj in ('mug', 'bowl', 'martini_glass'):
        if area == 'flat':
            return upright
        if area == 'stemware_holder':
            return ('up', lambda z: z <= -_C(25))
        if obj == 'bowl':
            return ('up', lambda z: z <= 0.5)
        return ('up', lambda z: z <= -0.5)
    if obj == 'spoon':
        return ('long', lambda z: np.abs(z) <= _S(20)) if area == 'flat' else ('long', lambda z: z >= _C(45))
    if obj == 'candy_cane':
        return ('up', lambda z: np.abs(z) <= _S(20)) if area == 'flat' else ('up', lambda z: z >= _C(45))
    if obj == 'disc':
        return ('up', lambda z: np.abs(z) <= _S(30)) if area == 'hook' else ('up', lambda z: np.abs(z) >= _C(20))
    if obj == 'tuning_fork':
        return ('up', lambda z: np.abs(z) <= _S(20)) if area == 'flat' else ('up', lambda z: z >= _C(45))
    raise ValueError(f'no preference rule for object {obj!r} in area {area!r}')


def preferred(model, area, rotations):
    """Whether each orientation is preferred for ``model`` in area ``area``.

    Parameters
    ----------
    model : catalog.ShapeModel (the object)
    area : str, area name
    rotations : (n, 3, 3) float, object-to-world rotations

    Returns
    -------
    (n,) bool
    """
    rotations = np.asarray(rotations, dtype=float)
    if rotations.ndim != 3 or rotations.shape[1:] != (3, 3):
        raise ValueError(f'rotations: expected (n, 3, 3) float, got shape {rotations.shape}')
    axis_name, test = _rule(model.name, area)
    axis = np.asarray(model.up if axis_name == 'up' else model.long, dtype=float)
    return test(rotations[:, 2, :] @ axis)
