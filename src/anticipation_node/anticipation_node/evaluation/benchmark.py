"""Speed benchmark: how long anticipating 10 s ahead takes (thesis Sec. 6.3, "Runtime").

The thesis took 11.2 s on 16 cores for 10 s of future (1.12x real time); the goal here is at
most 1 s on 2 cores (10x real time). Two anticipators are timed on real data when it is present
(UTKinect skeletons for the GP-LCRF hand model, CAD-120 boxes for the GP-LCRF label model) and
the ratio ``horizon / wall time`` is printed. Learning is not timed. ``--model-load N`` times
instead N loads of the model shipped with the package (what the node does at start-up), and
``--node-startup N`` N start-ups of the node itself.

Run ``python -m anticipation_node.evaluation.benchmark --help``.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import require_shared_data

from ..data_paths import CAD120_BOXES, UTKINECT_LABELS, default_data_dir


def _time(fn, repeats):
    times = []
    for k in range(repeats):
        t0 = time.perf_counter()
        fn(k)
        times.append(time.perf_counter() - t0)
    return np.median(times), np.max(times)


def model_load(repeats, path=None):
    """Seconds to import the hand model's code and to load a saved model ``repeats`` times.

    What ``anticipation_node`` does on its loading thread with ``model_path: default``.
    Needs no shared data and no ROS.

    Parameters
    ----------
    repeats : int
        Loads timed (>= 1), one after the other in this process: the first reads the file
        from disk (or the page cache), the others from the page cache.
    path : path or None
        The ``.npz`` written by ``HandTrajectoryAnticipator.save``; None: the shipped model.

    Returns
    -------
    import_s : float
        Seconds to import ``hand_anticipation`` (with its GPLVM, motion library and pose
        code; about 0 if this process imported it before).
    load_s : (repeats,) float
        Seconds of each ``HandTrajectoryAnticipator.load``.
    """
    if repeats < 1:
        raise ValueError(f"repeats: expected >= 1 loads, got {repeats}")
    from ..default_model import default_model_path
    path = default_model_path() if path is None else Path(path)
    t0 = time.perf_counter()
    from ..hand_anticipation import HandTrajectoryAnticipator
    import_s = time.perf_counter() - t0
    load_s = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        HandTrajectoryAnticipator.load(path)
        load_s.append(time.perf_counter() - t0)
    return import_s, np.asarray(load_s)


def _node_config() -> Path:
    """The node's parameter file: the installed package's share/ copy, else the source tree's."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        installed = Path(get_package_share_directory("anticipation_node"))
    except PackageNotFoundError:
        installed = None
    if installed is not None and (installed / "config" / "anticipation_node.yaml").is_file():
        return installed / "config" / "anticipation_node.yaml"
    return Path(__file__).resolve().parents[2] / "config" / "anticipation_node.yaml"


def node_startup(data_dir, repeats, horizon_s=3.0):
    """Seconds from launching ``anticipation_node`` (shipped model) to its first good answer.

    Each repeat starts the node as a separate process with the package's parameter file
    (``model_path: default``) and calls ``anticipate`` with 2 s of a real UTKinect skeleton
    sequence until it succeeds (before the model is loaded the service answers
    ``success=False``). Needs ROS 2 (``source ros2_ws/env.sh``).

    Returns
    -------
    list of (float, float)
        Per repeat: seconds until the service was first answered at all, and until it
        answered with a successful anticipation.
    """
    import os
    import signal
    import subprocess
    import sys

    import rclpy
    from scene_interfaces.srv import Anticipate

    from ..anticipation_conversion import arrays_to_frame
    from ..client_node import anticipate_client
    from ..utkinect import load_utkinect

    seq = load_utkinect(data_dir)[0]
    t, J = seq.times_s[:60], seq.joints[:60]
    request = Anticipate.Request(history=[arrays_to_frame(a, b, person_id="p")
                                          for a, b in zip(t - t[0], J)],
                                 horizon_s=float(horizon_s), top_k=3, seed=0)
    config = _node_config()
    out = []
    rclpy.init()
    try:
        _, executor, client = anticipate_client("anticipation_startup_benchmark")
        for _ in range(repeats):
            t0 = time.perf_counter()
            proc = subprocess.Popen(
                [sys.executable, "-c", "from anticipation_node.node import main; main()",
                 "--ros-args", "--params-file", str(config)],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                first = None
                while time.perf_counter() - t0 < 60.0:
                    if not client.service_is_ready():
                        executor.spin_once(timeout_sec=0.005)
                        continue
                    fut = client.call_async(request)
                    while not fut.done() and time.perf_counter() - t0 < 60.0:
                        executor.spin_once(timeout_sec=0.005)
                    first = first or time.perf_counter() - t0
                    if fut.done() and fut.result().success:
                        out.append((first, time.perf_counter() - t0))
                        break
                else:
                    raise RuntimeError("anticipation_node did not answer within 60 s")
            finally:
                os.killpg(proc.pid, signal.SIGINT)
                try:
                    proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                # the next node must not be mistaken for this one
                while client.service_is_ready():
                    executor.spin_once(timeout_sec=0.05)
    finally:
        rclpy.shutdown()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--horizon", type=float, default=10.0, help="seconds anticipated")
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--keyframe-s", type=float, default=0.5,
                    help="spacing of the Eq. 6.9 poses of the hand model, seconds (0.5: as "
                         "evaluated)")
    ap.add_argument("--hand-only", action="store_true", help="skip the CAD-120 label model")
    ap.add_argument("--quick", action="store_true", help="fewer repeats, smaller models")
    ap.add_argument("--node-startup", type=int, default=0, metavar="N",
                    help="only time N start-ups of anticipation_node with the shipped model "
                         "(launch to first successful anticipate answer; needs ROS 2)")
    ap.add_argument("--model-load", type=int, default=0, metavar="N",
                    help="only time N loads of the model shipped with the package (the node's "
                         "start-up work; needs no data) and print the seconds")
    args = ap.parse_args(argv)
    if args.model_load < 0 or args.node_startup < 0:
        ap.error("--model-load and --node-startup: expected a count >= 0")
    if args.model_load:
        from ..default_model import default_model_path
        path = default_model_path()
        import_s, load_s = model_load(args.model_load, path)
        print(f"shipped model {path.name} ({path.stat().st_size / 1e6:.1f} MB), "
              f"{len(load_s)} loads: {np.median(load_s):.3f} s median ({load_s.max():.3f} s max, "
              f"first {load_s[0]:.3f} s); importing hand_anticipation before them took "
              f"{import_s:.3f} s")
        return
    labels = () if args.hand_only or args.node_startup else (CAD120_BOXES,)
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS, *labels)
    if args.node_startup:
        res = np.asarray(node_startup(args.data_dir, args.node_startup))
        print(f"anticipation_node, shipped model, {len(res)} start-ups: service first answers "
              f"after {np.median(res[:, 0]):.2f} s ({res[:, 0].max():.2f} s), first successful "
              f"anticipation after {np.median(res[:, 1]):.2f} s ({res[:, 1].max():.2f} s), "
              f"median (max)")
        return
    reps = 5 if args.quick else args.repeats
    rng = np.random.default_rng(args.seed)
    print(f"horizon {args.horizon:g} s, {reps} repeats, median (max) wall time")

    from ..evaluation.utkinect_trajectories import EVALUATED, uniform_sequences
    from ..hand_anticipation import HandTrajectoryAnticipator
    data = uniform_sequences(args.data_dir)
    train = [u for u, _ in data if u.group > 2]
    test = [u for u, _ in data if u.group <= 2]
    # exactly the GP-LCRF (2-D) of the MHD table, except for the longer horizon (--quick: a
    # smaller GPLVM, for a smoke test only; its figure is not the evaluated configuration's)
    config = dict(EVALUATED, keyframe_s=args.keyframe_s)
    if args.quick:
        config.update(n_active=100, max_iter=50, n_calibration=10)
    hand = HandTrajectoryAnticipator(human_model="gplvm", n_components=2, horizon_s=args.horizon,
                                     random_state=args.seed, **config).fit(train)
    starts = [(u, int(rng.integers(10, len(u.times) - 10))) for u in test for _ in range(3)]

    def run_hand(k):
        u, i = starts[k % len(starts)]
        hand.anticipate(u.poses[: i + 1], u.roots[: i + 1], args.horizon, top_k=3,
                        random_state=k)

    med, mx = _time(run_hand, reps)
    print(f"GP-LCRF hand trajectories (UTKinect, {hand.n_candidates} sampled futures, "
          f"Eq. 6.9 poses every {hand.keyframe_s:g} s, {hand.pose_iter} L-BFGS iterations, "
          f"active set {hand.n_active}): {med:.3f} s ({mx:.3f} s) -> "
          f"{args.horizon / med:.1f}x real time (goal >= 10x; thesis 1.12x on 16 cores)")

    if args.hand_only:
        return
    from ..activity_anticipation import ActivityAnticipator
    from ..cad120 import load_cad120_boxes
    videos = load_cad120_boxes(args.data_dir)
    tr = [v for v in videos if v.subject != "Subject1"]
    te = [v for v in videos if v.subject == "Subject1"]
    lab = ActivityAnticipator(variant="gplvm", latent_weight=0.1,
                              max_iter=50 if args.quick else 200,
                              random_state=args.seed).fit(tr)
    obs = [(v, int(rng.integers(1, len(v.segments)))) for v in te]

    def run_labels(k):
        v, t = obs[k % len(obs)]
        lab.anticipate(v.segments[:t], args.horizon, random_state=k)

    med, mx = _time(run_labels, reps)
    print(f"GP-LCRF labels (CAD-120 boxes, beam {lab.n_beams}): {med:.3f} s ({mx:.3f} s) -> "
          f"{args.horizon / med:.1f}x real time")


if __name__ == "__main__":
    main()
