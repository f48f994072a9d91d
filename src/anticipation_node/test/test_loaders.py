import numpy as np
import pytest

from anticipation_node import cad120, utkinect


def test_cad120_boxes_real(data_dir):
    videos = cad120.load_cad120_boxes(data_dir)
    assert len(videos) == 112
    assert {v.subject for v in videos} == {"Subject1", "Subject3", "Subject4", "Subject5"}
    n_seg = sum(len(v.segments) for v in videos)
    assert n_seg == 986
    for v in videos[:10]:
        starts = [s.start for s in v.segments]
        assert starts == sorted(starts)
        for s in v.segments:
            n = s.end - s.start + 1
            assert s.human_boxes.shape == (n, 4) and s.object_boxes.shape == (n, 4)
            assert 0 <= s.sub_activity < len(cad120.SUB_ACTIVITIES)
            assert 0 <= s.affordance < len(cad120.AFFORDANCES)
            assert np.all(np.isfinite(s.human_boxes))


def test_cad120_labeling_real(data_dir):
    rows = cad120.load_labeling(data_dir, "all")
    assert len(rows) > 1000
    assert rows[0].video_id == "0126141638" and rows[0].sub_activity == "moving"
    assert rows[0].affordances[0] == "movable"


def test_cad120_missing_dir(tmp_path):
    with pytest.raises(FileNotFoundError, match="data_dir"):
        cad120.load_cad120_boxes(tmp_path)
    with pytest.raises(ValueError, match="which"):
        cad120.load_labeling(tmp_path, "bogus")


def test_utkinect_real(data_dir):
    seqs = utkinect.load_utkinect(data_dir)
    assert len(seqs) == 20
    s = seqs[0]
    assert s.name == "s01_e01" and s.subject == 1
    assert s.joints.shape[1:] == (15, 3)
    assert np.all(np.diff(s.frames) > 0)
    # the head is above the torso, which is above the feet (Kinect y is up)
    assert np.median(s.joints[:, 0, 1]) > np.median(s.joints[:, 2, 1])
    assert np.median(s.joints[:, 2, 1]) > np.median(s.joints[:, 13, 1])
    assert [a.action for a in s.actions][:2] == ["walk", "sitDown"]
    # s10_e01 has a "carry: NaN NaN" line that is skipped
    assert sum(len(q.actions) for q in seqs) == 199


def test_to_thesis15_mapping():
    j20 = np.arange(60, dtype=float).reshape(20, 3)
    j15 = utkinect.to_thesis15(j20)
    assert j15.shape == (15, 3)
    assert np.array_equal(j15[utkinect.RIGHT_HAND], j20[11])
    assert np.array_equal(j15[utkinect.TORSO], j20[1])
    assert np.array_equal(j15[0], j20[3])
    assert np.array_equal(j15[utkinect.LEFT_HAND], j20[7])
    assert np.array_equal(j15[14], j20[19])
    with pytest.raises(ValueError, match="joints20"):
        utkinect.to_thesis15(np.zeros((15, 3)))


def test_action_label_parser(tmp_path):
    p = tmp_path / "labels.txt"
    p.write_text("s01_e01\nwalk: 1 10\ncarry:  NaN NaN\ns01_e02\npush: 5 9\n")
    lab = utkinect.load_action_labels(p)
    assert lab["s01_e01"] == (utkinect.ActionSegment("walk", 1, 10),)
    assert lab["s01_e02"][0].end_frame == 9


def test_load_sequence_dedups(tmp_path):
    rows = []
    for f in (4, 2, 2, 6):
        rows.append(" ".join([str(f)] + [str(f * 0.01)] * 60))
    p = tmp_path / "joints_s01_e01.txt"
    p.write_text("\n".join(rows))
    frames, j = utkinect.load_sequence(p)
    assert frames.tolist() == [2, 4, 6]
    assert j.shape == (3, 20, 3)
    bad = tmp_path / "bad.txt"
    bad.write_text("1 2 3\n4 5 6\n")
    with pytest.raises(ValueError, match="61"):
        utkinect.load_sequence(bad)
