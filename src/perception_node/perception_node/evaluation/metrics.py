"""Segmentation quality against ground-truth parts.

Two measures:

* purity: the fraction of segments whose points are at least 90 % one
  ground-truth part (the issue's measure);
* the region classification of Hoover et al., "An experimental comparison of
  range image segmentation algorithms", IEEE PAMI 18(7), 1996, with
  tolerance T (0.8 there): a part and a segment are a *correct detection*
  when each holds at least T of the other; a part is *over-segmented* when
  two or more segments each lie at least T inside it and together cover at
  least T of it; a segment is *under-segmented* (merges parts) when it covers
  at least T of each of two or more parts which together make up at least T
  of it; parts in none of these are *missed*, segments in none are *noise*.

Only points with a ground-truth part count; parts with fewer than
``min_part_points`` visible points are not scored (a sliver at the image
border cannot be segmented).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SegmentationScores(NamedTuple):
    """Counts for one or more frames (add them up with ``+`` via :func:`add`).

    Attributes
    ----------
    parts : int
        Scored ground-truth parts.
    correct, over, under, missed : int
        Parts by Hoover class (a part in an under-segmentation counts as
        under).
    segments : int
        Segments with at least one ground-truth point.
    pure : int
        Segments at least ``purity`` one part.
    noise : int
        Segments in no Hoover class.
    labelled_points, valid_points : int
        Points with a segment, and points with a ground-truth part.
    pure_points : int
        Points (with a part) in pure segments: purity weighted by size.
    """

    parts: int
    correct: int
    over: int
    under: int
    missed: int
    segments: int
    pure: int
    noise: int
    labelled_points: int
    valid_points: int
    pure_points: int


def add(a: SegmentationScores, b: SegmentationScores) -> SegmentationScores:
    """Sum two score tuples field by field."""
    return SegmentationScores(*(x + y for x, y in zip(a, b)))


def rates(s: SegmentationScores) -> dict:
    """Fractions: of parts (correct, over, under, missed), of segments (pure, noise), of points
    (coverage, pure90_points)."""
    p, g = max(s.parts, 1), max(s.segments, 1)
    return {'correct': s.correct / p, 'over': s.over / p, 'under': s.under / p,
            'missed': s.missed / p, 'pure90': s.pure / g, 'noise': s.noise / g,
            'coverage': s.labelled_points / max(s.valid_points, 1),
            'pure90_points': s.pure_points / max(s.labelled_points, 1),
            'segments': s.segments, 'parts': s.parts}


def _checked(labels, parts, purity):
    """Labels and parts flattened, after checking their shapes agree and purity is in (0, 1]."""
    labels = np.asarray(labels).ravel()
    parts = np.asarray(parts).ravel()
    if labels.shape != parts.shape:
        raise ValueError(f'labels, parts: expected equal shapes, got {labels.shape}, {parts.shape}')
    if not 0.0 < purity <= 1.0:
        raise ValueError(f'purity: expected (0, 1], got {purity!r}')
    return labels, parts


def score(labels, parts, tolerance=0.8, purity=0.9, min_part_points=200) -> SegmentationScores:
    """Score a segmentation of one frame.

    Parameters
    ----------
    labels : (...) int
        Segment per point, -1 for none.
    parts : (...) int, same shape
        Ground-truth part per point, -1 where there is none (no return).
    tolerance : float
        Hoover's T, in (0.5, 1].
    purity : float
        Fraction of one part that makes a segment pure.
    min_part_points : int
        Smaller parts are not scored (their points still count for purity).

    Returns
    -------
    SegmentationScores
    """
    if not 0.5 < tolerance <= 1.0:
        raise ValueError(f'tolerance: expected (0.5, 1], got {tolerance!r}')
    labels, parts = _checked(labels, parts, purity)
    gt = parts >= 0
    _, part_id = np.unique(parts[gt], return_inverse=True)
    seg_all = labels[gt]
    has_seg = seg_all >= 0
    _, seg_id = np.unique(seg_all[has_seg], return_inverse=True)
    n_parts = int(part_id.max(initial=-1)) + 1
    n_segs = int(seg_id.max(initial=-1)) + 1
    part_size = np.bincount(part_id, minlength=n_parts)       # all visible points of a part
    overlap = np.zeros((n_segs, n_parts), dtype=np.int64)
    np.add.at(overlap, (seg_id, part_id[has_seg]), 1)
    seg_size = overlap.sum(axis=1)
    is_pure = overlap.max(axis=1, initial=0) >= purity * seg_size
    pure = int(is_pure.sum())
    pure_points = int(seg_size[is_pure].sum())

    scored = part_size >= min_part_points
    with np.errstate(invalid='ignore', divide='ignore'):
        in_seg = overlap >= tolerance * seg_size[:, None]        # segment mostly inside part
        in_part = overlap >= tolerance * part_size[None, :]      # part mostly inside segment
    correct_pair = in_seg & in_part & (overlap > 0)
    part_class = np.zeros(n_parts, dtype=np.int8)   # 0 missed, 1 correct, 2 over, 3 under
    seg_used = np.zeros(n_segs, dtype=bool)
    correct_part = correct_pair.any(axis=0)
    part_class[correct_part] = 1
    seg_used |= correct_pair.any(axis=1)
    # Over-segmentation: >= 2 segments each >= T inside the part, together >= T of it.
    inside = in_seg & (overlap > 0)
    cover = (overlap * inside).sum(axis=0)
    over = (inside.sum(axis=0) >= 2) & (cover >= tolerance * part_size) & ~correct_part
    part_class[over] = 2
    seg_used |= (inside & over[None, :]).any(axis=1)
    # Under-segmentation: a segment holding >= T of each of >= 2 parts, together >= T of it.
    holds = in_part & (overlap > 0)
    held = (overlap * holds).sum(axis=1)
    under_seg = (holds.sum(axis=1) >= 2) & (held >= tolerance * seg_size) & ~seg_used
    seg_used |= under_seg
    under_part = (holds & under_seg[:, None]).any(axis=0) & (part_class == 0)
    part_class[under_part] = 3
    pc = part_class[scored]
    return SegmentationScores(
        parts=int(scored.sum()), correct=int(np.sum(pc == 1)), over=int(np.sum(pc == 2)),
        under=int(np.sum(pc == 3)), missed=int(np.sum(pc == 0)), segments=n_segs, pure=pure,
        noise=int(np.sum(~seg_used)), labelled_points=int(has_seg.sum()),
        valid_points=int(gt.sum()), pure_points=pure_points)


def part_recall(labels, parts, purity=0.9) -> dict:
    """How much of each ground-truth part its own segments find.

    Parameters
    ----------
    labels : (...) int
        Segment per point, -1 for none.
    parts : (...) int, same shape
        Ground-truth part per point, -1 where there is none.
    purity : float
        Fraction of one part that makes a segment that part's.

    Returns
    -------
    dict of part id -> (points, segments, covered)
        Its visible points, the segments at least ``purity`` this part, and the fraction of
        its points that lie in them (0 when no segment is this part's: the part is lost).
    """
    labels, parts = _checked(labels, parts, purity)
    out = {}
    seg_size = np.bincount(labels[labels >= 0])
    for part in np.unique(parts[parts >= 0]):
        mine = parts == part
        ids, counts = np.unique(labels[mine & (labels >= 0)], return_counts=True)
        own = counts >= purity * seg_size[ids]
        out[int(part)] = (int(mine.sum()), int(own.sum()), float(counts[own].sum() / mine.sum()))
    return out
