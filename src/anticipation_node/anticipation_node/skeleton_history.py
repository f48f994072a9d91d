"""A person's recent skeleton frames, cleaned for anticipation (bad input handled here).

Frames arrive from a tracker with lost joints (NaN or zero confidence) and, over a network,
sometimes late. ``SkeletonHistory`` keeps the last ``max_history_s`` seconds:

* a frame stamped before the epoch (a negative stamp) is rejected (``"negative_stamp"``), as is
  one with a non-finite stamp (``"bad_stamp"``);
* a frame older than (or as old as) the newest accepted one is rejected (``"out_of_order"``),
  unless it is more than ``max_history_s`` older: the sender's clock jumped back (a bag replayed
  again or looped, a restarted tracker), so the history is cleared and the frame starts a new one
  (``RESTARTED``), as tf2's buffer clears on a jump back in time;
* a frame that lost the torso or a joint of the right arm (the anticipated hand) is rejected
  (``"missing_required"``), as is one with more than ``max_missing`` lost joints or with no
  earlier frame to fill from (``"too_many_missing"``);
* a frame that is no human skeleton in metres -- a joint farther than ``max_reach_m`` from the
  torso (millimetres, say) or a coordinate beyond ``max_coordinate_m`` -- is rejected
  (``"implausible"``);
* otherwise each lost joint is filled with its last accepted position, relative to the torso
  (the body moves, the limb is assumed to keep its place on it).

``resampled`` returns the configurations and roots on the 15 Hz grid the models use, and raises
``ValueError`` when the history is too short.
"""
from __future__ import annotations

from collections import deque

import numpy as np

from .motion_library import RATE_HZ
from .skeleton import N_JOINTS, pose_vectors
from .trajectory import resample
from .utkinect import RIGHT_ELBOW, RIGHT_HAND, RIGHT_SHOULDER, TORSO

__all__ = ["SkeletonHistory", "PersonHistories", "ACCEPTED", "RESTARTED", "REQUIRED_JOINTS",
           "history_from_frames"]

ACCEPTED = "ok"
#: Accepted as the first frame of a new history: the stamp jumped back beyond the history.
RESTARTED = "restarted"
REQUIRED_JOINTS = (TORSO, RIGHT_SHOULDER, RIGHT_ELBOW, RIGHT_HAND)


class SkeletonHistory:
    """Bounded history of one person's skeleton frames.

    Parameters
    ----------
    max_history_s : float
        Seconds kept.
    max_missing : int
        Most lost joints a frame may have and still be accepted (filled).
    min_confidence : float
        Joints with confidence below this count as lost.
    max_reach_m : float, metres
        Farthest a joint may be from the torso (a standing adult's feet and raised hands are
        within about 1 m of it).
    max_coordinate_m : float, metres
        Largest absolute joint coordinate accepted.
    """

    def __init__(self, max_history_s=3.0, max_missing=4, min_confidence=0.05, max_reach_m=3.0,
                 max_coordinate_m=1e4):
        self.max_history_s = max_history_s
        self.max_missing = max_missing
        self.min_confidence = min_confidence
        self.max_reach_m = max_reach_m
        self.max_coordinate_m = max_coordinate_m
        self._frames = deque()
        self._last_rel = None

    def __len__(self):
        return len(self._frames)

    @property
    def last_stamp(self):
        """Stamp of the newest accepted frame, seconds (None if empty)."""
        return self._frames[-1][0] if self._frames else None

    @property
    def duration_s(self) -> float:
        """Time spanned by the accepted frames, seconds."""
        return self._frames[-1][0] - self._frames[0][0] if len(self._frames) > 1 else 0.0

    def add(self, stamp_s, joints, confidence=None) -> str:
        """Offer one frame; returns ``ACCEPTED``, ``RESTARTED`` or the reason it was rejected.

        Parameters
        ----------
        stamp_s : float, seconds since the epoch (>= 0)
        joints : (15, 3) float, metres (NaN for lost joints)
        confidence : (15,) float in [0, 1] or None
        """
        j = np.asarray(joints, dtype=np.float64)
        if j.shape != (N_JOINTS, 3):
            raise ValueError(f"joints: expected (15, 3) metres, got {j.shape}")
        if not np.isfinite(stamp_s):
            return "bad_stamp"
        if stamp_s < 0:     # before the epoch: no clock stamps frames so (sec < 0 in a message)
            return "negative_stamp"
        restart = bool(self._frames) and stamp_s < self._frames[-1][0] - self.max_history_s
        if self._frames and stamp_s <= self._frames[-1][0] and not restart:
            return "out_of_order"
        lost = ~np.all(np.isfinite(j), axis=1)
        if confidence is not None:
            c = np.asarray(confidence, dtype=np.float64).reshape(-1)
            if c.shape != (N_JOINTS,):
                raise ValueError(f"confidence: expected (15,), got {c.shape}")
            lost |= ~(c >= self.min_confidence)
        if np.any(lost[list(REQUIRED_JOINTS)]):
            return "missing_required"
        seen = j[~lost]
        if (np.any(np.abs(seen) > self.max_coordinate_m)
                or np.any(np.linalg.norm(seen - j[TORSO], axis=1) > self.max_reach_m)):
            return "implausible"
        if lost.sum() > self.max_missing or (lost.any() and self._last_rel is None):
            return "too_many_missing"
        if restart:
            self._frames.clear()
            if lost.any():          # the old limbs belong to the other timeline
                self._last_rel = None
                return "too_many_missing"
        j = j.copy()
        if lost.any():
            j[lost] = j[TORSO] + self._last_rel[lost]
        self._last_rel = j - j[TORSO]
        self._frames.append((float(stamp_s), j))
        while self._frames and self._frames[-1][0] - self._frames[0][0] > self.max_history_s:
            self._frames.popleft()
        return RESTARTED if restart else ACCEPTED

    def resampled(self, min_history_s=0.6) -> tuple:
        """Configurations and roots on the ``RATE_HZ`` grid ending at the newest frame.

        Returns
        -------
        poses : (n, 42) float, metres
        roots : (n, 3) float, metres
        stamp_s : float, stamp of the newest frame

        Raises
        ------
        ValueError
            If the history spans less than ``min_history_s`` seconds.
        """
        if len(self._frames) < 2 or self.duration_s < min_history_s:
            raise ValueError(f"history too short: {self.duration_s:.2f} s of {len(self._frames)} "
                             f"accepted frames, need {min_history_s:.2f} s")
        t = np.array([f[0] for f in self._frames])
        h, root = pose_vectors(np.stack([f[1] for f in self._frames]))
        grid = t[-1] - np.arange(int(np.floor((t[-1] - t[0]) * RATE_HZ)), -1, -1) / RATE_HZ
        return resample(t, h, grid), resample(t, root, grid), float(t[-1])


class PersonHistories:
    """The ``SkeletonHistory`` of each of the ``max_people`` people who sent a frame last.

    A new person beyond ``max_people`` makes the one whose last frame is oldest (by arrival)
    forgotten, so a stream of new ``person_id`` values keeps memory bounded.

    Parameters
    ----------
    max_people : int
    max_history_s : float, seconds kept per person
    """

    def __init__(self, max_people=32, max_history_s=3.0):
        self.max_people = max_people
        self.max_history_s = max_history_s
        self._people = {}               # arrival order: the person seen longest ago first

    def __len__(self):
        return len(self._people)

    def __contains__(self, person_id):
        return person_id in self._people

    def __getitem__(self, person_id) -> SkeletonHistory:
        return self._people[person_id]

    def add(self, person_id, stamp_s, joints, confidence=None) -> tuple:
        """Offer one frame of ``person_id`` (as ``SkeletonHistory.add``).

        Returns
        -------
        status : str
            ``ACCEPTED``, ``RESTARTED`` or the reason the frame was rejected.
        forgotten : list of str
            People forgotten to make room for a new one.
        """
        hist = self._people.pop(person_id, None)
        forgotten = []
        if hist is None:
            hist = SkeletonHistory(max_history_s=self.max_history_s)
            while len(self._people) >= self.max_people:
                oldest = next(iter(self._people))
                del self._people[oldest]
                forgotten.append(oldest)
        self._people[person_id] = hist
        return hist.add(stamp_s, joints, confidence), forgotten


def history_from_frames(frames, max_history_s=10.0) -> tuple:
    """Build a history from a batch of ``(stamp_s, joints, confidence)`` frames.

    The batch is sorted by stamp first (a request may list frames in any order); frames with
    the same stamp as an earlier one and bad frames are skipped. Returns the history and a dict
    counting the rejection reasons.
    """
    hist = SkeletonHistory(max_history_s=max_history_s)
    reasons = {}
    for stamp, joints, conf in sorted(frames, key=lambda f: f[0]):
        r = hist.add(stamp, joints, conf)
        if r != ACCEPTED:
            reasons[r] = reasons.get(r, 0) + 1
    return hist, reasons
