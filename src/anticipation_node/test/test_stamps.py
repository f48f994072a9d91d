"""Seconds -> (sec, nanosec) stamps just below a whole second round up, not down a second."""
import numpy as np
import pytest

from anticipation_node.bag_export import MSGTYPE, TOPIC, export_sequences, skeleton_typestore
from anticipation_node.utkinect import Sequence


def test_bag_stamps_just_below_a_whole_second_stay_in_order(tmp_path):
    from rosbags.rosbag2 import Reader
    # frames 31 and 61: (61 - 31) / 30 + 1.0 s is 1.9999999999999998 s in floating point
    seq = Sequence(name="s99_e01", subject=99, frames=np.array([31, 46, 61, 62]),
                   joints=np.zeros((4, 15, 3)), actions=())
    export_sequences([seq], tmp_path / "bag")
    store = skeleton_typestore()
    with Reader(tmp_path / "bag") as reader:
        stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in
                  (store.deserialize_cdr(raw, MSGTYPE) for _, _, raw in
                   reader.messages([c for c in reader.connections if c.topic == TOPIC]))]
    assert stamps[2] == (2, 0)
    assert stamps == sorted(stamps)


def test_s_to_stamp_rounds_to_the_next_second():
    conversion = pytest.importorskip('anticipation_node.anticipation_conversion',
                                     reason='builtin_interfaces not importable: '
                                            'source ros2_ws/env.sh')
    stamp = conversion.s_to_stamp(59.99999999999999)
    assert (stamp.sec, stamp.nanosec) == (60, 0)
    stamp = conversion.s_to_stamp(12.25)
    assert (stamp.sec, stamp.nanosec) == (12, 250_000_000)
