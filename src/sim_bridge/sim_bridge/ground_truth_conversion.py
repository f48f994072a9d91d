"""Ground truth of a capture -> scene_interfaces/SceneGroundTruth (conversion layer)."""
from __future__ import annotations

import array

import numpy as np
from scene_interfaces.msg import SceneGroundTruth
from std_msgs.msg import Header

from .scene_format import PART_LABELS
from .simulator import Capture


def _typed_array(values: np.ndarray, typecode: str, dtype: str) -> array.array:
    out = array.array(typecode)
    out.frombytes(np.ascontiguousarray(values, dtype=dtype).tobytes())
    return out


def ground_truth_message(capture: Capture, header: Header) -> SceneGroundTruth:
    """Per-pixel part labels and instances, row-major like the organised cloud.

    ``point_labels`` index ``label_names`` (65535: no return), ``point_instances`` index
    ``instance_names`` (-1: no return).
    """
    truth = capture.truth
    return SceneGroundTruth(
        header=header, scene_id=capture.scene_id, scene_json=capture.scene_json,
        label_names=list(PART_LABELS),
        point_labels=_typed_array(truth.labels.reshape(-1), 'H', '<u2'),
        point_instances=_typed_array(truth.instances.reshape(-1), 'i', '<i4'),
        instance_names=list(capture.instance_names))


def ground_truth_arrays(msg: SceneGroundTruth, height: int, width: int):
    """(labels (h, w) uint16, instances (h, w) int32) of a message (inverse of the above)."""
    n = height * width
    if len(msg.point_labels) != n or len(msg.point_instances) != n:
        raise ValueError(f'msg: expected {n} labels and instances for a {height}x{width} cloud, '
                         f'got {len(msg.point_labels)} and {len(msg.point_instances)}')
    labels = np.frombuffer(memoryview(msg.point_labels), dtype=np.uint16).reshape(height, width)
    instances = np.frombuffer(memoryview(msg.point_instances), dtype=np.int32).reshape(height, width)
    return labels.copy(), instances.copy()
