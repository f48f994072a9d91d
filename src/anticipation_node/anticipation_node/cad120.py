"""Loader for the CAD-120 labels and per-frame 2-D boxes in the shared data folder.

CAD-120 (Koppula et al., IJRR 2013) is the data set of thesis Sec. 6.3. What is available here
is the labelling (sub-activity and object-affordance per temporal segment) and, for 112 videos of
4 subjects (no "having meal"), per-frame normalised 2-D boxes of the human and of the first
object (``segments_with_2d_boxes.json.gz``). The 3-D skeletons and object point clouds of the
original data set are *not* available, which limits what features can be computed (see
``cad_features.py``).

Box layout. The README names the box columns ``[x0, y0, x1, y1]``. The values fit a standing
person only if the first and third columns are the vertical extent, so the loader does not
re-interpret them: features use only differences, centres and sizes of both axes, which are
invariant to that ambiguity.
"""
from __future__ import annotations

import gzip
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .data_paths import CAD120_BOXES

__all__ = [
    "SUB_ACTIVITIES",
    "AFFORDANCES",
    "HIGH_LEVEL_ACTIVITIES",
    "FRAME_RATE_HZ",
    "Segment",
    "Video",
    "load_cad120_boxes",
    "load_labeling",
    "LabelingRow",
]

SUB_ACTIVITIES = (
    "reaching", "moving", "pouring", "eating", "drinking", "opening", "placing", "closing",
    "scrubbing", "null", "cleaning",
)
AFFORDANCES = (
    "reachable", "movable", "pourable", "pourto", "containable", "drinkable", "openable",
    "placeable", "closeable", "scrubbable", "scrubber", "stationary", "cleanable",
)
HIGH_LEVEL_ACTIVITIES = (
    "making_cereal", "taking_medicine", "stacking_objects", "unstacking_objects",
    "microwaving_food", "picking_objects", "cleaning_objects", "taking_food", "arranging_objects",
)
#: CAD-120 was recorded at 30 frames per second (Koppula et al., IJRR 2013).
FRAME_RATE_HZ = 30.0


@dataclass(frozen=True)
class Segment:
    """One labelled temporal segment.

    Attributes
    ----------
    start, end : int
        First and last frame (inclusive), 30 Hz frame indices.
    sub_activity, affordance : int
        Indices into ``SUB_ACTIVITIES`` and ``AFFORDANCES``.
    human_boxes, object_boxes : (n, 4) float64
        Per-frame boxes in normalised image coordinates (0..1), ``n = end - start + 1``.
    """

    start: int
    end: int
    sub_activity: int
    affordance: int
    human_boxes: np.ndarray
    object_boxes: np.ndarray

    @property
    def duration_s(self) -> float:
        """Length of the segment in seconds."""
        return (self.end - self.start + 1) / FRAME_RATE_HZ


@dataclass(frozen=True)
class Video:
    """One CAD-120 video: a subject performing one high-level activity."""

    video_id: str
    subject: str
    high_level_activity: int
    object_type: str
    segments: tuple


def _boxes(raw, n: int, name: str) -> np.ndarray:
    arr = np.asarray(raw, dtype=np.float64).reshape(-1, 4)
    if arr.shape[0] != n:
        # A few segments have one box fewer than frames; pad by repeating the last box.
        if arr.shape[0] == 0:
            raise ValueError(f"{name}: segment has no boxes")
        pad = np.repeat(arr[-1:], max(n - arr.shape[0], 0), axis=0)
        arr = np.concatenate([arr, pad])[:n]
    return arr


def load_cad120_boxes(data_dir) -> list:
    """Load ``cad120/segments_with_2d_boxes.json.gz``.

    Parameters
    ----------
    data_dir : str or Path
        The shared data folder (holding ``cad120/``).

    Returns
    -------
    list of Video
        112 videos, segments in temporal order.

    Raises
    ------
    FileNotFoundError
        If the file is absent.
    """
    path = Path(data_dir) / CAD120_BOXES
    if not path.is_file():
        raise FileNotFoundError(f"data_dir: expected {path} (CAD-120 boxes), not found")
    with gzip.open(path, "rt") as fh:
        raw = json.load(fh)
    videos = []
    for v in raw:
        segs = []
        for s in sorted(v["segments"], key=lambda s: s["start"]):
            n = int(s["end"]) - int(s["start"]) + 1
            segs.append(Segment(
                start=int(s["start"]), end=int(s["end"]),
                sub_activity=int(s["sub_activity"]), affordance=int(s["object_affordance"]),
                human_boxes=_boxes(s["human_bboxes"], n, "human_bboxes"),
                object_boxes=_boxes(s["object_bboxes"], n, "object_bboxes"),
            ))
        videos.append(Video(video_id=str(v["video_id"]), subject=str(v["subject"]),
                            high_level_activity=int(v["high_level_activity"]),
                            object_type=str(v["object_type"]), segments=tuple(segs)))
    return videos


@dataclass(frozen=True)
class LabelingRow:
    """One row of ``labeling_*_sampled.txt``: a segment and the affordances of its objects."""

    video_id: str
    start: int
    end: int
    sub_activity: str
    affordances: tuple


def load_labeling(data_dir, which: str = "all") -> list:
    """Load ``cad120/labeling_<which>_sampled.txt`` (``which`` is ``"all"`` or ``"ijrr"``).

    Returns
    -------
    list of LabelingRow
    """
    if which not in ("all", "ijrr"):
        raise ValueError(f"which: expected 'all' or 'ijrr', got {which!r}")
    path = Path(data_dir) / "cad120" / f"labeling_{which}_sampled.txt"
    if not path.is_file():
        raise FileNotFoundError(f"data_dir: expected {path}, not found")
    rows = []
    for line in path.read_text().splitlines():
        parts = [p for p in line.strip().split(",") if p != ""]
        if len(parts) < 4:
            continue
        rows.append(LabelingRow(video_id=parts[0], start=int(parts[1]), end=int(parts[2]),
                                sub_activity=parts[3], affordances=tuple(parts[4:])))
    return rows
