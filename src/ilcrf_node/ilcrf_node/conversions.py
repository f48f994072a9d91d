"""Messages <-> the arrangement core's arrays (the thin conversion layer of ilcrf_node).

Only this module and :mod:`ilcrf_node.node` import ROS message packages.
"""

from __future__ import annotations

import json
import math

import numpy as np
from geometry_msgs.msg import Point, Pose, Quaternion
from scene_interfaces.msg import HumanPose, ObjectPlacement, PlacementHeatmap
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .errors import ArrangementError
from .poses import KIND_NAMES
from .scene_adapter import ARRANGEMENT_CATEGORIES, scene_dict_to_room, segments_to_room
from .scene_data import CORNELL_LABELS, SEAT_LABELS, SUPPORT_LABELS
from .skeleton import BONES


def yaw_to_quaternion(yaw):
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def quaternion_to_matrix(q):
    """(3, 3) rotation matrix of a geometry_msgs Quaternion (normalised first)."""
    v = np.array([q.x, q.y, q.z, q.w], dtype=np.float64)
    n = np.linalg.norm(v)
    x, y, z, w = v / n if n > 0 else (0.0, 0.0, 0.0, 1.0)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


#: Largest floor extent of a requested room, metres: the candidate grids grow with the
#: floor area (a 100 km room asked for 189 TiB; a 30 m room took 40 s with 40 sweeps); the
#: thesis's rooms are under 10 m.
MAX_ROOM_SIZE_M = 20.0
#: Most object instances one request may place (each costs a Gibbs row per sweep; 1000
#: took 9 s with 6 sweeps, and 10^6 asked for 39 GiB).
MAX_INSTANCES = 200
#: Most labelled segments, or furniture parts and objects, of a scene (3,000 objects
#: already in a room took 12 s).
MAX_SEGMENTS = 5000
#: Labels a scene segment may carry: the Cornell part classes of Sec. 5.1, the support
#: and seat names of :mod:`ilcrf_node.scene_data` and the object categories.
SEGMENT_LABELS = CORNELL_LABELS | SUPPORT_LABELS | SEAT_LABELS | frozenset(ARRANGEMENT_CATEGORIES)


def _check_room_size(room, existing):
    n = len(room.parts) + len(existing.classes)
    if n > MAX_SEGMENTS:
        raise ArrangementError(f'scene: {n} parts and objects, more than the {MAX_SEGMENTS} '
                               f'accepted')
    size = np.ptp(room.extent, axis=0)
    if size.max() > MAX_ROOM_SIZE_M:
        raise ArrangementError(f'scene: the room is {size[0]:.1f} x {size[1]:.1f} m, more than '
                               f'the {MAX_ROOM_SIZE_M:.0f} m across accepted (metres expected)')
    return room, existing


def _rotation(q, where):
    """Rotation matrix of a Quaternion, or a ValueError when it is not finite or is zero."""
    v = np.array([q.x, q.y, q.z, q.w], dtype=np.float64)
    if not np.isfinite(v).all() or np.linalg.norm(v) < 1e-6:
        raise ValueError(f'{where}: expected a finite non-zero quaternion (x, y, z, w), got '
                         f'{v.tolist()}')
    return quaternion_to_matrix(q)


def request_to_scene(request):
    """The room and the objects already in it, from an ArrangeObjects request.

    Returns
    -------
    room : Room
    existing : Arrangement

    Raises
    ------
    ValueError
        When neither or both scene inputs are set, or the scene cannot be read: malformed
        JSON, a missing or malformed field, segment ids that repeat or are missing, labels
        outside :data:`SEGMENT_LABELS`, bounding boxes with NaN, a negative extent or a zero
        quaternion, more
        than :data:`MAX_SEGMENTS` labels, parts or objects, or a room over :data:`MAX_ROOM_SIZE_M` across
        (:class:`ArrangementError`).
    """
    has_json = bool(request.scene_json.strip())
    has_segments = len(request.scene_segments.segments) > 0 or len(request.scene_labels.labels) > 0
    if has_json == has_segments:
        raise ValueError('scene: expected exactly one of scene_json or scene_labels + '
                         'scene_segments')
    if has_json:
        try:
            data = json.loads(request.scene_json)
        except json.JSONDecodeError as exc:
            raise ValueError(f'scene_json: malformed JSON at line {exc.lineno} column '
                             f'{exc.colno}: {exc.msg}') from None
        except RecursionError:
            raise ValueError('scene_json: JSON nested deeper than any scene is') from None
        room, existing = scene_dict_to_room(data)
        # as for segments: an unknown part label was taken as an obstacle without a word
        unknown = sorted(set(room.parts.labels) - SEGMENT_LABELS)
        if unknown:
            raise ValueError(f'scene_json: unknown furniture part label(s) {unknown[:10]}; '
                             f'known labels are {sorted(SEGMENT_LABELS)}')
        return _check_room_size(room, existing)
    segments, scene_labels = request.scene_segments.segments, request.scene_labels.labels
    if len(scene_labels) > MAX_SEGMENTS:
        raise ArrangementError(f'scene_labels: {len(scene_labels)} labels, more than the '
                               f'{MAX_SEGMENTS} accepted')
    by_id = {s.id: s for s in segments}
    if len(by_id) != len(segments):
        raise ValueError('scene_segments: segment ids repeat (each id must be unique)')
    labelled = [lab.segment_id for lab in scene_labels]
    if len(set(labelled)) != len(labelled):
        raise ValueError('scene_labels: a segment is labelled more than once')
    unknown = sorted({lab.label for lab in scene_labels} - SEGMENT_LABELS)
    if unknown:
        raise ValueError(f'scene_labels: unknown label(s) {unknown[:10]}; known labels are '
                         f'{sorted(SEGMENT_LABELS)}')
    labels, centers, sizes, rotations = [], [], [], []
    for lab in scene_labels:
        seg = by_id.get(lab.segment_id)
        if seg is None:
            raise ValueError(f'scene_labels: segment {lab.segment_id} is not in scene_segments')
        p = seg.bbox_pose.position
        size = [seg.bbox_size.x, seg.bbox_size.y, seg.bbox_size.z]
        # a negative extent was silently made a 1 cm box
        if not all(0.0 <= v < math.inf for v in size):
            raise ValueError(f'scene_segments: segment {seg.id} bbox_size: expected finite '
                             f'extents >= 0 metres, got {size}')
        labels.append(lab.label)
        centers.append([p.x, p.y, p.z])
        sizes.append(size)
        rotations.append(_rotation(seg.bbox_pose.orientation,
                                   f'scene_segments: segment {seg.id} bbox_pose.orientation'))
    return _check_room_size(*segments_to_room(labels, np.reshape(centers, (-1, 3)),
                                              np.reshape(sizes, (-1, 3)),
                                              np.reshape(rotations, (-1, 3, 3))))


def request_classes(request):
    """Class of every instance to place, from ``object_classes`` and ``counts``.

    Raises
    ------
    ValueError
        When ``counts`` has another length than ``object_classes``, or
        (:class:`ArrangementError`) more than :data:`MAX_INSTANCES` instances are asked for.
    """
    classes = list(request.object_classes)
    counts = list(request.counts)
    if counts and len(counts) != len(classes):
        raise ValueError(f'counts: expected {len(classes)} entries (one per object class) or '
                         f'none, got {len(counts)}')
    counts = counts or [1] * len(classes)
    total = sum(int(n) for n in counts)
    if total > MAX_INSTANCES:
        raise ArrangementError(f'counts: {total} object instances requested, more than the '
                               f'{MAX_INSTANCES} one request may place')
    return [c for c, n in zip(classes, counts) for _ in range(int(n))]


def placements_to_msgs(result, room):
    """One ObjectPlacement per placed instance."""
    out = []
    seen = {}
    parts = room.parts
    for cls, pos, yaw, score in zip(result.classes, result.positions, result.yaws,
                                    result.scores):
        k = seen.get(cls, 0)
        seen[cls] = k + 1
        msg = ObjectPlacement()
        msg.object_id = f'{cls}_{k}'
        msg.object_class = cls
        # the supporting surface: the part whose top is at the placement's height below it
        tops = parts.top_heights()
        if len(parts):
            # the placement in each part's own frame (parts are rotated by their yaw)
            d = pos[:2] - parts.centers[:, :2]
            c, s_ = np.cos(parts.yaws), np.sin(parts.yaws)
            local = np.column_stack([c * d[:, 0] + s_ * d[:, 1], -s_ * d[:, 0] + c * d[:, 1]])
            inside = np.all(np.abs(local) <= 0.5 * parts.sizes[:, :2] + 0.05, axis=1)
        else:
            inside = np.zeros(0, dtype=bool)
        match = np.flatnonzero(inside & (np.abs(tops - pos[2]) < 0.02))
        msg.target_id = (f'{parts.labels[match[0]]}_{match[0]}' if match.size and pos[2] > 0.01
                         else 'floor')
        msg.pose = Pose(position=Point(x=float(pos[0]), y=float(pos[1]), z=float(pos[2])),
                        orientation=yaw_to_quaternion(float(yaw)))
        msg.stability_score = float('nan')
        msg.semantic_score = float(score)
        msg.score = float(score)
        out.append(msg)
    return out


def heatmaps_to_msgs(result, room, header, resolution=0.1):
    """One floor-plan PlacementHeatmap per requested class (instances summed)."""
    lo = room.extent[0]
    width = max(int(math.ceil((room.extent[1, 0] - lo[0]) / resolution)), 1)
    height = max(int(math.ceil((room.extent[1, 1] - lo[1]) / resolution)), 1)
    ix = np.clip(((result.candidate_positions[:, 0] - lo[0]) / resolution).astype(int), 0,
                 width - 1)
    iy = np.clip(((result.candidate_positions[:, 1] - lo[1]) / resolution).astype(int), 0,
                 height - 1)
    out = []
    classes = np.array(result.classes)
    for cls in dict.fromkeys(result.classes):
        prob = result.probabilities[classes == cls].sum(axis=0)
        grid = np.bincount(iy * width + ix, weights=prob, minlength=width * height)
        grid /= grid.sum()
        msg = PlacementHeatmap()
        msg.header = header
        msg.object_class = cls
        msg.origin_x, msg.origin_y, msg.resolution = float(lo[0]), float(lo[1]), float(resolution)
        msg.width, msg.height = width, height
        msg.probabilities = grid.astype(np.float32).tolist()
        out.append(msg)
    return out


def humans_to_msgs(result, library, max_humans=20):
    """HumanPose messages of the most sampled humans (weights renormalised over those kept)."""
    n = min(len(result.humans), max_humans)
    if n == 0:
        return []
    humans = result.humans.subset(np.arange(n))
    joints = humans.joints(library)
    weights = result.human_weights[:n] / result.human_weights[:n].sum()
    out = []
    for k in range(n):
        t = int(humans.pose_type[k])
        msg = HumanPose()
        msg.pose_type = t
        msg.pose_type_name = f'{KIND_NAMES[int(library.kind[t])]}_{t}'
        torso = humans.reference[k]
        msg.pose = Pose(position=Point(x=float(torso[0]), y=float(torso[1]),
                                       z=float(humans.z_offset[k])),
                        orientation=yaw_to_quaternion(float(humans.yaw[k])))
        msg.joints = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in joints[k]]
        msg.weight = float(weights[k])
        out.append(msg)
    return out


def humans_to_markers(humans, header, namespace='hallucinated_humans'):
    """Skeleton MarkerArray (bones as a LINE_LIST, joints as a SPHERE_LIST) for RViz."""
    array = MarkerArray()
    clear = Marker()
    clear.header = header
    clear.ns = namespace
    clear.action = Marker.DELETEALL
    array.markers.append(clear)
    top = max((h.weight for h in humans), default=1.0) or 1.0
    for k, human in enumerate(humans):
        alpha = float(0.25 + 0.75 * human.weight / top)
        sitting = human.pose_type_name.startswith('sitting')
        colour = ColorRGBA(r=0.9, g=0.2, b=0.2, a=alpha) if sitting else \
            ColorRGBA(r=0.2, g=0.4, b=0.9, a=alpha)
        bones = Marker()
        bones.header, bones.ns, bones.id = header, namespace, 2 * k
        bones.type, bones.action = Marker.LINE_LIST, Marker.ADD
        bones.pose.orientation.w = 1.0
        bones.scale.x = 0.03
        bones.color = colour
        bones.points = [human.joints[i] for a, b in BONES for i in (a, b)]
        joints = Marker()
        joints.header, joints.ns, joints.id = header, namespace, 2 * k + 1
        joints.type, joints.action = Marker.SPHERE_LIST, Marker.ADD
        joints.pose.orientation.w = 1.0
        joints.scale.x = joints.scale.y = joints.scale.z = 0.06
        joints.color = colour
        joints.points = list(human.joints)
        array.markers += [bones, joints]
    return array


__all__ = ['ARRANGEMENT_CATEGORIES', 'request_to_scene', 'request_classes', 'placements_to_msgs',
           'heatmaps_to_msgs', 'humans_to_msgs', 'humans_to_markers', 'yaw_to_quaternion']
