import numpy as np
import pytest

from perception_node.colour import rgb_to_hsv
from perception_node.hog import (N_HOG, hog_at_cells, hog_features, pixel_to_hog_cell,
                                 segment_hog)


@pytest.mark.parametrize('rgb, hsv', [
    ((255, 0, 0), (0.0, 1.0, 1.0)), ((0, 255, 0), (120.0, 1.0, 1.0)),
    ((0, 0, 255), (240.0, 1.0, 1.0)), ((255, 255, 0), (60.0, 1.0, 1.0)),
    ((255, 0, 255), (300.0, 1.0, 1.0)), ((51, 51, 51), (0.0, 0.0, 0.2)),
    ((255, 0, 1), (360.0 - 60.0 / 255.0, 1.0, 1.0)), ((0, 0, 0), (0.0, 0.0, 0.0)),
    ((100, 50, 0), (30.0, 1.0, 100 / 255.0)),
])
def test_rgb_to_hsv_known_colours(rgb, hsv):
    np.testing.assert_allclose(rgb_to_hsv(np.array([rgb], dtype=np.uint8))[0], hsv, atol=1e-9)


def test_rgb_to_hsv_float_and_bad_input():
    np.testing.assert_allclose(rgb_to_hsv(np.array([0.0, 0.5, 1.0])), [210.0, 1.0, 1.0])
    with pytest.raises(ValueError, match='rgb'):
        rgb_to_hsv(np.array([2.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match='rgb'):
        rgb_to_hsv(np.zeros((4, 2), dtype=np.uint8))
    with pytest.raises(TypeError, match='rgb'):
        rgb_to_hsv(np.zeros((4, 3), dtype=np.int64))


_UU = [1.0000, 0.9397, 0.7660, 0.500, 0.1736, -0.1736, -0.5000, -0.7660, -0.9397]
_VV = [0.0000, 0.3420, 0.6428, 0.8660, 0.9848, 0.9848, 0.8660, 0.6428, 0.3420]


def _reference_hog(image):
    """Per-pixel transcription of the Felzenszwalb loops (slow, for checking)."""
    im = image.astype(np.float64) / 255.0
    im = im[..., ::-1]  # the original reads OpenCV's BGR image
    h, w = im.shape[:2]
    by, bx = int(np.floor(h / 8 + 0.5)), int(np.floor(w / 8 + 0.5))
    hist = np.zeros((by, bx, 18))
    for x in range(1, bx * 8 - 1):
        for y in range(1, by * 8 - 1):
            sx, sy = min(x, w - 2), min(y, h - 2)
            best = None
            for ch in range(3):
                dy = im[sy + 1, sx, ch] - im[sy - 1, sx, ch]
                dx = im[sy, sx + 1, ch] - im[sy, sx - 1, ch]
                v = dx * dx + dy * dy
                if best is None or v > best[0]:
                    best = (v, dx, dy)
            v, dx, dy = best
            best_dot, best_o = 0.0, 0
            for o in range(9):
                dot = _UU[o] * dx + _VV[o] * dy
                if dot > best_dot:
                    best_dot, best_o = dot, o
                elif -dot > best_dot:
                    best_dot, best_o = -dot, o + 9
            xp, yp = (x + 0.5) / 8 - 0.5, (y + 0.5) / 8 - 0.5
            ixp, iyp = int(np.floor(xp)), int(np.floor(yp))
            vx0, vy0 = xp - ixp, yp - iyp
            v = np.sqrt(v)
            for cy, wy in ((iyp, 1 - vy0), (iyp + 1, vy0)):
                for cx, wx in ((ixp, 1 - vx0), (ixp + 1, vx0)):
                    if 0 <= cy < by and 0 <= cx < bx:
                        hist[cy, cx, best_o] += wx * wy * v
    norm = ((hist[..., :9] + hist[..., 9:]) ** 2).sum(-1)
    out = np.zeros((by - 2, bx - 2, 31))
    for y in range(by - 2):
        for x in range(bx - 2):
            def n(r, c):
                return 1.0 / np.sqrt(norm[r, c] + norm[r + 1, c] + norm[r, c + 1]
                                     + norm[r + 1, c + 1] + 0.0001)
            ns = [n(y + 1, x + 1), n(y, x + 1), n(y + 1, x), n(y, x)]
            src = hist[y + 1, x + 1]
            t = [0.0] * 4
            for o in range(18):
                hs = [min(src[o] * nk, 0.2) for nk in ns]
                out[y, x, o] = 0.5 * sum(hs)
                t = [a + b for a, b in zip(t, hs)]
            for o in range(9):
                s = src[o] + src[o + 9]
                out[y, x, 18 + o] = 0.5 * sum(min(s * nk, 0.2) for nk in ns)
            out[y, x, 27:31] = [0.2357 * tk for tk in t]
    return out


@pytest.mark.parametrize('shape', [(40, 48), (37, 45)])
def test_hog_matches_a_transcription_of_the_original_loops(shape):
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, shape + (3,)).astype(np.uint8)
    # Smooth blobs as well as noise, so that every orientation occurs.
    image[::2] = image[::2] // 2
    ours = hog_features(image)
    ref = _reference_hog(image)
    assert ours.shape == ref.shape
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_hog_at_cells_equals_the_full_image():
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, (61, 77, 3)).astype(np.uint8)
    full = hog_features(image)
    rows, cols = np.meshgrid(np.arange(full.shape[0]), np.arange(full.shape[1]), indexing='ij')
    np.testing.assert_allclose(hog_at_cells(image, rows.ravel(), cols.ravel()),
                               full.reshape(-1, N_HOG), atol=1e-14)
    with pytest.raises(ValueError, match='cell'):
        hog_at_cells(image, [full.shape[0]], [0])


def test_hog_of_a_flat_image_is_zero_and_bounded_otherwise():
    assert np.all(hog_features(np.full((48, 64, 3), 90, np.uint8)) == 0.0)
    feats = hog_features(np.random.default_rng(2).integers(0, 256, (48, 64, 3)).astype(np.uint8))
    assert feats.shape == (4, 6, 31)
    assert feats[..., :27].max() <= 0.4 + 1e-12
    assert feats.min() >= 0.0


def test_vertical_edge_votes_horizontal_gradient_bins():
    image = np.zeros((48, 64, 3), np.uint8)
    image[:, 32:] = 255
    feats = hog_features(image)
    # Cells next to the edge: all energy in orientation 0 (gradient along +x)
    # and its contrast-insensitive twin 18.
    cell = feats[2, 2]
    assert cell[0] > 0.0 and cell[18] > 0.0
    assert np.all(np.delete(cell[:27], [0, 18]) == 0.0)


def test_pixel_to_hog_cell_rounds_like_c():
    rows, cols = pixel_to_hog_cell(np.array([0, 3, 4, 11, 12, 20]), np.array([8, 9, 16, 0, 1, 2]))
    assert rows.tolist() == [-1, -1, 0, 0, 1, 2]
    assert cols.tolist() == [0, 0, 1, -1, -1, -1]


def test_segment_hog_takes_the_cell_with_most_pixels():
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, (48, 64, 3)).astype(np.uint8)
    full = hog_features(image)
    labels = np.full((48, 64), -1)
    labels[12:20, 20:28] = 0     # 64 pixels -> cells (1..2, 2..3): most in (1, 2)? see below
    labels[30:46, 40:60] = 1
    labels[0:2, 0:2] = 2         # only in the dropped border
    out = segment_hog(image, labels, 3)
    for s in (0, 1):
        r, c = np.nonzero(labels == s)
        cr, cc = pixel_to_hog_cell(r, c)
        ok = (cr >= 0) & (cr < full.shape[0]) & (cc >= 0) & (cc < full.shape[1])
        counts = np.zeros(full.shape[:2], int)
        np.add.at(counts, (cr[ok], cc[ok]), 1)
        best = np.unravel_index(np.argmax(counts), counts.shape)
        np.testing.assert_allclose(out[s], full[best])
    assert np.all(np.isnan(out[2]))
