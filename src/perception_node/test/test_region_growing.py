import numpy as np
import pytest

from perception_node.region_growing import UNLABELLED, RegionGrowing, relabel_by_size
from perception_node.box_scenes import EYE, FLOOR_BOX, FLOOR_WALL, render_boxes

# Kinect-like geometry at half resolution: 320 x 240, focal length 290 px.
CAM = dict(width=320, height=240, fx=290.0)


def _purity_and_parts(labels, part):
    """Fraction of segments >= 90% one part, and the parts that own a segment."""
    owners, pure = set(), 0
    for s in range(labels.max() + 1):
        counts = np.bincount(part[labels == s] + 1)
        owners.add(int(np.argmax(counts)) - 1)
        pure += counts.max() >= 0.9 * counts.sum()
    return pure / max(labels.max() + 1, 1), owners


@pytest.mark.parametrize('stride', [1, 2, 3])
def test_floor_and_wall_give_two_segments(stride):
    pts, _, part = render_boxes(FLOOR_WALL, EYE, (3.0, 0.0, 0.5), noise=0.002, **CAM)
    rg = RegionGrowing(stride=stride, min_segment_size=150)
    labels = rg.fit_predict(pts, viewpoint=EYE)
    assert rg.n_segments_ == 2
    purity, owners = _purity_and_parts(labels, part)
    assert purity == 1.0 and owners == {0, 1}
    # Nearly all of both planes is covered (only the crease is left out).
    assert (labels >= 0).sum() > 0.9 * (part >= 0).sum()


def test_box_on_floor_gives_floor_and_one_segment_per_visible_face():
    pts, _, part = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), noise=0.001, **CAM)
    rg = RegionGrowing(stride=1, min_segment_size=150)
    labels = rg.fit_predict(pts, viewpoint=EYE)
    # The camera sees the floor, and the box's front face and top.
    assert rg.n_segments_ == 3
    normals = []
    for s in range(3):
        m = labels == s
        counts = np.bincount(part[m] + 1, minlength=3)
        assert counts.max() >= 0.99 * counts.sum()
        normals.append(np.nanmean(rg.normals_[m], axis=0))
    normals = np.array(normals)
    # Floor and box top face up, the front face faces the camera (-x).
    assert sum(n[2] > 0.95 for n in normals) == 2
    assert sum(n[0] < -0.95 for n in normals) == 1


def test_nans_are_ignored_and_unlabelled():
    pts, _, part = render_boxes(FLOOR_WALL, EYE, (3.0, 0.0, 0.5), noise=0.002, **CAM)
    holes = np.random.default_rng(1).random(pts.shape[:2]) < 0.25
    pts[holes] = np.nan
    rg = RegionGrowing(stride=2, min_segment_size=150)
    labels = rg.fit_predict(pts, viewpoint=EYE)
    assert np.all(labels[holes] == UNLABELLED)
    assert rg.n_segments_ == 2
    assert _purity_and_parts(labels, part) == (1.0, {0, 1})


def test_unorganised_cloud_in_any_order():
    pts, _, part = render_boxes(FLOOR_WALL, EYE, (3.0, 0.0, 0.5), noise=0.002, **CAM)
    flat, flat_part = pts.reshape(-1, 3), part.ravel()
    order = np.random.default_rng(2).permutation(len(flat))
    rg = RegionGrowing(voxel_size_m=0.03, radius_m=0.1, max_nn=16, min_segment_size=150)
    labels = rg.fit_predict(flat[order], viewpoint=EYE)
    assert labels.shape == (len(flat),)
    assert np.all(labels[~np.isfinite(flat[order, 0])] == UNLABELLED)
    assert rg.n_segments_ == 2
    assert _purity_and_parts(labels, flat_part[order]) == (1.0, {0, 1})


def test_segments_are_euclidean_continuous():
    # Two coplanar table tops 30 cm apart: same normal, but not continuous.
    boxes = [((1.5, -0.8, 0.7), (2.5, -0.15, 0.72), (200, 0, 0)),
             ((1.5, 0.15, 0.7), (2.5, 0.8, 0.72), (0, 200, 0))]
    pts, _, part = render_boxes(boxes, EYE, (2.0, 0.0, 0.7), **CAM)
    rg = RegionGrowing(stride=1, min_segment_size=150)
    labels = rg.fit_predict(pts, viewpoint=EYE)
    tops = [s for s in range(rg.n_segments_) if np.nanmean(rg.normals_[labels == s, 2]) > 0.95]
    assert len(tops) == 2
    assert {int(np.bincount(part[labels == s] + 1).argmax()) - 1 for s in tops} == {0, 1}


def test_min_and_max_segment_size():
    pts, _, part = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), **CAM)
    sizes = np.bincount(RegionGrowing(stride=1, min_segment_size=150).fit_predict(pts, EYE).ravel() + 1)[1:]
    floor, small = sizes.max(), sizes.min()
    rg = RegionGrowing(stride=1, min_segment_size=int(small) + 1)
    rg.fit(pts, EYE)
    assert rg.n_segments_ == len(sizes) - 1
    rg = RegionGrowing(stride=1, min_segment_size=150, max_segment_size=int(floor) - 1)
    labels = rg.fit_predict(pts, EYE)
    assert rg.n_segments_ == len(sizes) - 1
    assert np.all(labels[part == 0] == UNLABELLED)


def test_cluster_remainder_keeps_a_curved_object():
    # A sphere-like blob: every point is high curvature, so region growing
    # alone leaves it out; continuity clustering keeps it as one segment.
    r, c = np.mgrid[0:60, 0:60]
    x, y = (c - 30) * 0.004, (r - 30) * 0.004
    z = 1.5 - np.sqrt(np.clip(0.1 ** 2 - x ** 2 - y ** 2, 0.0, None))
    pts = np.stack([x, y, z], axis=-1)
    pts[x ** 2 + y ** 2 > 0.095 ** 2] = np.nan
    plain = RegionGrowing(stride=1, min_segment_size=50, curvature_threshold=0.001, window=7)
    assert plain.fit(pts).n_segments_ == 0
    rest = RegionGrowing(stride=1, min_segment_size=50, curvature_threshold=0.001, window=7,
                         cluster_remainder=True)
    assert rest.fit(pts).n_segments_ == 1


def test_empty_and_all_nan_clouds_give_no_segments():
    rg = RegionGrowing()
    assert rg.fit(np.zeros((0, 3))).n_segments_ == 0
    assert rg.labels_.shape == (0,)
    allnan = np.full((48, 64, 3), np.nan)
    assert rg.fit(allnan).n_segments_ == 0
    assert np.all(rg.labels_ == UNLABELLED)
    assert rg.fit(allnan.reshape(-1, 3)).n_segments_ == 0


def test_same_input_same_output():
    pts, _, _ = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), noise=0.002, **CAM)
    a = RegionGrowing().fit_predict(pts, EYE)
    b = RegionGrowing().fit_predict(pts.copy(), EYE)
    np.testing.assert_array_equal(a, b)


def test_float32_input_is_accepted():
    pts, _, _ = render_boxes(FLOOR_WALL, EYE, (3.0, 0.0, 0.5), **CAM)
    rg = RegionGrowing(min_segment_size=150)
    assert rg.fit(pts.astype(np.float32), EYE).n_segments_ == 2


def test_relabel_by_size_orders_by_first_point():
    labels, n = relabel_by_size(np.array([7, 7, -1, 3, 3, 3, 9]), 2, 10)
    assert n == 2
    assert labels.tolist() == [0, 0, -1, 1, 1, 1, -1]


@pytest.mark.parametrize('kwargs', [
    dict(angle_threshold_deg=0.0), dict(angle_threshold_deg=90.0), dict(curvature_threshold=0.5),
    dict(distance_threshold_m=0.0), dict(distance_threshold_quadratic=-1.0),
    dict(min_segment_size=0), dict(min_segment_size=10, max_segment_size=5),
    dict(min_segment_size=2.5), dict(stride=0), dict(window=4), dict(adaptive_range_m=0.0),
    dict(max_window_scale=0.5), dict(voxel_size_m=-0.1), dict(radius_m=0.0), dict(max_nn=2),
    dict(relaxed_curvature_threshold=0.5), dict(relaxed_angle_threshold_deg=0.0),
    dict(absorb_rounds=-1),
])
def test_bad_hyperparameters_raise_naming_them(kwargs):
    name = next(iter(kwargs)) if 'max_segment_size' not in kwargs else 'max_segment_size'
    with pytest.raises(ValueError, match=name):
        RegionGrowing(**kwargs).fit(np.zeros((10, 3)))


def test_bad_points_raise():
    with pytest.raises(ValueError, match='points'):
        RegionGrowing().fit(np.zeros((10, 4)))
    with pytest.raises(ValueError, match='points'):
        RegionGrowing().fit(np.zeros((2, 2, 2, 3)))
    with pytest.raises(TypeError, match='points'):
        RegionGrowing().fit(np.zeros((10, 3), dtype=np.int16))
    with pytest.raises(ValueError, match='viewpoint'):
        RegionGrowing().fit(np.zeros((10, 3)), viewpoint=(0.0, np.nan, 0.0))


def test_relaxed_pass_segments_a_small_curved_bump():
    # A 2 cm spherical cap on a plane, 4 mm pixels: neighbouring normals
    # differ by ~11 degrees, more than the first pass allows, less than the
    # relaxed pass's 15; the plane is unaffected.
    r, c = np.mgrid[0:80, 0:80]
    x, y = (c - 40) * 0.004, (r - 40) * 0.004
    pts = np.stack([x, y, 1.5 - np.sqrt(np.clip(0.02 ** 2 - x ** 2 - y ** 2, 0.0, None))], -1)
    bump = x ** 2 + y ** 2 < (0.95 * 0.02) ** 2
    plain = RegionGrowing(stride=1, window=3, min_segment_size=30).fit_predict(pts)
    assert np.all(plain[bump] == UNLABELLED)
    relaxed = RegionGrowing(stride=1, window=3, min_segment_size=30,
                            relaxed_curvature_threshold=0.1, relaxed_angle_threshold_deg=15.0)
    labels = relaxed.fit_predict(pts)
    assert np.mean(labels[bump] >= 0) > 0.8
    cap = x ** 2 + y ** 2 < 0.02 ** 2 + 1e-12
    for s in np.unique(labels[bump & (labels >= 0)]):
        assert np.mean(cap[labels == s]) >= 0.9
    plane = plain[~bump & (x ** 2 + y ** 2 > 0.03 ** 2)]
    np.testing.assert_array_equal(labels[~bump & (x ** 2 + y ** 2 > 0.03 ** 2)], plane)
