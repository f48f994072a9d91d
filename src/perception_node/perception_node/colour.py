"""RGB to HSV as the Cornell feature code converts colours.

Hue in degrees [0, 360), saturation and value in [0, 1]; a grey pixel
(max = min) has hue 0 and saturation 0. This is the common hexcone model;
it is written out here so that the segment features do not depend on a
library's conventions.
"""
from __future__ import annotations

import numpy as np


def rgb_to_hsv(rgb) -> np.ndarray:
    """Convert colours to HSV.

    Parameters
    ----------
    rgb : (..., 3) uint8, or float in [0, 1]
        Red, green, blue.

    Returns
    -------
    (..., 3) float64
        Hue (degrees, [0, 360)), saturation and value ([0, 1]).
    """
    rgb = np.asarray(rgb)
    if rgb.ndim < 1 or rgb.shape[-1] != 3:
        raise ValueError(f'rgb: expected (..., 3) colours, got shape {rgb.shape}')
    if rgb.dtype == np.uint8:
        c = rgb.astype(np.float64) / 255.0
    elif np.issubdtype(rgb.dtype, np.floating):
        c = rgb.astype(np.float64)
        if c.size and (np.nanmin(c) < 0.0 or np.nanmax(c) > 1.0):
            raise ValueError('rgb: float colours must lie in [0, 1]')
    else:
        raise TypeError(f'rgb: expected uint8 or float in [0, 1], got dtype {rgb.dtype}')
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    vmax = np.maximum(np.maximum(r, g), b)
    vmin = np.minimum(np.minimum(r, g), b)
    delta = vmax - vmin
    grey = delta == 0.0
    with np.errstate(invalid='ignore', divide='ignore'):
        sat = np.where(grey, 0.0, delta / vmax)
        inv = np.where(grey, 0.0, 60.0 / delta)
    hue = np.where(vmax == r, (g - b) * inv,
                   np.where(vmax == g, 120.0 + (b - r) * inv, 240.0 + (r - g) * inv))
    hue = np.where(grey, 0.0, hue)
    hue = np.where(hue < 0.0, hue + 360.0, hue)
    hue = np.where(hue >= 360.0, hue - 360.0, hue)
    return np.stack([hue, sat, vmax], axis=-1)
