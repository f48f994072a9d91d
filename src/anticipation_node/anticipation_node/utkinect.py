"""Loader for the UTKinect-Action3D real Kinect skeletons (Xia et al., 2012).

Each ``joints_sXX_eYY.txt`` row is a frame number then 20 joints x (x, y, z) in metres, in the
Kinect SDK joint order. The thesis (Sec. 3, line 762) describes a human by 15 body joints, the
OpenNI/NiTE skeleton of CAD-120; ``KINECT20_TO_THESIS15`` maps the 20 SDK joints onto those 15:

====================  ==========================
thesis joint (index)  Kinect SDK joint (index)
====================  ==========================
head (0)              Head (3)
neck (1)              ShoulderCenter (2)
torso (2)             Spine (1)
left shoulder (3)     ShoulderLeft (4)
left elbow (4)        ElbowLeft (5)
right shoulder (5)    ShoulderRight (8)
right elbow (6)       ElbowRight (9)
left hip (7)          HipLeft (12)
left knee (8)         KneeLeft (13)
right hip (9)         HipRight (16)
right knee (10)       KneeRight (17)
left hand (11)        HandLeft (7)
right hand (12)       HandRight (11)
left foot (13)        FootLeft (15)
right foot (14)       FootRight (19)
====================  ==========================

The order is that of CAD-60/CAD-120 and of ``scene_interfaces/msg/SkeletonFrame`` (JOINT_*).
HipCenter (0), the wrists (6, 10) and the ankles (14, 18) are dropped. Frame numbers count the
30 Hz colour stream, so the skeletons (about every second frame) are stamped ``frame / 30`` s;
rows that repeat a frame number are dropped (the first is kept).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "KINECT20_NAMES", "THESIS15_NAMES", "KINECT20_TO_THESIS15", "FRAME_RATE_HZ",
    "TORSO", "RIGHT_HAND", "LEFT_HAND", "RIGHT_SHOULDER", "RIGHT_ELBOW", "LEFT_SHOULDER",
    "LEFT_ELBOW", "ACTIONS",
    "Sequence", "ActionSegment", "to_thesis15", "load_sequence", "load_action_labels",
    "load_utkinect",
]

KINECT20_NAMES = (
    "HipCenter", "Spine", "ShoulderCenter", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft",
    "HandLeft", "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "KneeLeft",
    "AnkleLeft", "FootLeft", "HipRight", "KneeRight", "AnkleRight", "FootRight",
)
THESIS15_NAMES = (
    "head", "neck", "torso", "left_shoulder", "left_elbow", "right_shoulder", "right_elbow",
    "left_hip", "left_knee", "right_hip", "right_knee", "left_hand", "right_hand", "left_foot",
    "right_foot",
)
KINECT20_TO_THESIS15 = (3, 2, 1, 4, 5, 8, 9, 12, 13, 16, 17, 7, 11, 15, 19)
TORSO = 2
LEFT_SHOULDER, LEFT_ELBOW, LEFT_HAND = 3, 4, 11
RIGHT_SHOULDER, RIGHT_ELBOW, RIGHT_HAND = 5, 6, 12
FRAME_RATE_HZ = 30.0
ACTIONS = ("walk", "sitDown", "standUp", "pickUp", "carry", "throw", "push", "pull",
           "waveHands", "clapHands")


@dataclass(frozen=True)
class ActionSegment:
    """An action with its first and last frame number (inclusive)."""

    action: str
    start_frame: int
    end_frame: int


@dataclass(frozen=True)
class Sequence:
    """One UTKinect sequence.

    Attributes
    ----------
    name : str
        ``"s01_e01"`` etc.
    subject : int
        1..10.
    frames : (n,) int64
        Frame numbers (30 Hz counter), strictly increasing.
    joints : (n, 15, 3) float64, metres
        Thesis-15 joints in the Kinect camera frame.
    actions : tuple of ActionSegment
    """

    name: str
    subject: int
    frames: np.ndarray
    joints: np.ndarray
    actions: tuple

    @property
    def times_s(self) -> np.ndarray:
        """Frame stamps in seconds, shape (n,)."""
        return self.frames / FRAME_RATE_HZ


def to_thesis15(joints20: np.ndarray) -> np.ndarray:
    """Map Kinect SDK 20-joint skeletons to the thesis's 15 joints.

    Parameters
    ----------
    joints20 : (..., 20, 3) float, metres

    Returns
    -------
    (..., 15, 3) float64, metres
    """
    arr = np.asarray(joints20, dtype=np.float64)
    if arr.ndim < 2 or arr.shape[-2:] != (20, 3):
        raise ValueError(f"joints20: expected (..., 20, 3) metres, got {arr.shape}")
    return arr[..., list(KINECT20_TO_THESIS15), :]


def load_sequence(path) -> tuple:
    """Read one ``joints_*.txt`` file.

    Returns
    -------
    frames : (n,) int64
    joints20 : (n, 20, 3) float64, metres
    """
    data = np.loadtxt(path, dtype=np.float64)
    if data.ndim != 2 or data.shape[1] != 61:
        raise ValueError(f"path: expected rows of 61 numbers in {path}, got {data.shape}")
    frames = data[:, 0].astype(np.int64)
    _, first = np.unique(frames, return_index=True)
    keep = np.sort(first)
    frames, data = frames[keep], data[keep]
    order = np.argsort(frames, kind="stable")
    return frames[order], data[order, 1:].reshape(-1, 20, 3)


def load_action_labels(path) -> dict:
    """Parse ``actionLabel*.txt`` into ``{sequence name: (ActionSegment, ...)}``."""
    out, current = {}, None
    for line in Path(path).read_text().splitlines():
        line = line.strip()
        if not line:
            continue
        if re.fullmatch(r"s\d\d_e\d\d", line):
            current = line
            out[current] = []
            continue
        m = re.fullmatch(r"(\w+):\s*(\S+)\s+(\S+)", line)
        if m and current is not None:
            try:
                seg = ActionSegment(m.group(1), int(m.group(2)), int(m.group(3)))
            except ValueError:  # "NaN" marks an action that was not performed
                continue
            out[current].append(seg)
    return {k: tuple(v) for k, v in out.items()}


def load_utkinect(data_dir, modified_labels: bool = True) -> list:
    """Load all 20 UTKinect sequences as thesis-15 skeletons.

    Parameters
    ----------
    data_dir : str or Path
        Shared data folder holding ``utkinect/joints``.
    modified_labels : bool
        Use ``actionLabel_modified.txt`` (corrected frames) rather than ``actionLabel.txt``.

    Returns
    -------
    list of Sequence, sorted by name.
    """
    root = Path(data_dir) / "utkinect" / "joints"
    if not root.is_dir():
        raise FileNotFoundError(f"data_dir: expected {root} (UTKinect skeletons), not found")
    labels = load_action_labels(root / ("actionLabel_modified.txt" if modified_labels
                                        else "actionLabel.txt"))
    seqs = []
    for path in sorted(root.glob("joints_s*_e*.txt")):
        name = path.stem.replace("joints_", "")
        frames, j20 = load_sequence(path)
        seqs.append(Sequence(name=name, subject=int(name[1:3]), frames=frames,
                             joints=to_thesis15(j20), actions=labels.get(name, ())))
    return seqs
