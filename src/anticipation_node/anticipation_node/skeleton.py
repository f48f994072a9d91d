"""High-dimensional human configurations h from 15-joint skeletons (thesis Sec. 6.1).

A configuration is the 14 non-torso joints relative to the torso, flattened: ``h`` has
D = 42 coordinates in metres. The torso (joint 2) is the root, carried separately, because the
GPLVM models the body's shape, not where it stands; a zero torso row would only add three
noise-free dimensions that distort the learned noise level ``1/beta``.
"""
from __future__ import annotations

import numpy as np

from .utkinect import TORSO, RIGHT_HAND, RIGHT_SHOULDER, RIGHT_ELBOW, LEFT_HAND

__all__ = ["N_JOINTS", "D_POSE", "NON_ROOT", "pose_vectors", "joints_from_pose",
           "joint_slice", "RIGHT_HAND_SLICE", "LEFT_HAND_SLICE", "RIGHT_ARM"]

N_JOINTS = 15
NON_ROOT = tuple(j for j in range(N_JOINTS) if j != TORSO)
D_POSE = 3 * len(NON_ROOT)


def joint_slice(joint: int) -> slice:
    """Slice of ``h`` holding the torso-relative position of ``joint`` (not the torso)."""
    if joint == TORSO or not 0 <= joint < N_JOINTS:
        raise ValueError(f"joint: expected a non-torso joint index in [0, 15), got {joint}")
    k = NON_ROOT.index(joint)
    return slice(3 * k, 3 * k + 3)


RIGHT_HAND_SLICE = joint_slice(RIGHT_HAND)
LEFT_HAND_SLICE = joint_slice(LEFT_HAND)
#: (shoulder, elbow, hand) slices of the right arm, for the inverse kinematics of Sec. 6.2.4
RIGHT_ARM = (joint_slice(RIGHT_SHOULDER), joint_slice(RIGHT_ELBOW), RIGHT_HAND_SLICE)


def pose_vectors(joints) -> tuple:
    """Split skeletons into torso-relative configurations and root positions.

    Parameters
    ----------
    joints : (n, 15, 3) float, metres

    Returns
    -------
    h : (n, 42) float64, metres
    root : (n, 3) float64, metres (torso positions)
    """
    arr = np.asarray(joints, dtype=np.float64)
    if arr.ndim != 3 or arr.shape[1:] != (N_JOINTS, 3):
        raise ValueError(f"joints: expected (n, 15, 3) metres, got {arr.shape}")
    root = arr[:, TORSO, :]
    rel = arr[:, list(NON_ROOT), :] - root[:, None, :]
    return rel.reshape(len(arr), D_POSE), root.copy()


def joints_from_pose(h, root) -> np.ndarray:
    """Inverse of ``pose_vectors``: (n, 42) and (n, 3) -> (n, 15, 3) metres.

    A single configuration (42,) with its root (3,) gives (1, 15, 3).
    """
    h = np.asarray(h, dtype=np.float64)
    root = np.asarray(root, dtype=np.float64)
    if h.shape[-1:] != (D_POSE,) or h.ndim > 2 or root.shape[-1:] != (3,) or root.ndim > 2:
        raise ValueError(f"h, root: expected (n, {D_POSE}) and (n, 3) metres, got {h.shape}, "
                         f"{root.shape}")
    h, root = h.reshape(-1, D_POSE), root.reshape(-1, 3)
    if len(h) != len(root):
        raise ValueError(f"h, root: expected the same number of rows, got {len(h)} and {len(root)}")
    out = np.empty((len(h), N_JOINTS, 3))
    out[:, TORSO] = root
    out[:, list(NON_ROOT)] = h.reshape(-1, len(NON_ROOT), 3) + root[:, None, :]
    return out
