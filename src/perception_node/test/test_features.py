import os
from pathlib import Path

import numpy as np
import pytest

from perception_node.features import NODE_FEATURE_NAMES, distance_from_wall, node_features
from perception_node.hog import hog_features


def _rectangle(nx=11, ny=6, lx=1.0, ly=0.5, z=0.8, x0=2.0, y0=-0.25):
    gx, gy = np.meshgrid(np.linspace(0.0, lx, nx), np.linspace(0.0, ly, ny), indexing='ij')
    return np.stack([x0 + gx.ravel(), y0 + gy.ravel(), np.full(gx.size, z)], axis=1)


def _grid_variance(length, n):
    """Population variance of n equally spaced values over [0, length]."""
    step = length / (n - 1)
    return step ** 2 * (n ** 2 - 1) / 12.0


def test_known_rectangle_segment_features_by_hand():
    pts = _rectangle()
    n = len(pts)
    rgb = np.zeros((n, 3), np.uint8)
    rgb[: n // 2] = (255, 0, 0)       # hue 0
    rgb[n // 2:] = (0, 0, 255)        # hue 240
    labels = np.zeros(n, int)
    f = node_features(pts, labels, rgb, viewpoint=(0.0, 0.0, 2.0))
    assert f.names == NODE_FEATURE_NAMES and len(f.names) == 52
    col = dict(zip(f.names, f.values[0]))
    red = (n // 2) / n
    assert col['H_hist0'] == pytest.approx(red)
    assert col['H_hist4'] == pytest.approx(1.0 - red)
    assert col['H_hist1'] == col['H_hist2'] == col['H_hist3'] == col['H_hist5'] == 0.0
    assert col['S_hist0'] == 0.0 and col['S_hist1'] == 1.0     # S = 1 lies on the top edge
    assert col['V_hist0'] == 0.0 and col['V_hist1'] == 1.0
    assert col['HAvg'] == pytest.approx(240.0 * (1.0 - red))
    assert col['SAvg'] == pytest.approx(1.0) and col['VAvg'] == pytest.approx(1.0)
    assert col['horizontalExtent'] == pytest.approx(np.hypot(1.0, 0.5))
    assert col['zExtent'] == pytest.approx(0.0)
    assert col['centroid_z'] == pytest.approx(0.8)
    assert col['normal_z'] == pytest.approx(1.0)           # faces the sensor above it
    vx, vy = _grid_variance(1.0, 11), _grid_variance(0.5, 6)
    assert col['scatter'] == pytest.approx(vx)
    assert col['linearness'] == pytest.approx(vx - vy)
    assert col['planarness'] == pytest.approx(vy, abs=1e-12)
    assert all(np.isnan(col[f'HOG{i}']) for i in range(31))   # no image for (n, 3) input
    np.testing.assert_allclose(f.centroids[0], [2.5, 0.0, 0.8], atol=1e-12)
    np.testing.assert_allclose(np.abs(f.axes[0]), np.eye(3), atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(f.axes[0]), 1.0)
    assert f.point_counts.tolist() == [n]
    assert f.column('centroid_z')[0] == pytest.approx(0.8)
    with pytest.raises(KeyError, match='nope'):
        f.column('nope')


def test_normal_faces_the_sensor():
    pts = _rectangle()
    rgb = np.zeros((len(pts), 3), np.uint8)
    below = node_features(pts, np.zeros(len(pts), int), rgb, viewpoint=(0.0, 0.0, 0.0))
    assert below.column('normal_z')[0] == pytest.approx(-1.0)


def test_distance_from_wall_by_hand():
    # Bin 0 (azimuth 0-1 degrees) holds a wall point at 3 m and a segment
    # at 1, 1.5 and 2 m: their distances are 2, 1.5 and 1 m, mean 1.5 m.
    pts = np.array([[1.0, 0.001, 0.5], [1.5, 0.001, 0.5], [2.0, 0.001, 0.5], [3.0, 0.001, 1.0]])
    labels = np.array([0, 0, 0, 1])
    f = node_features(pts, labels, np.zeros((4, 3), np.uint8))
    np.testing.assert_allclose(f.column('distance_from_wall'), [1.5, 0.0], atol=1e-5)
    np.testing.assert_allclose(distance_from_wall(pts, np.zeros(3)), [2.0, 1.5, 1.0, 0.0],
                               atol=1e-5)


def test_organised_cloud_gets_the_hog_of_its_majority_cell():
    rng = np.random.default_rng(0)
    h, w = 48, 64
    image = rng.integers(0, 256, (h, w, 3)).astype(np.uint8)
    r, c = np.mgrid[0:h, 0:w]
    pts = np.stack([np.full((h, w), 2.0), (c - w / 2) * 0.01, 1.0 - r * 0.01], axis=-1)
    labels = np.full((h, w), -1)
    labels[20:28, 28:36] = 4          # pixels 20..27 -> cells round(p/8)-1 = 2 (rows 20..27)
    f = node_features(pts, labels, image)
    assert f.segment_ids.tolist() == [4]
    hog = hog_features(image)
    np.testing.assert_allclose(f.values[0, 20:51], hog[2, 3])  # cols 28..35 -> 3 (28..35)


def test_nan_and_unlabelled_points_are_ignored():
    pts = _rectangle()
    rgb = np.full((len(pts), 3), 200, np.uint8)
    ref = node_features(pts, np.zeros(len(pts), int), rgb)
    extra = np.concatenate([pts, [[np.nan, 0.0, 0.0], [9.0, 9.0, 9.0]]])
    labels = np.concatenate([np.zeros(len(pts), int), [0, -1]])
    rgb2 = np.concatenate([rgb, [[0, 0, 0], [0, 0, 0]]]).astype(np.uint8)
    got = node_features(extra, labels, rgb2)
    # The unlabelled far point still counts as "wall" for distance_from_wall.
    np.testing.assert_allclose(got.values[:, :51], ref.values[:, :51])


def test_stride_subsamples_organised_clouds():
    h, w = 40, 60
    r, c = np.mgrid[0:h, 0:w]
    pts = np.stack([np.full((h, w), 2.0), (c - w / 2) * 0.01, 1.0 - r * 0.01], axis=-1)
    labels = (c >= 30).astype(int)
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[..., 1] = 255
    full = node_features(pts, labels, rgb)
    half = node_features(pts, labels, rgb, stride=2)
    assert half.point_counts.tolist() == [h * w // 8, h * w // 8]
    np.testing.assert_allclose(half.centroids[:, 0], full.centroids[:, 0])
    np.testing.assert_allclose(half.column('HAvg'), 120.0)
    np.testing.assert_allclose(half.column('zExtent'), full.column('zExtent') - 0.01)


def test_without_colour_the_colour_and_hog_columns_are_nan():
    h, w = 40, 60
    r, c = np.mgrid[0:h, 0:w]
    pts = np.stack([np.full((h, w), 2.0), (c - w / 2) * 0.01, 1.0 - r * 0.01], axis=-1)
    f = node_features(pts, np.zeros((h, w), int), None)
    assert np.all(np.isnan(f.values[0, :13])) and np.all(np.isnan(f.values[0, 20:51]))
    assert np.all(np.isfinite(f.values[0, 13:20])) and np.isfinite(f.values[0, 51])


def test_empty_segmentation_gives_no_rows():
    f = node_features(np.zeros((5, 3)), np.full(5, -1), np.zeros((5, 3), np.uint8))
    assert len(f) == 0 and f.values.shape == (0, 52)


@pytest.mark.parametrize('args, match', [
    ((np.zeros((5, 4)), np.zeros(5, int), np.zeros((5, 4), np.uint8)), 'points'),
    ((np.zeros((5, 3)), np.zeros(4, int), np.zeros((5, 3), np.uint8)), 'labels'),
    ((np.zeros((5, 3)), np.zeros(5), np.zeros((5, 3), np.uint8)), 'labels'),
    ((np.zeros((5, 3)), np.zeros(5, int), np.zeros((4, 3), np.uint8)), 'rgb'),
    ((np.zeros((5, 3)), np.zeros(5, int), np.zeros((5, 3))), 'rgb'),
    ((np.zeros((5, 3), int), np.zeros(5, int), np.zeros((5, 3), np.uint8)), 'points'),
])
def test_bad_input_raises(args, match):
    with pytest.raises((ValueError, TypeError), match=match):
        node_features(*args)


def test_bad_viewpoint_and_stride_raise():
    args = (np.zeros((5, 3)), np.zeros(5, int), np.zeros((5, 3), np.uint8))
    with pytest.raises(ValueError, match='viewpoint'):
        node_features(*args, viewpoint=(0.0, 0.0))
    with pytest.raises(ValueError, match='stride'):
        node_features(*args, stride=0)


def _data_dir():
    env = os.environ.get('SHARED_DATA_DIR')
    return Path(env) if env else Path(__file__).resolve().parents[3] / '..' / 'shared' / 'data'


@pytest.mark.data
def test_names_match_the_cornell_column_header():
    path = _data_dir() / 'cornell_rgbd_scenes' / 'office_data_nodefeats.txt'
    if not path.is_file():
        pytest.skip(f'Cornell data not found at {path} (set SHARED_DATA_DIR)')
    header = [line[1:].strip() for line in path.read_text().splitlines() if line.startswith('#')]
    assert tuple(header[3:]) == NODE_FEATURE_NAMES
