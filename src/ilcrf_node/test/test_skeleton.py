import re
from pathlib import Path

import numpy as np
import pytest

from ilcrf_node.skeleton import (JOINT, JOINT_NAMES, UTKINECT_LABELS, UTKINECT_TO_15,
                                 canonical_frame, default_data_dir, load_utkinect_poses,
                                 read_action_labels, to_body_frame)

SRC = Path(__file__).resolve().parents[2]


def _kinect_standing(n=50, tilt=0.2, seed=0):
    """A synthetic upright skeleton seen by a tilted camera, facing the camera (-z)."""
    rng = np.random.default_rng(seed)
    j = np.zeros((20, 3))
    # x: subject's left is -x (Kinect convention), y up, z depth
    height = {0: 1.0, 1: 1.2, 2: 1.45, 3: 1.65, 4: 1.42, 5: 1.15, 6: 0.95, 7: 0.9, 8: 1.42,
              9: 1.15, 10: 0.95, 11: 0.9, 12: 0.95, 13: 0.5, 14: 0.1, 15: 0.05, 16: 0.95,
              17: 0.5, 18: 0.1, 19: 0.05}
    side = {4: -0.2, 5: -0.25, 6: -0.25, 7: -0.25, 12: -0.1, 13: -0.1, 14: -0.1, 15: -0.1,
            8: 0.2, 9: 0.25, 10: 0.25, 11: 0.25, 16: 0.1, 17: 0.1, 18: 0.1, 19: 0.1}
    for k in range(20):
        j[k] = [side.get(k, 0.0), height[k], 0.0]
    j[[15, 19], 2] -= 0.1  # feet point towards the camera
    c, s = np.cos(tilt), np.sin(tilt)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    frames = j[None] + rng.normal(0, 0.005, (n, 20, 3))
    return (frames - [0, 0.8, -3.0]) @ rot.T


def test_mapping_is_a_permutation_of_kept_joints():
    assert len(JOINT_NAMES) == 15 and len(set(UTKINECT_TO_15)) == 15
    assert JOINT['torso'] == 2 and UTKINECT_TO_15[JOINT['head']] == 3


def test_the_mapping_has_one_copy_anticipation_node_s():
    """ilcrf_node and anticipation_node held one 20 -> 15 mapping each; a change of one would
    have given the two packages different skeletons of the same UTKinect frames."""
    from anticipation_node.utkinect import KINECT20_TO_THESIS15, THESIS15_NAMES, to_thesis15
    assert UTKINECT_TO_15.tolist() == list(KINECT20_TO_THESIS15)
    assert JOINT_NAMES is THESIS15_NAMES
    literal = re.compile(r'3,\s*2,\s*1,\s*4,\s*5,\s*8,\s*9,\s*12,\s*13,\s*16,\s*17')
    holders = sorted(str(p.relative_to(SRC)) for p in SRC.glob('*/*/**/*.py')
                     if literal.search(p.read_text()))
    assert holders == ['anticipation_node/anticipation_node/utkinect.py'], holders
    cam = _kinect_standing(n=3)
    body = to_body_frame(cam, *canonical_frame(cam))
    # the body frame is a rigid motion of the mapped joints: the same distances
    mapped = to_thesis15(cam)
    np.testing.assert_allclose(np.linalg.norm(body[:, 0] - body[:, 14], axis=1),
                               np.linalg.norm(mapped[:, 0] - mapped[:, 14], axis=1))


def test_to_body_frame_rejects_wrong_shapes():
    with pytest.raises(ValueError, match='joints20'):
        to_body_frame(np.zeros((5, 15, 3)), np.array([0.0, 0.0, 1.0]), 0.0)
    with pytest.raises(ValueError, match='joints20'):
        to_body_frame(np.zeros((20, 3)), np.array([0.0, 0.0, 1.0]), 0.0)


def test_the_poses_are_read_from_the_label_file_the_programs_check(tmp_path):
    """derive_poses checked for the label file by a path written out in it, the loader built
    its own: both now use UTKINECT_LABELS."""
    labels = tmp_path / UTKINECT_LABELS
    labels.parent.mkdir(parents=True)
    labels.write_text('s01_e01\nwalk: 2 4\n')
    cam = _kinect_standing(n=5)
    rows = np.hstack([np.arange(1, 6)[:, None], cam.reshape(5, 60)])
    np.savetxt(labels.parent / 'joints_s01_e01.txt', rows)
    poses, action = load_utkinect_poses(tmp_path)
    assert poses.shape == (3, 15, 3) and action.tolist() == [0, 0, 0]


def test_canonical_frame_recovers_up_floor_and_facing():
    cam = _kinect_standing()
    up, floor = canonical_frame(cam)
    body = to_body_frame(cam, up, floor)
    assert np.allclose(body[:, JOINT['head'], 2], 1.6, atol=0.03)
    assert np.allclose(body[:, JOINT['left_foot'], 2], 0.0, atol=0.03)
    # the feet point forward (+x) and the left hand is on +y
    assert np.all(body[:, JOINT['left_foot'], 0] > 0.05)
    assert np.all(body[:, JOINT['left_hand'], 1] > 0.1)
    pelvis = 0.5 * (body[:, JOINT['left_hip']] + body[:, JOINT['right_hip']])
    assert np.allclose(pelvis[:, :2], 0.0, atol=1e-9)


def test_canonical_frame_rejects_wrong_shape():
    with pytest.raises(ValueError, match='joints20'):
        canonical_frame(np.zeros((5, 15, 3)))


def test_action_label_parser(tmp_path):
    path = tmp_path / 'labels.txt'
    path.write_text('s01_e01\nwalk: 1 10\nsitDown: 20 30 \ns01_e02\nwalk: 5 6\n')
    labels = read_action_labels(path)
    assert labels == {'s01_e01': {'walk': (1, 10), 'sitDown': (20, 30)},
                      's01_e02': {'walk': (5, 6)}}


@pytest.mark.data
def test_real_utkinect_poses_are_upright():
    if not (default_data_dir() / 'utkinect').is_dir():
        pytest.skip(f'UTKinect data not found under {default_data_dir()} (set SHARED_DATA_DIR)')
    poses, action = load_utkinect_poses(step=10)
    walk = poses[action == 0]
    assert np.median(walk[:, JOINT['head'], 2]) == pytest.approx(1.65, abs=0.15)
    assert np.median(walk[:, JOINT['left_foot'], 2]) < 0.15
