"""Ground truth -> SceneGroundTruth -> arrays round trip (needs the built interfaces)."""
import numpy as np
import pytest

pytest.importorskip('std_msgs.msg', reason='ROS 2 messages not importable: source ros2_ws/env.sh')
pytest.importorskip('scene_interfaces.msg', reason='scene_interfaces not built: bash ros2_ws/setup.sh')

from std_msgs.msg import Header  # noqa: E402

from sim_bridge.ground_truth_conversion import ground_truth_arrays, ground_truth_message  # noqa: E402
from sim_bridge.scene_format import PART_LABELS  # noqa: E402
from sim_bridge.simulator import Simulator  # noqa: E402
from sim_bridge.world import NO_LABEL  # noqa: E402


def test_round_trip_of_a_capture():
    sim = Simulator(noise=False)
    try:
        capture = sim.capture()
    finally:
        sim.close()
    msg = ground_truth_message(capture, Header(frame_id='world'))
    assert list(msg.label_names) == list(PART_LABELS)
    assert msg.scene_id == 'tabletop_demo'
    h, w = capture.truth.labels.shape
    labels, instances = ground_truth_arrays(msg, h, w)
    np.testing.assert_array_equal(labels, capture.truth.labels)
    np.testing.assert_array_equal(instances, capture.truth.instances)
    assert (labels == NO_LABEL).any() and (labels != NO_LABEL).any()
    with pytest.raises(ValueError, match='expected'):
        ground_truth_arrays(msg, h + 1, w)
