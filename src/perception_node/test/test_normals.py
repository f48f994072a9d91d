import numpy as np
import pytest

from perception_node.normals import (depth_discontinuities, finite_rows, organised_normals,
                                     unorganised_normals)


def _tilted_plane_grid(h=40, w=50, spacing=0.01, normal=(0.0, 0.6, 0.8), offset=2.0):
    """An organised grid of points on the plane n . p = offset."""
    n = np.asarray(normal) / np.linalg.norm(normal)
    u = np.cross(n, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    r, c = np.mgrid[0:h, 0:w]
    return (offset * n + (r[..., None] - h / 2) * spacing * u
            + (c[..., None] - w / 2) * spacing * v), n


def test_organised_plane_normal_and_zero_curvature():
    pts, n = _tilted_plane_grid()
    field = organised_normals(pts, window=5, viewpoint=(0.0, 0.0, 0.0))
    inner = field.normals[3:-3, 3:-3].reshape(-1, 3)
    # The viewpoint (origin) is on the side opposite to +n (n . 0 < offset).
    np.testing.assert_allclose(inner, np.broadcast_to(-n, inner.shape), atol=1e-9)
    assert np.nanmax(field.curvature) < 1e-9


def test_normals_face_the_viewpoint():
    pts, n = _tilted_plane_grid()
    field = organised_normals(pts, window=3, viewpoint=tuple(4.0 * n))
    assert np.all(field.normals[2:-2, 2:-2] @ n > 0.99)


def test_nan_points_get_nan_and_do_not_disturb_neighbours():
    pts, n = _tilted_plane_grid()
    pts = pts.copy()
    rng = np.random.default_rng(0)
    holes = rng.random(pts.shape[:2]) < 0.25
    pts[holes] = np.nan
    field = organised_normals(pts, window=5)
    assert np.all(np.isnan(field.normals[holes]))
    assert np.all(np.isnan(field.curvature[holes]))
    good = ~holes & np.all(np.isfinite(field.normals), axis=2)
    assert good.sum() > 0.6 * (~holes).sum()
    np.testing.assert_allclose(np.abs(field.normals[good] @ n), 1.0, atol=1e-9)


def test_corner_has_high_curvature():
    # Two perpendicular half-planes meeting along a crease in the middle column.
    r, c = np.mgrid[0:30, 0:31].astype(float) * 0.01
    x = c - 0.15
    pts = np.stack([x, r, 2.0 + np.abs(x)], axis=-1)
    field = organised_normals(pts, window=5)
    assert field.curvature[15, 15] > 0.05
    assert field.curvature[15, 3] < 1e-9


def test_windows_stop_at_depth_jumps():
    # A near plane (left half) in front of a far plane (right half): with the
    # edge-aware windows, the near side's normals next to the jump stay exact.
    pts, _ = _tilted_plane_grid(normal=(0.0, 0.0, 1.0))
    pts = pts.copy()
    pts[:, 25:, 2] += 0.5
    plain = organised_normals(pts, window=7)
    aware = organised_normals(pts, window=7, edge_threshold_m=0.05)
    assert abs(plain.normals[20, 23, 2]) < 0.9
    assert abs(aware.normals[20, 23, 2]) > 1.0 - 1e-9
    assert aware.curvature[20, 23] < 1e-9
    edge = depth_discontinuities(pts, np.zeros(3), 0.05, 0.0)
    assert edge[:, 24].all() and edge[:, 25].all() and not edge[:, 23].any()


def test_adaptive_window_lowers_curvature_of_noisy_far_plane():
    pts, n = _tilted_plane_grid(h=60, w=60, spacing=0.01, normal=(0.0, 0.0, 1.0), offset=3.0)
    noisy = pts + np.random.default_rng(3).normal(scale=0.01, size=pts.shape[:2])[..., None] * n
    fixed = organised_normals(noisy, window=5)
    adaptive = organised_normals(noisy, window=5, adaptive_range_m=1.0, max_window_scale=3.0)
    assert np.nanmedian(adaptive.curvature) < 0.5 * np.nanmedian(fixed.curvature)


def test_unorganised_plane_normals():
    pts, n = _tilted_plane_grid()
    flat = pts.reshape(-1, 3)
    flat = np.concatenate([flat, np.full((5, 3), np.nan)])
    field = unorganised_normals(flat, radius=0.03, max_nn=12)
    assert np.all(np.isnan(field.normals[-5:]))
    np.testing.assert_allclose(np.abs(field.normals[:-5] @ n), 1.0, atol=1e-6)
    assert np.nanmax(field.curvature) < 1e-6


def test_finite_rows():
    a = np.array([[0.0, 1.0, 2.0], [np.nan, 0.0, 0.0], [np.inf, 0.0, 0.0], [0.0, 0.0, -np.inf]])
    assert finite_rows(a).tolist() == [True, False, False, False]


@pytest.mark.parametrize('kwargs, match', [
    (dict(points=np.zeros((4, 3))), 'points'),
    (dict(points=np.zeros((4, 4, 3), dtype=int)), 'points'),
    (dict(points=np.zeros((4, 4, 3)), window=4), 'window'),
    (dict(points=np.zeros((4, 4, 3)), window=1), 'window'),
    (dict(points=np.zeros((4, 4, 3)), viewpoint=(0.0, 0.0)), 'viewpoint'),
    (dict(points=np.zeros((4, 4, 3)), min_valid_fraction=0.0), 'min_valid_fraction'),
    (dict(points=np.zeros((4, 4, 3)), adaptive_range_m=-1.0), 'adaptive_range_m'),
    (dict(points=np.zeros((4, 4, 3)), max_window_scale=0.5), 'max_window_scale'),
    (dict(points=np.zeros((4, 4, 3)), edge_threshold_m=0.0), 'edge_threshold_m'),
])
def test_organised_normals_rejects_bad_input(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        organised_normals(**kwargs)


@pytest.mark.parametrize('kwargs, match', [
    (dict(points=np.zeros((4, 4, 3))), 'points'),
    (dict(points=np.zeros((4, 3), dtype=np.int32)), 'points'),
    (dict(points=np.zeros((4, 3)), radius=0.0), 'radius'),
    (dict(points=np.zeros((4, 3)), max_nn=2), 'max_nn'),
])
def test_unorganised_normals_rejects_bad_input(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        unorganised_normals(**kwargs)
