"""Uniformly resampled skeleton sequences and a library of observed motion windows.

The library is where futures are sampled from (Sec. 6.2.4, "we sample human configurations
... toward reach and move targets"): every anchor frame of the training sequences stores its
recent hand motion (to match against an observed history) and what the hand and the torso did
afterwards (a candidate future hand trajectory, i.e. a sequence of hand targets).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skeleton import pose_vectors, RIGHT_HAND_SLICE
from .trajectory import resample

__all__ = ["RATE_HZ", "UniformSequence", "to_uniform", "MotionLibrary"]

#: Working rate of the trajectory code: the UTKinect skeleton rate (about every second 30 Hz frame).
RATE_HZ = 15.0


@dataclass(frozen=True)
class UniformSequence:
    """A skeleton sequence on a uniform ``RATE_HZ`` grid.

    Attributes
    ----------
    times : (n,) float, seconds
    poses : (n, 42) float, metres, torso-relative configurations
    roots : (n, 3) float, metres, torso positions
    group : int
        Subject (used to keep a subject's own motions out of its candidates).
    labels : (n,) int
        Action index per frame (-1 outside any labelled action).
    """

    times: np.ndarray
    poses: np.ndarray
    roots: np.ndarray
    group: int
    labels: np.ndarray

    @property
    def hands(self) -> np.ndarray:
        """World right-hand positions, (n, 3) metres."""
        return self.roots + self.poses[:, RIGHT_HAND_SLICE]


def to_uniform(times, joints, group: int = 0, label_spans=()) -> UniformSequence:
    """Resample a (n, 15, 3) skeleton sequence stamped ``times`` (s) onto the ``RATE_HZ`` grid.

    ``label_spans`` is a sequence of ``(label, t_start_s, t_end_s)``.
    """
    times = np.asarray(times, dtype=np.float64)
    if times.ndim != 1 or len(times) < 2 or np.any(np.diff(times) <= 0):
        raise ValueError("times: expected (n,) strictly increasing seconds with n >= 2")
    h, root = pose_vectors(joints)
    grid = np.arange(times[0], times[-1] + 1e-9, 1.0 / RATE_HZ)
    labels = np.full(len(grid), -1, dtype=np.int64)
    for lab, t0, t1 in label_spans:
        labels[(grid >= t0) & (grid <= t1)] = lab
    return UniformSequence(times=grid, poses=resample(times, h, grid),
                           roots=resample(times, root, grid), group=int(group), labels=labels)


def history_descriptor(poses, n_hist: int) -> np.ndarray:
    """The skeleton features of the observed segment that the CRF's human node sees: the
    current configuration, its change over the last ``n_hist`` samples, and the right hand's
    path over those samples relative to where it is now; shape (84 + 3 n_hist,), metres."""
    hand = poses[-n_hist - 1:, RIGHT_HAND_SLICE]
    return np.concatenate([poses[-1], poses[-1] - poses[-1 - n_hist],
                           (hand[:-1] - hand[-1]).ravel()])


class MotionLibrary:
    """Observed motion windows of training sequences.

    Parameters
    ----------
    history_s : float
        Seconds of history matched against an observation.
    horizon_s : float
        Seconds of future stored per window.
    stride : int
        Anchor every ``stride``-th sample.
    """

    def __init__(self, history_s=0.5, horizon_s=3.0, stride=2):
        self.history_s = history_s
        self.horizon_s = horizon_s
        self.stride = stride

    def fit(self, sequences):
        """Index the windows of a list of ``UniformSequence``; returns self."""
        nh = int(round(self.history_s * RATE_HZ))
        nf = int(round(self.horizon_s * RATE_HZ))
        desc, fut_hand, fut_root, pose, group, vel, lab = [], [], [], [], [], [], []
        for s in sequences:
            for i in range(nh, len(s.times) - nf, self.stride):
                desc.append(history_descriptor(s.poses[: i + 1], nh))
                fut_hand.append(s.poses[i: i + nf + 1, RIGHT_HAND_SLICE] - s.poses[i, RIGHT_HAND_SLICE])
                fut_root.append(s.roots[i: i + nf + 1] - s.roots[i])
                pose.append(s.poses[i])
                vel.append(s.poses[i] - s.poses[i - nh])
                group.append(s.group)
                lab.append((s.labels[i], s.labels[min(i + nf // 2, len(s.labels) - 1)]))
        if not desc:
            raise ValueError("sequences: no sequence is longer than history_s + horizon_s")
        self.n_hist_, self.n_future_ = nh, nf
        self.descriptors_ = np.asarray(desc)
        self.future_hand_ = np.asarray(fut_hand)       # (W, nf+1, 3) displacement, torso frame
        self.future_root_ = np.asarray(fut_root)       # (W, nf+1, 3) displacement, world
        self.poses_ = np.asarray(pose)                 # (W, 42)
        self.pose_velocity_ = np.asarray(vel)          # (W, 42), per history_s
        self.groups_ = np.asarray(group)
        self.labels_ = np.asarray(lab, dtype=np.int64)  # (W, 2): action now, action mid-future
        return self

    _ARRAYS = ("descriptors_", "future_hand_", "future_root_", "poses_", "pose_velocity_",
               "groups_", "labels_")

    def to_npz_dict(self, prefix="library_") -> dict:
        """Arrays of the fitted library (no pickles)."""
        d = {prefix + k.rstrip("_"): getattr(self, k) for k in self._ARRAYS}
        d[prefix + "sizes"] = np.array([self.n_hist_, self.n_future_])
        d[prefix + "params"] = np.array([self.history_s, self.horizon_s, self.stride])
        return d

    @classmethod
    def from_npz_dict(cls, d, prefix="library_") -> "MotionLibrary":
        """Rebuild from ``to_npz_dict`` arrays."""
        hs, hz, st = np.asarray(d[prefix + "params"], float)
        lib = cls(history_s=float(hs), horizon_s=float(hz), stride=int(st))
        for k in cls._ARRAYS:
            setattr(lib, k, np.asarray(d[prefix + k.rstrip("_")]))
        lib.n_hist_, lib.n_future_ = (int(v) for v in np.asarray(d[prefix + "sizes"]))
        return lib

    def distances(self, descriptor, exclude_group=None) -> np.ndarray:
        """Euclidean distance of a history descriptor to every window (inf for excluded)."""
        d = np.linalg.norm(self.descriptors_ - descriptor, axis=1)
        if exclude_group is not None:
            d = np.where(self.groups_ == exclude_group, np.inf, d)
        return d
