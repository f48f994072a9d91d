"""Point clouds of a body from simulated Kinect views (thesis Fig. 7.5, bottom row).

Depth is measured by casting one ray per pixel of a pinhole camera with the
Kinect v1 field of view (57 x 43 degrees) against the collision geometry.
Noise follows the axial model of Nguyen, Izadi and Lovell (3DIMPVT 2012),
sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 metres; pixels seen at grazing angles
(incidence above ``max_incidence_deg``) return nothing, as on a real sensor,
and a fraction of the rest drops out at random.  Views are biased toward the
top (elevations 35-75 degrees), so undersides stay unseen: the clouds are
noisy and incomplete.
"""

from dataclasses import dataclass

import numpy as np

FOV_H, FOV_V = np.deg2rad(57.0), np.deg2rad(43.0)


@dataclass(frozen=True)
class ViewSettings:
    """Camera settings: image size (pixels), range (m), dropout, voxel size (m).

    ``noise_scale`` multiplies the axial noise of :func:`kinect_sigma` (1 is the
    Kinect; 0 gives exact depths).
    """

    n_views: int = 5
    width: int = 96
    height: int = 72
    min_distance: float = 0.6
    max_incidence_deg: float = 78.0
    dropout: float = 0.1
    voxel: float = 0.005
    elevations_deg: tuple = (75.0, 60.0, 50.0, 40.0, 35.0)
    noise_scale: float = 1.0


def kinect_sigma(depth):
    """Axial depth noise (metres) of a Kinect at range ``depth`` (metres)."""
    return 0.0012 + 0.0019 * (np.asarray(depth) - 0.4) ** 2


def voxel_downsample(points, voxel):
    """Centroid of the points in each occupied voxel of size ``voxel`` metres.

    The grid starts at the cloud's minimum corner, so the result moves with the cloud.
    The voxels come in the lexicographic order of their (x, y, z) indices.

    Parameters
    ----------
    points : (n, 3) float array, metres
    voxel : float, metres

    Returns
    -------
    (m, 3) float array, metres
    """
    if len(points) == 0:
        return points
    keys = np.floor((points - points.min(axis=0)) / voxel).astype(np.int64)
    size = keys.max(axis=0) + 1
    if np.prod(size.astype(float)) < 2.0 ** 62:
        # one int64 per voxel, in the order np.unique(keys, axis=0) gives the rows, 6x faster
        keys = (keys[:, 0] * size[1] + keys[:, 1]) * size[2] + keys[:, 2]
        _, inv, counts = np.unique(keys, return_inverse=True, return_counts=True)
    else:
        _, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    out = np.zeros((len(counts), 3))
    np.add.at(out, inv.ravel(), points)
    return out / counts[:, None]


def _look_at(eye, target):
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    return fwd, right, up


def capture(world, body, center, radius, settings=ViewSettings(), rng=None):
    """Fused point cloud of ``body`` from ``settings.n_views`` views.

    Parameters
    ----------
    world : PhysicsWorld
    body : int
        Body id; hits on other bodies are discarded.
    center : (3,) float, metres
        Point the cameras look at.
    radius : float, metres
        Radius of a sphere holding the body; sets the camera distance.
    rng : numpy.random.Generator

    Returns
    -------
    (n, 3) float64, metres, world frame
    """
    if rng is None:
        raise ValueError('rng: expected a numpy.random.Generator, got None')
    center = np.asarray(center, dtype=float)
    dist = max(settings.min_distance, 1.15 * radius / np.sin(FOV_V / 2))
    u = np.tan(FOV_H / 2) * np.linspace(-1, 1, settings.width)
    v = np.tan(FOV_V / 2) * np.linspace(-1, 1, settings.height)
    uu, vv = np.meshgrid(u, v)
    azimuth0 = rng.uniform(0, 2 * np.pi)
    clouds = []
    for k in range(settings.n_views):
        elev = np.deg2rad(settings.elevations_deg[k % len(settings.elevations_deg)])
        az = azimuth0 + 2 * np.pi * k / settings.n_views + rng.normal(0, 0.15)
        eye = center + dist * np.array([np.cos(elev) * np.cos(az), np.cos(elev) * np.sin(az), np.sin(elev)])
        fwd, right, up = _look_at(eye, center)
        dirs = fwd + uu.reshape(-1, 1) * right + vv.reshape(-1, 1) * up
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        far = 2.0 * dist
        ids, frac, normals = world.ray_test(np.repeat(eye[None], len(dirs), 0), eye + far * dirs)
        keep = ids == body
        rng_m = frac * far
        cos_inc = np.abs(np.einsum('ij,ij->i', normals, dirs))
        keep &= cos_inc > np.cos(np.deg2rad(settings.max_incidence_deg))
        keep &= rng.random(len(dirs)) > settings.dropout
        depth = rng_m[keep] * np.einsum('ij,j->i', dirs[keep], fwd)
        noisy = rng_m[keep] + rng.normal(0.0, 1.0, keep.sum()) * (settings.noise_scale * kinect_sigma(depth))
        clouds.append(eye + noisy[:, None] * dirs[keep])
    pts = np.concatenate(clouds) if clouds else np.zeros((0, 3))
    return voxel_downsample(pts, settings.voxel)
