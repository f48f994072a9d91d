"""Uniformly resampled skeleton sequences and a library of observed motion windows.

The library is where futures are sampled from (Sec. 6.2.4, "we sample human configurations
... toward reach and move targets"): every anchor frame of the training sequences stores its
recent hand motion (to match against an observed history) and what the hand and the torso did
afterwards (a candidate future hand trajectory, i.e. a sequence of hand targets).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import check_matrix, check_vector
from .skeleton import D_POSE, pose_vectors, RIGHT_HAND_SLICE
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
    """Resample a skeleton sequence onto the ``RATE_HZ`` grid.

    Parameters
    ----------
    times : (n,) float, seconds, strictly increasing, n >= 2
    joints : (n, 15, 3) float, metres, finite
    group : int, the subject
    label_spans : sequence of ``(label, t_start_s, t_end_s)``, action labels by time

    Returns
    -------
    UniformSequence
    """
    times = np.asarray(times, dtype=np.float64)
    if times.ndim != 1 or len(times) < 2 or np.any(np.diff(times) <= 0):
        raise ValueError("times: expected (n,) strictly increasing seconds with n >= 2")
    h, root = pose_vectors(joints)
    if len(h) != len(times):
        raise ValueError(f"joints: expected ({len(times)}, 15, 3) metres, one skeleton per time, "
                         f"got {len(h)} skeletons")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(root))):
        raise ValueError("joints: contains NaN or inf (fill or drop lost joints first)")
    grid = np.arange(times[0], times[-1] + 1e-9, 1.0 / RATE_HZ)
    labels = np.full(len(grid), -1, dtype=np.int64)
    for lab, t0, t1 in label_spans:
        labels[(grid >= t0) & (grid <= t1)] = lab
    return UniformSequence(times=grid, poses=resample(times, h, grid),
                           roots=resample(times, root, grid), group=int(group), labels=labels)


def history_descriptors(poses, anchors, n_hist: int) -> np.ndarray:
    """The skeleton features the CRF's human node sees at each anchor sample of ``poses``: the
    configuration there, its change over the ``n_hist`` samples before, and the right hand's
    path over those samples relative to where it is at the anchor; (a, 84 + 3 n_hist), metres.

    ``poses`` is (n, 42) metres; every anchor must have ``n_hist`` samples before it
    (``n_hist <= anchor < n``)."""
    poses = check_matrix(poses, "poses", D_POSE, units="metres", finite=False)
    if len(poses) <= n_hist:
        raise ValueError(f"poses: expected more than n_hist = {n_hist} samples, got {len(poses)}")
    i = np.asarray(anchors, dtype=np.int64)
    if i.ndim != 1 or (len(i) and (i.min() < n_hist or i.max() >= len(poses))):
        raise ValueError(f"anchors: expected (a,) sample indices in [{n_hist}, {len(poses)}) "
                         f"(n_hist samples of history before each), got {anchors!r}")
    hand = poses[:, RIGHT_HAND_SLICE]
    past = hand[i[:, None] + np.arange(-n_hist, 0)] - hand[i][:, None]       # (a, n_hist, 3)
    return np.hstack([poses[i], poses[i] - poses[i - n_hist], past.reshape(len(i), -1)])


def history_descriptor(poses, n_hist: int) -> np.ndarray:
    """``history_descriptors`` of the last sample of ``poses``: shape (84 + 3 n_hist,)."""
    return history_descriptors(poses, [len(poses) - 1], n_hist)[0]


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

    Attributes
    ----------
    n_hist_, n_future_ : int, samples of history and of future per window
    descriptors_ : (W, 84 + 3 n_hist) float, metres, the windows' history descriptors
    anchors_ : (W,) int, row of each window's anchor in the concatenated sequences
    hands_, roots_ : (N, 3) float, metres, torso-relative right hand and torso of every row
    poses_ : (W, 42) float, metres, the configuration at each anchor
    pose_velocity_ : (W, 42) float, metres per ``history_s``
    groups_ : (W,) int, subjects;  labels_ : (W, 2) int, action at the anchor and mid-future
    sources_ : list of UniformSequence, the training sequences
    """

    def __init__(self, history_s=0.5, horizon_s=3.0, stride=2):
        self.history_s = history_s
        self.horizon_s = horizon_s
        self.stride = stride

    def fit(self, sequences):
        """Index the windows of a list of ``UniformSequence``; returns self.

        Anchors ``i = n_hist, n_hist + stride, ...`` of every sequence with ``n_future``
        samples after them; the sequences themselves are kept (``sources_``) so that the
        library can be saved compactly and rebuilt (``to_npz_dict``).
        """
        if isinstance(self.stride, bool) or not isinstance(self.stride, (int, np.integer)) \
                or self.stride < 1:
            raise ValueError(f"stride: expected int >= 1 samples, got {self.stride!r}")
        if not (np.isfinite(self.history_s) and self.history_s >= 0
                and np.isfinite(self.horizon_s) and self.horizon_s >= 0):
            raise ValueError(f"history_s, horizon_s: expected finite seconds >= 0, got "
                             f"{self.history_s!r}, {self.horizon_s!r}")
        nh = int(round(self.history_s * RATE_HZ))
        nf = int(round(self.horizon_s * RATE_HZ))
        desc, anchor, pose, group, vel, lab = [], [], [], [], [], []
        offset = 0
        for s in sequences:
            i = np.arange(nh, len(s.times) - nf, self.stride)
            anchor.append(offset + i)
            offset += len(s.times)
            if not i.size:
                continue
            desc.append(history_descriptors(s.poses, i, nh))
            pose.append(s.poses[i])
            vel.append(s.poses[i] - s.poses[i - nh])
            group.append(np.full(len(i), s.group))
            lab.append(np.stack([s.labels[i], s.labels[np.minimum(i + nf // 2,
                                                                   len(s.labels) - 1)]], axis=1))
        if not sum(len(a) for a in anchor):
            raise ValueError("sequences: no sequence is longer than history_s + horizon_s")
        self.n_hist_, self.n_future_ = nh, nf
        self.descriptors_ = np.concatenate(desc)
        # anchors_ index the rows of hands_ and roots_, every frame of every sequence, so that
        # futures() reads what followed an anchor without copying it per window
        self.anchors_ = np.concatenate(anchor)
        self.hands_ = np.concatenate([s.poses[:, RIGHT_HAND_SLICE] for s in sequences])
        self.roots_ = np.concatenate([s.roots for s in sequences])
        self.poses_ = np.concatenate(pose)
        self.pose_velocity_ = np.concatenate(vel)
        self.groups_ = np.concatenate(group)
        self.labels_ = np.concatenate(lab).astype(np.int64)
        self.sources_ = list(sequences)
        return self

    def futures(self, windows, n=None):
        """What the hand and the torso did after the anchors of ``windows``.

        Parameters
        ----------
        windows : (b,) int, window indices
        n : int, samples ahead (default ``n_future_``)

        Returns
        -------
        hand : (b, n + 1, 3) float, metres, torso-relative hand displacement from the anchor
        root : (b, n + 1, 3) float, metres, world torso displacement from the anchor
        """
        n = self.n_future_ if n is None else int(n)
        if not 0 <= n <= self.n_future_:
            raise ValueError(f"n: expected 0..{self.n_future_} samples, got {n}")
        a = self.anchors_[np.asarray(windows, dtype=np.int64)]
        ahead = a[:, None] + np.arange(n + 1)
        return (self.hands_[ahead] - self.hands_[a][:, None],
                self.roots_[ahead] - self.roots_[a][:, None])

    #: Resolution of the stored positions, metres (far below the Kinect's noise of ~1 cm).
    STORE_RESOLUTION_M = 1e-4

    def to_npz_dict(self, prefix="library_") -> dict:
        """The library as plain arrays (no pickles), compactly.

        The windows are a deterministic function of the training sequences, so the sequences
        are stored instead of the windows (10 s windows every second sample repeat every frame
        ~75 times): poses as int16 and torso positions as int32 in units of
        ``STORE_RESOLUTION_M`` (0.1 mm), labels, subjects and lengths. ``from_npz_dict``
        rebuilds the windows with ``fit``.
        """
        src = self.sources_
        q = self.STORE_RESOLUTION_M
        poses = np.round(np.concatenate([s.poses for s in src]) / q)
        if np.abs(poses).max() > np.iinfo(np.int16).max:
            raise ValueError("to_npz_dict: a torso-relative position exceeds 3.2 m")
        return {prefix + "poses": poses.astype(np.int16),
                prefix + "roots": np.round(np.concatenate([s.roots for s in src]) / q
                                           ).astype(np.int32),
                prefix + "labels": np.concatenate([s.labels for s in src]).astype(np.int16),
                prefix + "lengths": np.array([len(s.times) for s in src], dtype=np.int64),
                prefix + "groups": np.array([s.group for s in src], dtype=np.int64),
                prefix + "starts": np.array([s.times[0] for s in src]),
                prefix + "params": np.array([self.history_s, self.horizon_s, self.stride,
                                             q])}

    @classmethod
    def from_npz_dict(cls, d, prefix="library_") -> "MotionLibrary":
        """Rebuild from ``to_npz_dict`` arrays (the sequences to 0.1 mm, then ``fit``)."""
        hs, hz, st, q = np.asarray(d[prefix + "params"], float)
        lengths = np.asarray(d[prefix + "lengths"], dtype=np.int64)
        cuts = np.cumsum(lengths)[:-1]
        poses = np.split(np.asarray(d[prefix + "poses"], dtype=np.float64) * q, cuts)
        roots = np.split(np.asarray(d[prefix + "roots"], dtype=np.float64) * q, cuts)
        labels = np.split(np.asarray(d[prefix + "labels"], dtype=np.int64), cuts)
        seqs = [UniformSequence(times=t0 + np.arange(n) / RATE_HZ, poses=p, roots=r,
                                group=int(g), labels=lab)
                for n, p, r, lab, g, t0 in zip(lengths, poses, roots, labels,
                                                d[prefix + "groups"], d[prefix + "starts"])]
        return cls(history_s=float(hs), horizon_s=float(hz), stride=int(st)).fit(seqs)

    def distances(self, descriptor, exclude_group=None) -> np.ndarray:
        """Euclidean distance (W,) metres of a history descriptor to each window (inf: excluded).

        ``descriptor`` is (84 + 3 n_hist,) metres (``history_descriptor``); ``exclude_group``
        a subject whose windows are excluded.
        """
        descriptor = check_vector(descriptor, "descriptor", self.descriptors_.shape[1],
                                  units="metres")
        d = np.linalg.norm(self.descriptors_ - descriptor, axis=1)
        if exclude_group is not None:
            d = np.where(self.groups_ == exclude_group, np.inf, d)
        return d
