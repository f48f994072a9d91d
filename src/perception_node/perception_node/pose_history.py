"""The camera positions of the last ``camera/pose`` messages, looked up by a cloud's stamp.

The features need the sensor position of the cloud they describe (normals are turned to
face it, the wall distance is measured around it; thesis Sec. 2.1).  A moving camera (a
robot turning to see the room, a bag of one) publishes a pose per frame, and the cloud and
its pose come as two messages: the node may take a cloud before its pose arrives, or after
newer poses have.  The last pose received is then the wrong one.  So the poses are kept
here and each cloud takes the pose of its own stamp, as tf2's buffer would give the
camera's transform at the cloud's stamp (there is no tf here; :class:`PoseHistory` is that
lookup for the one camera frame):

* a cloud with a zero stamp (made by hand for ``segment_cloud``) takes the latest pose;
* a pose with a zero stamp (a fixed camera's pose published by hand: ``ros2 topic pub``
  stamps 0) holds for every cloud until a newer pose arrives, as tf2's static transforms
  hold at every time: no wait, no warning;
* otherwise the pose whose stamp is nearest to the cloud's, waiting up to ``wait_s`` while
  no pose is within ``tolerance_s`` and none newer than the cloud has arrived (its pose is
  still on its way);
* only poses whose ``frame_id`` is the cloud's count (the position is in that frame).

Pure Python and numpy, no ROS: stamps are integer nanoseconds.
"""
from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

#: Poses kept (about 6 s of a 10 Hz camera; a cloud older than that takes the oldest kept).
DEFAULT_LENGTH = 64


@dataclass(frozen=True)
class PoseMatch:
    """The pose found for one cloud.

    Attributes
    ----------
    position : (3,) float, metres, the camera's position in the cloud's frame
    offset_s : float, seconds, the pose's stamp minus the cloud's (0.0 for a zero stamp)
    """

    position: np.ndarray
    offset_s: float


class PoseHistory:
    """The last ``length`` camera positions with their frames and stamps, thread-safe.

    Parameters
    ----------
    length : int >= 1
        Poses kept; the oldest is forgotten first.
    """

    def __init__(self, length=DEFAULT_LENGTH):
        if length < 1:
            raise ValueError(f'length: expected >= 1, got {length}')
        self._poses = deque(maxlen=length)   # (frame_id, stamp_ns, position), arrival order
        self._arrived = threading.Condition()

    def add(self, frame_id, stamp_ns, position):
        """Keep one pose.

        Parameters
        ----------
        frame_id : str
        stamp_ns : int, nanoseconds
        position : (3,) float, metres, finite (the caller checks it)
        """
        with self._arrived:
            self._poses.append((frame_id, int(stamp_ns), np.asarray(position, dtype=np.float64)))
            self._arrived.notify_all()

    def lookup(self, frame_id, stamp_ns, tolerance_s=0.02, wait_s=0.2):
        """The pose for a cloud of ``frame_id`` stamped ``stamp_ns`` (see the module docstring).

        Parameters
        ----------
        frame_id : str, the cloud's frame
        stamp_ns : int, nanoseconds, the cloud's stamp (0: none, take the latest pose; the
            latest pose is also taken when its own stamp is 0)
        tolerance_s : float, seconds, a pose this close to the stamp is the cloud's own
        wait_s : float, seconds, longest wait for the cloud's own pose

        Returns
        -------
        PoseMatch, or None when no pose of ``frame_id`` has been received
        """
        stamp_ns = int(stamp_ns)
        tolerance_ns = tolerance_s * 1e9
        deadline = time.monotonic() + wait_s
        with self._arrived:
            while True:
                poses = [p for p in self._poses if p[0] == frame_id]
                if not poses:
                    return None
                if stamp_ns == 0 or poses[-1][1] == 0:
                    # a pose stamped 0 was never "arriving": every cloud waited wait_s
                    # for a newer one and was told it was 1.8e9 s off
                    return PoseMatch(poses[-1][2], 0.0)
                stamped = [p for p in poses if p[1] != 0]
                nearest = min(stamped, key=lambda p: abs(p[1] - stamp_ns))
                own = abs(nearest[1] - stamp_ns) <= tolerance_ns
                arrived = max(p[1] for p in stamped) >= stamp_ns
                left = deadline - time.monotonic()
                if own or arrived or left <= 0:
                    return PoseMatch(nearest[2], (nearest[1] - stamp_ns) * 1e-9)
                self._arrived.wait(left)
