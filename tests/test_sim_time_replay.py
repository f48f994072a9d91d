"""anticipation_node under ``use_sim_time:=true``, driven by ``bag.py play --clock``.

Its ``rate_hz`` timer runs on the node clock: without /clock it stands still (frames are kept,
nothing is published, a warning says why); with /clock it runs on the bag's time, and the
kept frames are anticipated once when it starts.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from graph_testing import REPO, WORKSPACE, wait_for
from topic_probe import received_messages

pytestmark = pytest.mark.integration
BAG_TOOL = WORKSPACE / 'tools' / 'bag.py'
ANTICIPATION = REPO / 'src' / 'anticipation_node'
FRAME_HZ = 15.0          # frames of the synthetic bags (UTKinect's 30 Hz counter, every other)
START_S = 1.0            # stamp of a bag's first frame


def _skeleton_bag(path, person, seconds):
    """A bag of one person's swinging right forearm (a frame every 1/15 s from 1.0 s)."""
    from anticipation_node.bag_export import export_sequences
    from anticipation_node.utkinect import Sequence

    sys.path.insert(0, str(ANTICIPATION / 'test'))   # the package's synthetic-data helpers
    from synthetic import arm_swing_sequence

    t, joints = arm_swing_sequence(seconds=seconds, seed=3)
    frames = np.round(t * 30).astype(np.int64)
    export_sequences([Sequence(name=person, subject=99, frames=frames, joints=joints,
                               actions=())], path, start_time_s=START_S)
    return path


def _play(bag, *options):
    played = subprocess.run([sys.executable, str(BAG_TOOL), 'play', str(bag), *options],
                            capture_output=True, text=True, timeout=120)
    assert played.returncode == 0, played.stderr
    return played


def test_anticipations_follow_the_bag_clock(installed_workspace, tmp_path):
    from scene_interfaces.msg import ActivityAnticipation

    before = _skeleton_bag(tmp_path / 'before', 's98_e01', seconds=4.0)
    replay = _skeleton_bag(tmp_path / 'replay', 's99_e01', seconds=4.0)
    log_path = tmp_path / 'node.log'
    with open(log_path, 'wb') as log:
        node_process = subprocess.Popen(
            [sys.executable, '-c', 'from anticipation_node.node import main; main()',
             '--ros-args', '--params-file',
             str(ANTICIPATION / 'config' / 'anticipation_node.yaml'),
             '-p', 'use_sim_time:=true', '-p', 'rate_hz:=2.0'],
            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        with received_messages(ActivityAnticipation, '/anticipations', 50,
                               'sim_time_probe') as messages:
            assert wait_for(lambda: 'model ready' in log_path.read_text(), timeout=60), \
                log_path.read_text()
            # No /clock: the node clock stands at 0, its timer never fires, frames are kept.
            # at --rate 1: at --rate 4 (60 frames/s into a best-effort subscription) a loaded
            # machine kept as few as 8 frames, 0.47 s, less than min_history_s, so nothing was
            # anticipated of them
            _play(before, '--rate', '1', '--start-delay', '2')
            time.sleep(1.0)
            assert messages == []
            assert 'no /clock has arrived' in log_path.read_text()
            # With /clock at half speed: 2 anticipations per second of bag time (a timer on the
            # wall clock gave 4, one for every other frame), stamped with the frames' stamps.
            _play(replay, '--rate', '0.5', '--clock', '--start-delay', '2')
            assert wait_for(lambda: any(m.person_id == 's99_e01' for _, m in messages), 5)
            time.sleep(1.0)
    finally:
        os.killpg(node_process.pid, signal.SIGINT)
        try:
            node_process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(node_process.pid, signal.SIGKILL)
    received = [m for _, m in messages]
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                       for m in received if m.person_id == 's99_e01'])
    assert len(stamps) >= 4, (stamps, log_path.read_text()[-2000:])
    frame_index = (stamps - START_S) * FRAME_HZ
    assert np.allclose(frame_index, np.round(frame_index), atol=1e-3), stamps   # frame stamps
    assert stamps.min() >= START_S + 0.6 and stamps.max() <= START_S + 4.0, stamps
    assert 0.4 <= np.median(np.diff(stamps)) <= 0.6, np.diff(stamps)
    # the frames kept while the clock stood are anticipated once, when it starts to run
    assert [m.person_id for m in received].count('s98_e01') == 1
