"""Conversions between scene_interfaces messages and the arrays of the anticipation core.

SkeletonFrame -> (stamp s, joints (15, 3) m, confidence (15,)); HandFuture list ->
ActivityAnticipation; futures -> visualization_msgs/MarkerArray (anticipated hand paths and the
skeletons of the most probable future).
"""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point
from scene_interfaces.msg import ActivityAnticipation, ActivityFuture, SkeletonFrame
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from .pose_synthesis import BONES
from .skeleton import joints_from_pose
from .utkinect import ACTIONS

__all__ = ["stamp_to_s", "s_to_stamp", "frame_to_arrays", "arrays_to_frame",
           "futures_to_msg", "futures_to_markers", "action_name", "BONES"]



def stamp_to_s(stamp) -> float:
    """builtin_interfaces/Time -> seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec


def s_to_stamp(t: float) -> Time:
    """Seconds -> builtin_interfaces/Time."""
    # split the rounded nanoseconds: 1.9999999999999998 s is 2 s, not 1 s + 0 ns
    sec, nanosec = divmod(int(round(t * 1e9)), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def frame_to_arrays(msg: SkeletonFrame) -> tuple:
    """SkeletonFrame -> (stamp_s, joints (15, 3) float64 m, NaN kept; confidence (15,))."""
    joints = np.array([[p.x, p.y, p.z] for p in msg.joints], dtype=np.float64)
    conf = np.asarray(msg.confidence, dtype=np.float64)
    return stamp_to_s(msg.header.stamp), joints, conf


def arrays_to_frame(stamp_s, joints, confidence=None, frame_id="camera",
                    person_id="0") -> SkeletonFrame:
    """(stamp_s, joints (15, 3) m, confidence (15,) or None) -> SkeletonFrame.

    Raises ValueError for other shapes: the message's fixed-size arrays would be truncated or,
    for too few joints, crash the sender's serialiser (rosidl, Jazzy).
    """
    j = np.asarray(joints, dtype=np.float64)
    if j.shape != (15, 3):
        raise ValueError(f"joints: expected (15, 3) metres, got {j.shape}")
    if confidence is not None and np.shape(confidence) != (15,):
        raise ValueError(f"confidence: expected (15,) in [0, 1], got {np.shape(confidence)}")
    msg = SkeletonFrame()
    msg.header = Header(stamp=s_to_stamp(stamp_s), frame_id=frame_id)
    msg.person_id = person_id
    msg.joints = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in j]
    c = np.ones(15) if confidence is None else np.asarray(confidence, dtype=np.float64)
    c = np.where(np.all(np.isfinite(j), axis=1), c, 0.0)
    msg.confidence = [float(v) for v in c]
    return msg


def action_name(index: int) -> str:
    """UTKinect action name of an index, '' for unlabelled."""
    return ACTIONS[index] if 0 <= index < len(ACTIONS) else ""


def futures_to_msg(futures, header, person_id, horizon_s, objects=()) -> ActivityAnticipation:
    """HandFuture list -> ActivityAnticipation (hand trajectories in ``header.frame_id``).

    ``sub_activity`` carries the action of the sampled motion (the skeleton model's vocabulary
    is UTKinect's actions; the CAD-120 vocabulary needs the box model). Objects are listed with
    an empty affordance: the skeleton model does not anticipate them.
    """
    msg = ActivityAnticipation()
    msg.header = header
    msg.person_id = person_id
    msg.horizon_s = float(horizon_s)
    votes = {}
    for f in futures:
        votes[f.action_now] = votes.get(f.action_now, 0.0) + f.probability
    msg.current_sub_activity = action_name(max(votes, key=votes.get)) if votes else ""
    for f in futures:
        fm = ActivityFuture()
        fm.sub_activity = action_name(f.action_next)
        fm.object_ids = [str(o) for o in objects]
        fm.object_affordances = [""] * len(fm.object_ids)
        fm.hand_trajectory = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in f.hand]
        # point k is at (k + 1) * dt after the stamp: times[0] is dt, also for a single point
        fm.trajectory_dt = float(f.times[1] - f.times[0] if len(f.times) > 1 else
                                 f.times[0] if len(f.times) else 0.0)
        fm.probability = float(f.probability)
        msg.futures.append(fm)
    return msg


def futures_to_markers(futures, header, person_id="0", lifetime_s=1.0) -> MarkerArray:
    """Anticipated hand paths (one LINE_STRIP per future, opacity = probability) and the
    keyframe skeletons of the most probable future (LINE_LIST, dark to bright over time)."""
    out = MarkerArray()
    life = Duration(sec=int(lifetime_s), nanosec=int((lifetime_s % 1) * 1e9))
    ns = f"anticipation/{person_id}"
    for i, f in enumerate(futures):
        m = Marker(header=header, ns=ns + "/hand", id=i, type=Marker.LINE_STRIP,
                   action=Marker.ADD, lifetime=life)
        m.pose.orientation.w = 1.0
        m.scale.x = 0.01
        m.color = ColorRGBA(r=0.1, g=0.3, b=1.0, a=float(max(0.2, f.probability)))
        m.points = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in f.hand]
        out.markers.append(m)
    if futures:
        f = futures[0]
        J = joints_from_pose(f.key_poses, f.key_roots)
        for k, j in enumerate(J):
            m = Marker(header=header, ns=ns + "/skeleton", id=k, type=Marker.LINE_LIST,
                       action=Marker.ADD, lifetime=life)
            m.pose.orientation.w = 1.0
            m.scale.x = 0.015
            b = 0.3 + 0.7 * (k + 1) / len(J)
            m.color = ColorRGBA(r=b, g=0.1, b=0.1, a=0.9)
            for a_, c_ in BONES:
                m.points.append(Point(x=float(j[a_, 0]), y=float(j[a_, 1]), z=float(j[a_, 2])))
                m.points.append(Point(x=float(j[c_, 0]), y=float(j[c_, 1]), z=float(j[c_, 2])))
            out.markers.append(m)
    return out
