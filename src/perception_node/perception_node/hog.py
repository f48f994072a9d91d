"""Felzenszwalb HOG, the 31 HOG columns of the Cornell segment features.

The Cornell RGB-D scene features (Koppula, Anand, Joachims and Saxena, NIPS
2011; the node features of thesis Eq. 2.1) describe each segment's
appearance by the HOG of the image cell where most of its pixels lie. The
HOG is that of Felzenszwalb, Girshick, McAllester and Ramanan (PAMI 2010,
``features.cc`` of their code, as ported into the Cornell feature code):

* 8x8-pixel cells; at each pixel the colour channel with the largest
  gradient, snapped to one of 18 signed orientations (20 degrees apart),
  votes its magnitude into the four nearest cells by bilinear weights;
* each cell's histogram is normalised by the energies of the four 2x2 cell
  blocks that contain it, every normalised value clipped at 0.2;
* per cell: 18 contrast-sensitive bins (0.5 x the sum of the four clipped
  normalisations), 9 contrast-insensitive bins (the same for the sum of
  opposite orientations) and 4 texture bins (0.2357 x the sum over the 18
  orientations of each clipped normalisation), 31 in all (the 32nd,
  "truncation", is always 0 and not part of the data set).

Cells on the image border have no full set of neighbours and are dropped,
as in the original: a 640 x 480 image has 80 x 60 cells and 78 x 58 HOG
cells.
"""
from __future__ import annotations

import numpy as np

#: Side of a HOG cell, pixels.
CELL_PX = 8
#: HOG bins per cell in the Cornell features.
N_HOG = 31
# Unit vectors of the first 9 orientations, rounded as in the original code.
_UU = np.array([1.0000, 0.9397, 0.7660, 0.500, 0.1736, -0.1736, -0.5000, -0.7660, -0.9397])
_VV = np.array([0.0000, 0.3420, 0.6428, 0.8660, 0.9848, 0.9848, 0.8660, 0.6428, 0.3420])
_EPS = 0.0001
# All 18 signed orientations, and the position of each in the order the
# original loop tries them (o, then o + 9, for o = 0 .. 8).
_U18 = np.concatenate([_UU, -_UU])
_V18 = np.concatenate([_VV, -_VV])
_VISIT = np.concatenate([2 * np.arange(9), 2 * np.arange(9) + 1])


def hog_features(image) -> np.ndarray:
    """Felzenszwalb HOG of an image.

    Parameters
    ----------
    image : (h, w, 3) uint8 or float
        Colour image (uint8 is scaled to [0, 1]); the channel order does not
        change the result except for exact ties between channels, which go
        to the first channel in B, G, R order, as in the Cornell code (it
        passes OpenCV's BGR image).

    Returns
    -------
    (h_cells - 2, w_cells - 2, 31) float64
        HOG per interior cell, ``h_cells = round(h / 8)``, ``w_cells =
        round(w / 8)``.
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f'image: expected (h, w, 3) colour, got shape {image.shape}')
    if image.dtype == np.uint8:
        # Integer differences are exact and fast; magnitudes are scaled to
        # the [0, 1] image of the original at the end.
        planes = np.ascontiguousarray(np.moveaxis(image, 2, 0), dtype=np.int32)
        scale = 1.0 / 255.0
    elif np.issubdtype(image.dtype, np.floating):
        planes = np.ascontiguousarray(np.moveaxis(image, 2, 0), dtype=np.float64)
        scale = 1.0
    else:
        raise TypeError(f'image: expected uint8 or float, got dtype {image.dtype}')
    h, w = image.shape[:2]
    cells_y = int(np.floor(h / CELL_PX + 0.5))
    cells_x = int(np.floor(w / CELL_PX + 0.5))
    out_y, out_x = max(cells_y - 2, 0), max(cells_x - 2, 0)
    if h < 3 or w < 3 or out_y == 0 or out_x == 0:
        return np.zeros((out_y, out_x, N_HOG))
    # Central differences at pixels 1 .. h-2, 1 .. w-2, by slicing; keep the
    # channel with the largest gradient (the first on ties, B, G, R order).
    best_v = best_dx = best_dy = None
    for ch in (2, 1, 0):
        c = planes[ch]
        dy = c[2:, 1:-1] - c[:-2, 1:-1]
        dx = c[1:-1, 2:] - c[1:-1, :-2]
        v = dx * dx + dy * dy
        if best_v is None:
            best_v, best_dx, best_dy = v, dx, dy
        else:
            take = v > best_v
            np.copyto(best_v, v, where=take)
            np.copyto(best_dx, dx, where=take)
            np.copyto(best_dy, dy, where=take)
    # Voting pixels are 1 .. visible-2 (visible = cells * 8); beyond the
    # image the original clamps to pixel h-2 (w-2), i.e. row (col) h-3 of
    # the difference images.
    vis_y, vis_x = cells_y * CELL_PX, cells_x * CELL_PX
    ys = np.minimum(np.arange(1, vis_y - 1), h - 2) - 1
    xs = np.minimum(np.arange(1, vis_x - 1), w - 2) - 1
    if len(ys) != best_v.shape[0] or len(xs) != best_v.shape[1] or ys[-1] != len(ys) - 1 \
            or xs[-1] != len(xs) - 1:
        best_v, best_dx, best_dy = (a[ys][:, xs] for a in (best_v, best_dx, best_dy))
    best_o = _orientation(best_dx, best_dy, best_v)
    mag = np.sqrt(best_v) * scale
    # Bilinear votes into the four nearest cells. The weights are separable:
    # vote along x with one bincount per neighbour column into a (rows,
    # cells_x + 2, 18) table (a one-cell margin, so no vote needs a range
    # check), then along y with a (cells_y + 2, rows) weight matrix.
    yp = (np.arange(1, vis_y - 1) + 0.5) / CELL_PX - 0.5
    xp = (np.arange(1, vis_x - 1) + 0.5) / CELL_PX - 0.5
    iyp, ixp = np.floor(yp).astype(np.intp), np.floor(xp).astype(np.intp)
    vy0, vx0 = yp - iyp, xp - ixp
    rows, pw = len(yp), cells_x + 2
    flat = (np.arange(rows)[:, None] * (pw * 18) + (ixp + 1)[None, :] * 18 + best_o).ravel()
    n_bins = rows * pw * 18
    by_x = np.bincount(flat, weights=(mag * (1.0 - vx0)[None, :]).ravel(), minlength=n_bins)
    by_x += np.bincount(flat + 18, weights=(mag * vx0[None, :]).ravel(), minlength=n_bins)
    by_x = by_x.reshape(rows, pw * 18)
    # Rows of equal iyp are contiguous: sum each run with reduceat.
    starts = np.flatnonzero(np.r_[True, iyp[1:] != iyp[:-1]])
    cell_of_run = iyp[starts] + 1
    hist = np.zeros((cells_y + 2, pw * 18))
    hist[cell_of_run] += np.add.reduceat(by_x * (1.0 - vy0)[:, None], starts, axis=0)
    hist[cell_of_run + 1] += np.add.reduceat(by_x * vy0[:, None], starts, axis=0)
    hist = hist.reshape(cells_y + 2, pw, 18)[1:-1, 1:-1]
    energy = ((hist[..., :9] + hist[..., 9:]) ** 2).sum(axis=-1)
    # Energies of the 2x2 blocks whose top-left cell is (y, x).
    block = energy[:-1, :-1] + energy[1:, :-1] + energy[:-1, 1:] + energy[1:, 1:]
    # For interior cell (y+1, x+1): the four blocks at (y+1, x+1), (y, x+1),
    # (y+1, x) and (y, x), in the original's order n1 .. n4.
    norms = [1.0 / np.sqrt(block[1:out_y + 1, 1:out_x + 1] + _EPS),
             1.0 / np.sqrt(block[0:out_y, 1:out_x + 1] + _EPS),
             1.0 / np.sqrt(block[1:out_y + 1, 0:out_x] + _EPS),
             1.0 / np.sqrt(block[0:out_y, 0:out_x] + _EPS)]
    src = hist[1:out_y + 1, 1:out_x + 1]
    return _cell_features(src, norms)


def pixel_to_hog_cell(rows, cols):
    """HOG cell of each pixel, as the Cornell code assigns it.

    Parameters
    ----------
    rows, cols : (n,) int
        Pixel coordinates.

    Returns
    -------
    cell_rows, cell_cols : (n,) int
        ``round(p / 8) - 1`` (halves rounded up, as C's ``round``); this is
        half a cell off the cell's own pixels, a quirk of the original that
        the data set carries. Callers drop cells outside the HOG grid.
    """
    rows = np.asarray(rows)
    cols = np.asarray(cols)
    return (np.floor(rows / CELL_PX + 0.5).astype(np.intp) - 1,
            np.floor(cols / CELL_PX + 0.5).astype(np.intp) - 1)


def segment_hog(image, labels, n_segments, stride=1):
    """HOG of each segment: that of the cell holding most of its pixels.

    Parameters
    ----------
    image : (h, w, 3) uint8 or float
        The colour image.
    labels : (h // stride, w // stride) int, rounded up
        Segment id per pixel of ``image[::stride, ::stride]``, -1 for none.
    n_segments : int
        Segments are 0 .. n_segments - 1.
    stride : int
        ``labels`` covers every ``stride``-th row and column of the image
        (the cell counts are then estimated from those pixels).

    Returns
    -------
    (n_segments, 31) float64
        NaN for a segment with no pixel in the HOG grid. Ties between cells
        go to the first in row-major order, as in the original.
    """
    image = np.asarray(image)
    labels = np.asarray(labels)
    h, w = image.shape[:2]
    if labels.shape != image[::stride, ::stride].shape[:2]:
        raise ValueError(f'labels: expected shape {image[::stride, ::stride].shape[:2]} for a '
                         f'{w} x {h} image at stride {stride}, got {labels.shape}')
    hy = int(np.floor(h / CELL_PX + 0.5)) - 2
    hx = int(np.floor(w / CELL_PX + 0.5)) - 2
    out = np.full((n_segments, N_HOG), np.nan)
    if n_segments == 0 or hy <= 0 or hx <= 0:
        return out
    r, c = np.nonzero(labels >= 0)
    seg = labels[r, c]
    cr, cc = pixel_to_hog_cell(r * stride, c * stride)
    ok = (cr >= 0) & (cr < hy) & (cc >= 0) & (cc < hx)
    seg, cell = seg[ok], cr[ok] * hx + cc[ok]
    counts = np.bincount(seg * (hy * hx) + cell, minlength=n_segments * hy * hx)
    counts = counts.reshape(n_segments, hy * hx)
    best = np.argmax(counts, axis=1)  # first maximum: row-major tie-break
    has = counts[np.arange(n_segments), best] > 0
    if np.any(has):
        out[has] = hog_at_cells(image, best[has] // hx, best[has] % hx)
    return out


def hog_at_cells(image, cell_rows, cell_cols) -> np.ndarray:
    """Felzenszwalb HOG of a few cells only, equal to :func:`hog_features` there.

    A segment's HOG is that of one cell, so a frame needs a few dozen of the
    4,524 cells of a 640 x 480 image; each needs only the 34 x 34 pixels
    around it (its 3 x 3 neighbouring cells, their bilinear support and a
    one-pixel gradient margin). Computing those patches alone is several
    times cheaper than the whole image.

    Parameters
    ----------
    image : (h, w, 3) uint8 or float
        As for :func:`hog_features`.
    cell_rows, cell_cols : (k,) int
        Interior HOG cells (indices into the output of :func:`hog_features`).

    Returns
    -------
    (k, 31) float64
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f'image: expected (h, w, 3) colour, got shape {image.shape}')
    if image.dtype == np.uint8:
        scale = 1.0 / 255.0
        planes = np.ascontiguousarray(np.moveaxis(image, 2, 0), dtype=np.int32)
    elif np.issubdtype(image.dtype, np.floating):
        scale = 1.0
        planes = np.ascontiguousarray(np.moveaxis(image, 2, 0), dtype=np.float64)
    else:
        raise TypeError(f'image: expected uint8 or float, got dtype {image.dtype}')
    h, w = image.shape[:2]
    cells_y = int(np.floor(h / CELL_PX + 0.5))
    cells_x = int(np.floor(w / CELL_PX + 0.5))
    out_y, out_x = cells_y - 2, cells_x - 2
    oy = np.asarray(cell_rows, dtype=np.intp).ravel()
    ox = np.asarray(cell_cols, dtype=np.intp).ravel()
    if oy.shape != ox.shape:
        raise ValueError(f'cell_rows, cell_cols: expected equal shapes, got {oy.shape}, {ox.shape}')
    if len(oy) == 0:
        return np.zeros((0, N_HOG))
    if h < 3 or w < 3 or out_y <= 0 or out_x <= 0 or oy.min() < 0 or ox.min() < 0 \
            or oy.max() >= out_y or ox.max() >= out_x:
        raise ValueError(f'cell_rows, cell_cols: expected cells inside the {max(out_y, 0)} x '
                         f'{max(out_x, 0)} HOG grid of a {w} x {h} image')
    span = 4 * CELL_PX  # voting pixels 8*oy - 4 .. 8*oy + 27 feed cells oy .. oy + 2
    t = np.arange(span)
    y = CELL_PX * oy[:, None] - CELL_PX // 2 + t[None, :]   # (k, 32)
    x = CELL_PX * ox[:, None] - CELL_PX // 2 + t[None, :]
    vis_y, vis_x = cells_y * CELL_PX, cells_x * CELL_PX
    vote_y = (y >= 1) & (y <= vis_y - 2)
    vote_x = (x >= 1) & (x <= vis_x - 2)
    gy = np.clip(y, 1, h - 2)
    gx = np.clip(x, 1, w - 2)
    yy, xx = gy[:, :, None], gx[:, None, :]
    best_v = best_dx = best_dy = None
    for ch in (2, 1, 0):
        c = planes[ch]
        dy = c[yy + 1, xx] - c[yy - 1, xx]
        dx = c[yy, xx + 1] - c[yy, xx - 1]
        v = dx * dx + dy * dy
        if best_v is None:
            best_v, best_dx, best_dy = v, dx, dy
        else:
            take = v > best_v
            np.copyto(best_v, v, where=take)
            np.copyto(best_dx, dx, where=take)
            np.copyto(best_dy, dy, where=take)
    best_o = _orientation(best_dx, best_dy, best_v)
    mag = np.sqrt(best_v) * scale * (vote_y[:, :, None] & vote_x[:, None, :])
    # The same bilinear pattern for every patch: local cell offsets -1 .. 2
    # (stored with a margin as 0 .. 4) and weights of the 32 pixel offsets.
    pos = (t - CELL_PX // 2 + 0.5) / CELL_PX - 0.5
    base_cell = np.floor(pos).astype(np.intp) + 1
    w0 = pos - np.floor(pos)
    k = len(oy)
    n_local = 5
    idx = ((np.arange(k)[:, None, None] * n_local + base_cell[None, :, None]) * n_local
           + base_cell[None, None, :]) * 18 + best_o
    n_bins = k * n_local * n_local * 18
    hist = np.zeros(n_bins)
    for dyc, wy in ((0, 1.0 - w0), (1, w0)):
        for dxc, wx in ((0, 1.0 - w0), (1, w0)):
            weight = mag * wy[None, :, None] * wx[None, None, :]
            hist += np.bincount((idx + (dyc * n_local + dxc) * 18).ravel(), weights=weight.ravel(),
                                minlength=n_bins)
    # Local cells 1 .. 3 are the image cells oy .. oy + 2.
    hist = hist.reshape(k, n_local, n_local, 18)[:, 1:4, 1:4]
    energy = ((hist[..., :9] + hist[..., 9:]) ** 2).sum(axis=-1)            # (k, 3, 3)
    block = energy[:, :-1, :-1] + energy[:, 1:, :-1] + energy[:, :-1, 1:] + energy[:, 1:, 1:]
    norms = [1.0 / np.sqrt(block[:, 1, 1] + _EPS), 1.0 / np.sqrt(block[:, 0, 1] + _EPS),
             1.0 / np.sqrt(block[:, 1, 0] + _EPS), 1.0 / np.sqrt(block[:, 0, 0] + _EPS)]
    src = hist[:, 1, 1]                                                       # (k, 18)
    return _cell_features(src, norms)


def _cell_features(src, norms):
    """The 31 features of cells from their histograms (..., 18) and 4 block norms (...)."""
    feat = np.zeros(src.shape[:-1] + (N_HOG,))
    texture = []
    for n in norms:
        clipped = np.minimum(src * n[..., None], 0.2)
        feat[..., :18] += 0.5 * clipped
        texture.append(0.2357 * clipped.sum(axis=-1))
    unsigned = src[..., :9] + src[..., 9:]
    for n in norms:
        feat[..., 18:27] += 0.5 * np.minimum(unsigned * n[..., None], 0.2)
    feat[..., 27:31] = np.stack(texture, axis=-1)
    return feat


def _orientation(dx, dy, v):
    """Index 0 .. 17 of the orientation of largest dot product, as the original picks it.

    The nearest direction by angle is the answer up to the rounding of the
    original's constants, so only it and its neighbour on the far side of
    the gradient's angle are compared exactly, with the original's
    tie-break (first in its visiting order o, o + 9, o + 1, ...). A zero
    gradient keeps the original's initial orientation 0.
    """
    theta = np.arctan2(dy, dx).astype(np.float64) * (9.0 / np.pi)  # units of 20 degrees
    near = np.floor(theta + 0.5)
    cand_a = near.astype(np.intp) % 18
    cand_b = np.where(theta >= near, cand_a + 1, cand_a - 1) % 18
    dot_a = _U18[cand_a] * dx + _V18[cand_a] * dy
    dot_b = _U18[cand_b] * dx + _V18[cand_b] * dy
    take_b = (dot_b > dot_a) | ((dot_b == dot_a) & (_VISIT[cand_b] < _VISIT[cand_a]))
    best_o = np.where(take_b, cand_b, cand_a)
    best_o[v == 0] = 0
    return best_o
