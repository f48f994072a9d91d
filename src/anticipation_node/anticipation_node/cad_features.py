"""Segment features from CAD-120's 2-D boxes (the observations L and H of Eq. 6.2).

What the data has is, per frame, one normalised box of the human and one of the first object.
The ATCRF features of Koppula et al. that need 3-D skeletons (joint locations and motion,
hand-object distances in metres) or object point clouds cannot be computed; these are their
2-D counterparts:

* human node ``H``: box centre and size, their change over the segment, speed (image units/s);
* object location node ``L``: the same for the object box;
* human-object relation: centre distance at start, middle, end; mean and final overlap (IoU);
  how much the object moves with the human (correlation of the two displacements);
* the segment duration in seconds;
* optionally, the class of the tracked object (``object_type`` of the video, e.g. ``bowl``,
  ``microwave``) as a one-hot vector (``object_type_features``): an observed object feature,
  as ATCRF's object node has, and the strongest cue of which affordances the object can take.

Boxes are used only through centres, sizes and differences, so the order of the four box
columns (see ``cad120.py``) does not matter.

The *human configuration* ``h`` of a segment, the high-dimensional node of the GP-LCRF, is the
human box resampled at ``N_CONFIG_SAMPLES`` evenly spaced times: the first box, then each later
box relative to the first (36 numbers, image units).
"""
from __future__ import annotations

import numpy as np

__all__ = ["N_FEATURES", "N_CONFIG_SAMPLES", "D_CONFIG", "segment_features",
           "human_configuration", "object_type_features", "FEATURE_NAMES"]

N_CONFIG_SAMPLES = 9
D_CONFIG = 4 * N_CONFIG_SAMPLES


def _centre_size(b):
    return np.stack([(b[:, 0] + b[:, 2]) / 2, (b[:, 1] + b[:, 3]) / 2], 1), \
        np.stack([np.abs(b[:, 2] - b[:, 0]), np.abs(b[:, 3] - b[:, 1])], 1)


def _iou(a, b):
    lo = np.maximum(np.minimum(a[:, :2], a[:, 2:]), np.minimum(b[:, :2], b[:, 2:]))
    hi = np.minimum(np.maximum(a[:, :2], a[:, 2:]), np.maximum(b[:, :2], b[:, 2:]))
    inter = np.prod(np.clip(hi - lo, 0, None), axis=1)
    area = lambda z: np.prod(np.abs(z[:, 2:] - z[:, :2]), axis=1)
    return inter / np.maximum(area(a) + area(b) - inter, 1e-9)


def _track_features(b, duration_s):
    c, s = _centre_size(b)
    disp = c[-1] - c[0]
    speed = np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1)) / duration_s if len(c) > 1 else 0.0
    return np.concatenate([c.mean(0), s.mean(0), disp, s[-1] - s[0], [speed]]), c


FEATURE_NAMES = tuple(
    [f"human_{n}" for n in ("cx", "cy", "w", "h", "dx", "dy", "dw", "dh", "speed")]
    + [f"object_{n}" for n in ("cx", "cy", "w", "h", "dx", "dy", "dw", "dh", "speed")]
    + ["dist_start", "dist_mid", "dist_end", "iou_mean", "iou_end", "co_motion", "duration_s"])
N_FEATURES = len(FEATURE_NAMES)


def segment_features(human_boxes, object_boxes, duration_s) -> np.ndarray:
    """Feature vector of one segment.

    Parameters
    ----------
    human_boxes, object_boxes : (n, 4) float, normalised image coordinates
    duration_s : float, seconds (> 0)

    Returns
    -------
    (N_FEATURES,) float64
    """
    hb = np.asarray(human_boxes, dtype=np.float64)
    ob = np.asarray(object_boxes, dtype=np.float64)
    if hb.ndim != 2 or hb.shape[1] != 4 or ob.shape != hb.shape or len(hb) == 0:
        raise ValueError(f"human_boxes, object_boxes: expected two (n, 4) arrays, got "
                         f"{hb.shape} and {ob.shape}")
    if not (np.all(np.isfinite(hb)) and np.all(np.isfinite(ob))):
        raise ValueError("human_boxes, object_boxes: contain NaN or inf")
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s: expected finite > 0 seconds, got {duration_s}")
    fh, ch = _track_features(hb, duration_s)
    fo, co = _track_features(ob, duration_s)
    d = np.linalg.norm(ch - co, axis=1)
    iou = _iou(hb, ob)
    vh, vo = np.diff(ch, axis=0), np.diff(co, axis=0)
    if len(vh):
        num = np.sum(vh * vo)
        den = np.sqrt(np.sum(vh * vh) * np.sum(vo * vo))
        co_motion = num / den if den > 1e-12 else 0.0
    else:
        co_motion = 0.0
    rel = [d[0], d[len(d) // 2], d[-1], iou.mean(), iou[-1], co_motion, duration_s]
    return np.concatenate([fh, fo, rel])


def human_configuration(human_boxes) -> np.ndarray:
    """High-dimensional human node ``h`` of a segment.

    Parameters
    ----------
    human_boxes : (n, 4) float, n >= 1, normalised image coordinates

    Returns
    -------
    (D_CONFIG,) float64, image units: the first box, then each later sample minus the first
    """
    hb = np.asarray(human_boxes, dtype=np.float64)
    if hb.ndim != 2 or hb.shape[1] != 4 or len(hb) == 0:
        raise ValueError(f"human_boxes: expected (n, 4), got {hb.shape}")
    if not np.all(np.isfinite(hb)):
        raise ValueError("human_boxes: contains NaN or inf")
    idx = np.linspace(0, len(hb) - 1, N_CONFIG_SAMPLES).round().astype(int)
    s = hb[idx]
    return np.concatenate([s[0], (s[1:] - s[0]).ravel()])


def object_type_features(object_type, object_types) -> np.ndarray:
    """One-hot object class of a video.

    Parameters
    ----------
    object_type : str or None
        The video's ``object_type`` (``cad120.Video``); ``None`` or a class not in
        ``object_types`` (an object never seen in training) gives all zeros.
    object_types : sequence of str
        The classes known to the model, in a fixed order.

    Returns
    -------
    (len(object_types),) float64
    """
    out = np.zeros(len(object_types))
    if object_type is not None and object_type in object_types:
        out[list(object_types).index(object_type)] = 1.0
    return out
