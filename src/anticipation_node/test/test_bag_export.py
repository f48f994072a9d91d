import numpy as np
import pytest

from anticipation_node.bag_export import MSGTYPE, TOPIC, export_sequences, skeleton_typestore
from anticipation_node.utkinect import Sequence


def test_bag_round_trip(tmp_path):
    from rosbags.rosbag2 import Reader
    rng = np.random.default_rng(0)
    seq = Sequence(name="s99_e01", subject=99, frames=np.array([10, 12, 14]),
                   joints=rng.normal(size=(3, 15, 3)), actions=())
    out = tmp_path / "bag"
    assert export_sequences([seq], out) == 3
    store = skeleton_typestore()
    with Reader(out) as reader:
        conns = [c for c in reader.connections if c.topic == TOPIC]
        assert conns and conns[0].msgtype == MSGTYPE
        msgs = [store.deserialize_cdr(raw, MSGTYPE) for _, _, raw in reader.messages(conns)]
    assert len(msgs) == 3 and msgs[0].person_id == "s99_e01"
    got = np.array([[p.x, p.y, p.z] for p in msgs[1].joints])
    np.testing.assert_allclose(got, seq.joints[1])
    t = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in msgs]
    np.testing.assert_allclose(np.diff(t), [2 / 30, 2 / 30], atol=1e-6)
    with pytest.raises(FileExistsError, match="out"):
        export_sequences([seq], out)


def test_the_command_refuses_an_existing_bag_in_one_line(tmp_path, capsys):
    from anticipation_node.bag_export import main
    (tmp_path / "bag").mkdir()
    with pytest.raises(SystemExit) as exit_info:
        main(["--out", str(tmp_path / "bag"), "--data-dir", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "exists; remove it or choose another bag directory" in capsys.readouterr().err


def test_definitions_come_from_the_installed_package_first(tmp_path, monkeypatch):
    """An installed workspace (no source tree) has SkeletonFrame.msg under share/ of a prefix."""
    from anticipation_node import bag_export
    msg_dir = tmp_path / 'share' / 'scene_interfaces' / 'msg'
    msg_dir.mkdir(parents=True)
    source = bag_export._interfaces_dir()
    (msg_dir / 'SkeletonFrame.msg').write_text((source / 'SkeletonFrame.msg').read_text())
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    assert bag_export._interfaces_dir() == msg_dir
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'elsewhere'))
    assert bag_export._interfaces_dir().parts[-3:] == ('src', 'scene_interfaces', 'msg')
