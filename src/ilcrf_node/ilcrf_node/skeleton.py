"""The 15-joint human skeleton of Sec. 3.1 and the UTKinect-Action3D reader.

The thesis clusters the 15-joint skeletons of the Cornell Activity Dataset-60
(OpenNI/NITE joints) into six pose types (Sec. 3.1, Fig. 3.1).  The data we
have are the UTKinect-Action3D skeletons (Kinect SDK, 20 joints), so each frame
is reduced to the same 15 joints, in the CAD-60/OpenNI order of
``scene_interfaces/msg/SkeletonFrame``, by the one mapping of the project,
``anticipation_node.utkinect.KINECT20_TO_THESIS15`` (its module docstring has
the table; anticipation_node learns its skeleton model from the same data).
Dropped: HipCenter (0), WristLeft (6), WristRight (10), AnkleLeft (14),
AnkleRight (18); NITE has no wrist or ankle joints and its torso joint is the
spine joint.  "Left" is the subject's left, as in both SDKs.  The shared data
folder and the label file read are also anticipation_node's
(``anticipation_node.data_paths``).

Every frame is expressed in a canonical body frame: z up with z = 0 on the
floor, origin under the pelvis (mid-point of the two hips), the body facing +x
and its left side towards +y.  The up direction and the floor of each sequence
are estimated from the sequence itself (the camera is tilted and its height
unknown): up is the median torso direction (hip centre to shoulder centre) and
the floor is the 2nd percentile of the foot heights along it.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from anticipation_node.data_paths import UTKINECT_LABELS, default_data_dir
from anticipation_node.utkinect import (ACTIONS, KINECT20_NAMES, KINECT20_TO_THESIS15,
                                        THESIS15_NAMES, to_thesis15)

__all__ = ['JOINT_NAMES', 'N_JOINTS', 'JOINT', 'UTKINECT_TO_15', 'BONES', 'ACTIONS',
           'UTKINECT_LABELS', 'default_data_dir', 'read_utkinect_sequence', 'read_action_labels',
           'canonical_frame', 'to_body_frame', 'load_utkinect_poses']

JOINT_NAMES = THESIS15_NAMES
N_JOINTS = len(JOINT_NAMES)
JOINT = {name: i for i, name in enumerate(JOINT_NAMES)}

#: For each of the 15 joints, its column (0-19) in a UTKinect/Kinect SDK row.
UTKINECT_TO_15 = np.array(KINECT20_TO_THESIS15)
UTKINECT_HIP_CENTER = KINECT20_NAMES.index('HipCenter')
UTKINECT_SHOULDER_CENTER = KINECT20_NAMES.index('ShoulderCenter')
UTKINECT_FEET = [KINECT20_NAMES.index('FootLeft'), KINECT20_NAMES.index('FootRight')]

#: Bones as (parent, child) index pairs of the 15-joint skeleton, for drawing
#: and for the collision points sampled along the limbs (Sec. 3.3.3).
BONES = (
    (JOINT['head'], JOINT['neck']),
    (JOINT['neck'], JOINT['torso']),
    (JOINT['neck'], JOINT['left_shoulder']),
    (JOINT['left_shoulder'], JOINT['left_elbow']),
    (JOINT['left_elbow'], JOINT['left_hand']),
    (JOINT['neck'], JOINT['right_shoulder']),
    (JOINT['right_shoulder'], JOINT['right_elbow']),
    (JOINT['right_elbow'], JOINT['right_hand']),
    (JOINT['torso'], JOINT['left_hip']),
    (JOINT['left_hip'], JOINT['left_knee']),
    (JOINT['left_knee'], JOINT['left_foot']),
    (JOINT['torso'], JOINT['right_hip']),
    (JOINT['right_hip'], JOINT['right_knee']),
    (JOINT['right_knee'], JOINT['right_foot']),
    (JOINT['left_hip'], JOINT['right_hip']),
)


def read_utkinect_sequence(path):
    """Read one UTKinect ``joints_sXX_eYY.txt`` file.

    Parameters
    ----------
    path : str or Path
        The text file: one row per frame, the frame number then 20 joints x
        (x, y, z) in metres, Kinect camera coordinates.

    Returns
    -------
    frames : (f,) int64
        Frame numbers.
    joints : (f, 20, 3) float64, metres
        Camera-frame joint positions.
    """
    rows = np.loadtxt(path, dtype=np.float64, ndmin=2)
    if rows.shape[1] != 61:
        raise ValueError(f'path: expected rows of 61 numbers (frame + 20 joints x 3), '
                         f'got {rows.shape[1]} in {path}')
    return rows[:, 0].astype(np.int64), rows[:, 1:].reshape(-1, 20, 3)


def read_action_labels(path):
    """Parse ``actionLabel.txt`` into ``{sequence: {action: (start, end)}}`` frame numbers."""
    labels = {}
    current = None
    for line in Path(path).read_text().splitlines():
        line = line.strip()
        if not line:
            continue
        match = re.fullmatch(r'(\w+):\s*(\d+)\s+(\d+)', line)
        if match and current is not None:
            labels[current][match.group(1)] = (int(match.group(2)), int(match.group(3)))
        elif re.fullmatch(r's\d+_e\d+', line):
            current = line
            labels[current] = {}
    return labels


def canonical_frame(joints20):
    """Estimate a sequence's up direction and floor (see the module docstring).

    Parameters
    ----------
    joints20 : (f, 20, 3) float64, metres
        One sequence in camera coordinates.

    Returns
    -------
    up : (3,) float64
        Unit up vector in camera coordinates.
    floor : float
        Height of the floor along ``up`` (metres).
    """
    joints20 = np.asarray(joints20, dtype=np.float64)
    if joints20.ndim != 3 or joints20.shape[1:] != (20, 3):
        raise ValueError(f'joints20: expected (f, 20, 3) metres, got {joints20.shape}')
    torso = joints20[:, UTKINECT_SHOULDER_CENTER] - joints20[:, UTKINECT_HIP_CENTER]
    torso /= np.linalg.norm(torso, axis=1, keepdims=True) + 1e-12
    up = np.median(torso, axis=0)
    up /= np.linalg.norm(up)
    feet = joints20[:, UTKINECT_FEET] @ up
    return up, float(np.percentile(feet, 2.0))


def to_body_frame(joints20, up, floor):
    """Map camera-frame skeletons to the canonical 15-joint body frame.

    Parameters
    ----------
    joints20 : (f, 20, 3) float64, metres
    up : (3,) float64
    floor : float, metres

    Returns
    -------
    (f, 15, 3) float64, metres
        Joints with z above the floor, the pelvis above the origin, facing +x.
    """
    j15 = to_thesis15(joints20)
    if j15.ndim != 3:
        raise ValueError(f'joints20: expected (f, 20, 3) metres, got {np.shape(joints20)}')
    left = 0.5 * (j15[:, JOINT['left_hip']] + j15[:, JOINT['left_shoulder']])
    right = 0.5 * (j15[:, JOINT['right_hip']] + j15[:, JOINT['right_shoulder']])
    # facing = (left - right) x up: the body's forward direction.
    forward = np.cross(left - right, up)
    forward -= np.outer(forward @ up, up)
    forward /= np.linalg.norm(forward, axis=1, keepdims=True) + 1e-12
    lateral = np.cross(up, forward)
    pelvis = 0.5 * (j15[:, JOINT['left_hip']] + j15[:, JOINT['right_hip']])
    rel = j15 - pelvis[:, None, :]
    out = np.empty_like(j15)
    out[..., 0] = np.einsum('fjk,fk->fj', rel, forward)
    out[..., 1] = np.einsum('fjk,fk->fj', rel, lateral)
    out[..., 2] = j15 @ up - floor
    return out


def load_utkinect_poses(data_dir=None, actions=ACTIONS, step=1):
    """Load every labelled UTKinect frame as a canonical 15-joint skeleton.

    Parameters
    ----------
    data_dir : path, optional
        The shared data folder (holding ``utkinect/joints``); default
        :func:`default_data_dir`.
    actions : sequence of str
        Keep frames inside these labelled action segments
        (``UTKINECT_LABELS``: ``utkinect/joints/actionLabel_modified.txt``).
    step : int
        Keep every ``step``-th frame.

    Returns
    -------
    poses : (n, 15, 3) float64, metres
    action_index : (n,) int64
        Index into ``actions`` of each frame's action.
    """
    label_path = Path(default_data_dir() if data_dir is None else data_dir) / UTKINECT_LABELS
    root = label_path.parent
    if not root.is_dir():
        raise FileNotFoundError(f'data_dir: no UTKinect skeletons under {root}')
    labels = read_action_labels(label_path)
    poses, action_index = [], []
    for seq in sorted(labels):
        frames, joints = read_utkinect_sequence(root / f'joints_{seq}.txt')
        up, floor = canonical_frame(joints)
        body = to_body_frame(joints, up, floor)
        for a, action in enumerate(actions):
            if action not in labels[seq]:
                continue
            start, end = labels[seq][action]
            keep = np.flatnonzero((frames >= start) & (frames <= end))[::step]
            poses.append(body[keep])
            action_index.append(np.full(keep.size, a, dtype=np.int64))
    return np.concatenate(poses), np.concatenate(action_index)
