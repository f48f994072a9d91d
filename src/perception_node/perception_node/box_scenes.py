"""Analytic RGB-D scenes of axis-aligned boxes seen by a pinhole camera.

A tiny ray caster (slab method) so that tests and benchmarks have exact
ground truth and need neither PyBullet nor any data: each pixel's ray is
intersected with every box and the nearest hit wins. World frame z up.
"""
import numpy as np


def camera_rays(eye, target, width=160, height=120, fx=150.0):
    """Unit ray directions of a pinhole camera.

    Parameters
    ----------
    eye, target : (3,) float, metres
        Camera position and the point it looks at (world frame, z up).
    width, height : int
        Image size, pixels.
    fx : float
        Focal length, pixels.

    Returns
    -------
    (height, width, 3) float64
    """
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    u = (np.arange(width) + 0.5 - width / 2.0) / fx
    v = (np.arange(height) + 0.5 - height / 2.0) / fx
    uu, vv = np.meshgrid(u, v)
    d = fwd + uu[..., None] * right + vv[..., None] * down
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def render_boxes(boxes, eye, target, width=160, height=120, fx=150.0, noise=0.0, seed=0):
    """Render boxes seen from ``eye``.

    Parameters
    ----------
    boxes : sequence of (lo, hi, rgb)
        Corners ``lo``, ``hi`` (3,) metres and colour (3,) uint8 of each box.
    eye, target, width, height, fx
        Camera, as in :func:`camera_rays`.
    noise : float
        Standard deviation of range noise along each ray, metres.
    seed : int
        Seed of the noise.

    Returns
    -------
    points : (h, w, 3) float64, metres; NaN where no box is hit
    rgb : (h, w, 3) uint8
    part : (h, w) int; index of the box hit, -1 for none
    """
    eye = np.asarray(eye, float)
    rays = camera_rays(eye, target, width, height, fx)
    best = np.full(rays.shape[:2], np.inf)
    part = np.full(rays.shape[:2], -1)
    with np.errstate(divide='ignore', invalid='ignore'):
        inv = 1.0 / rays
        for k, (lo, hi, _) in enumerate(boxes):
            t1 = (np.asarray(lo, float) - eye) * inv
            t2 = (np.asarray(hi, float) - eye) * inv
            tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
            tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
            hit = (tmax >= tmin) & (tmin > 1e-6) & (tmin < best)
            best[hit] = tmin[hit]
            part[hit] = k
    points = eye + rays * best[..., None]
    if noise > 0.0:
        rng = np.random.default_rng(seed)
        points = points + rays * rng.normal(scale=noise, size=best.shape)[..., None]
    points[part < 0] = np.nan
    rgb = np.zeros(rays.shape[:2] + (3,), dtype=np.uint8)
    for k, (_, _, colour) in enumerate(boxes):
        rgb[part == k] = colour
    return points, rgb, part


#: Floor (part 0) and a wall (part 1) meeting at a right angle.
FLOOR_WALL = [((-1.0, -3.0, -0.02), (4.0, 3.0, 0.0), (120, 110, 100)),
              ((3.0, -3.0, 0.0), (3.05, 3.0, 2.5), (200, 200, 190))]
#: Floor (part 0) and a 40 cm box (part 1) standing on it.
FLOOR_BOX = [((-1.0, -3.0, -0.02), (5.0, 3.0, 0.0), (120, 110, 100)),
             ((1.8, -0.2, 0.0), (2.2, 0.2, 0.4), (200, 30, 30))]
EYE = (0.0, 0.0, 1.5)
