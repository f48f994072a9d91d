"""Write UTKinect skeleton sequences into a rosbag2 bag of SkeletonFrame messages.

The bag (MCAP storage, as Jazzy's ``ros2 bag`` writes) is built with the pure-Python
``rosbags`` library; the SkeletonFrame definition is read from the installed scene_interfaces
(``share/scene_interfaces/msg`` on ``AMENT_PREFIX_PATH``), else from ``src/scene_interfaces/msg``
of the source tree, so no ROS installation is needed to write it. One topic,
``/skeleton_frames``; every sequence is one ``person_id``; stamps are the Kinect frame times
(``frame / 30`` s) after ``--start-time``, sequences one after another. Bags go to ``bags/`` (git-ignored), e.g.::

    python -m anticipation_node.bag_export --out bags/utkinect_s01 --sequences s01_e01

and are replayed into the node with the workspace's bag tool
(``python ros2_ws/tools/bag.py play bags/utkinect_s01``).
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from perception_node.evaluation.cli import prepare_output, require_shared_data

from .data_paths import UTKINECT_LABELS, default_data_dir
from .utkinect import load_utkinect

__all__ = ["skeleton_typestore", "export_sequences", "main"]

TOPIC = "/skeleton_frames"
MSGTYPE = "scene_interfaces/msg/SkeletonFrame"


def _interfaces_dir() -> Path:
    """The folder of scene_interfaces' ``.msg`` files: the installed package's, else the source's.

    An installed workspace (``colcon build``, sourced) has them in
    ``<prefix>/share/scene_interfaces/msg`` of a prefix on ``AMENT_PREFIX_PATH`` (as
    ``ros2_ws/tools/bag.py`` reads them); a source checkout run without an install has them in
    ``src/scene_interfaces/msg`` above this file.
    """
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        cand = Path(prefix) / "share" / "scene_interfaces" / "msg"
        if prefix and cand.is_dir():
            return cand
    here = Path(__file__).resolve()
    for parent in here.parents:
        cand = parent / "src" / "scene_interfaces" / "msg"
        if cand.is_dir():
            return cand
    raise FileNotFoundError("scene_interfaces/msg: not in share/scene_interfaces/msg of any "
                            "AMENT_PREFIX_PATH prefix (source the workspace's install) nor in "
                            "src/scene_interfaces/msg above " + str(here))


def skeleton_typestore(msg_dir=None):
    """A Jazzy typestore that knows ``scene_interfaces/msg/SkeletonFrame``."""
    store = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = Path(msg_dir) if msg_dir else _interfaces_dir()
    text = (msg_dir / "SkeletonFrame.msg").read_text()
    store.register(get_types_from_msg(text, MSGTYPE))
    return store


def export_sequences(sequences, out, start_time_s=1.0, storage="mcap") -> int:
    """Write ``utkinect.Sequence`` objects to a bag at ``out``; returns the message count."""
    out = Path(out)
    if out.exists():
        raise FileExistsError(f"out: {out} exists; rosbag2 bags are not overwritten")
    store = skeleton_typestore()
    Frame = store.types[MSGTYPE]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Point = store.types["geometry_msgs/msg/Point"]
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    n, offset = 0, float(start_time_s)
    with Writer(out, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection(TOPIC, MSGTYPE, typestore=store)
        for seq in sequences:
            t = seq.times_s - seq.times_s[0] + offset
            for ti, joints in zip(t, seq.joints):
                # split the rounded nanoseconds: 1.9999999999999998 s is 2 s, not 1 s + 0 ns
                sec, nanosec = divmod(int(round(ti * 1e9)), 1_000_000_000)
                stamp = Time(sec=sec, nanosec=nanosec)
                msg = Frame(header=Header(stamp=stamp, frame_id="kinect"), person_id=seq.name,
                            joints=[Point(x=float(a), y=float(b), z=float(c))
                                    for a, b, c in joints],
                            confidence=np.ones(15, dtype=np.float32))
                writer.write(conn, int(round(ti * 1e9)), store.serialize_cdr(msg, MSGTYPE))
                n += 1
            offset = float(t[-1]) + 1.0
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--out", type=Path, required=True, help="bag directory to create (bags/...)")
    ap.add_argument("--sequences", nargs="*", default=None,
                    help="sequence names, e.g. s01_e01 (default: all 20)")
    ap.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    ap.add_argument("--start-time", type=float, default=1.0, help="stamp of the first frame, s")
    args = ap.parse_args(argv)
    if args.out.exists():
        ap.error(f"--out: {args.out} exists; remove it or choose another bag directory")
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS)
    prepare_output(ap, "--out", args.out)
    seqs = load_utkinect(args.data_dir)
    if args.sequences:
        unknown = set(args.sequences) - {s.name for s in seqs}
        if unknown:
            ap.error(f"--sequences: unknown {sorted(unknown)}")
        seqs = [s for s in seqs if s.name in args.sequences]
    n = export_sequences(seqs, args.out, args.start_time, args.storage)
    print(f"wrote {n} SkeletonFrame messages of {len(seqs)} sequences to {args.out}")


if __name__ == "__main__":
    main()
