"""Speed of the simulated Kinect and of the data set export, as rates (no timed tests).

Usage::

    python -m sim_bridge.evaluation.benchmark [--rate 5] [--frames 20] [--scenes 20]
                                              [--seed 0] [--quick]

1. Frame rate: in generated rooms, each frame is rendered (640 x 480, PyBullet's
   software renderer), degraded (noise, quantisation), turned into the world cloud, the
   ground-truth label image is looked up and, when the ROS message packages are importable,
   converted to the messages the node publishes (PointCloud2, two Images, CameraInfo);
   otherwise the x, y, z, rgb buffer is packed with numpy. It prints the achieved rate, the
   ratio to the requested one and the time per stage.
2. Export: the time to write ``--scenes`` scenes (types in turn, arrangement 0) with
   :func:`sim_bridge.dataset_export.export`, against the 5-minute goal.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import numpy as np

from sim_bridge.dataset_export import export
from sim_bridge.kinect import SimulatedKinect
from sim_bridge.room_generator import generate_room
from sim_bridge.scene_format import ROOM_TYPES
from sim_bridge.views import default_views
from sim_bridge.world import SceneWorld

#: The export goal of the issue: 20 scenes in under 5 minutes.
EXPORT_GOAL_S = 300.0


def _message_converter():
    """The node's conversion to messages, or a numpy packing when ROS is not importable."""
    try:
        from std_msgs.msg import Header

        from sim_bridge import image_conversion
    except ImportError:
        def pack(frame, kinect):
            rgb = frame.rgb.astype(np.uint32)
            packed = ((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).view(np.float32)
            buf = np.concatenate([frame.points_world, packed[..., None]], axis=-1)
            return buf.tobytes(), frame.depth.tobytes(), frame.rgb.tobytes()
        return 'numpy packing (ROS message packages not importable)', pack
    header = Header(frame_id='world')

    def convert(frame, kinect):
        return (image_conversion.world_cloud(frame, header), image_conversion.rgb_image(frame, header),
                image_conversion.depth_image(frame, header),
                image_conversion.camera_info(kinect.intrinsics, header))
    return 'sensor_msgs (as the node publishes)', convert


def frame_rate(room_types, frames, seed):
    """Mean seconds per stage and the achieved frame rate over the rooms."""
    how, convert = _message_converter()
    stages = {'render + noise + cloud': [], 'ground truth': [], 'messages': []}
    cpu = []
    for k, room_type in enumerate(room_types):
        scene = generate_room(room_type, seed + k, 0)
        with SceneWorld(scene) as world:
            kinect = SimulatedKinect(world.client_id, random_state=seed)
            views = default_views(scene)
            kinect.capture(views[0])   # warm-up
            for i in range(frames):
                pose = views[i % len(views)]
                c0 = time.process_time()
                t0 = time.perf_counter()
                frame = kinect.capture(pose)
                t1 = time.perf_counter()
                world.ground_truth(frame)
                t2 = time.perf_counter()
                convert(frame, kinect)
                t3 = time.perf_counter()
                cpu.append(time.process_time() - c0)
                stages['render + noise + cloud'].append(t1 - t0)
                stages['ground truth'].append(t2 - t1)
                stages['messages'].append(t3 - t2)
    per_frame = sum(np.mean(v) for v in stages.values())
    return how, {k: float(np.mean(v)) for k, v in stages.items()}, 1.0 / per_frame, \
        1.0 / float(np.mean(cpu))


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m sim_bridge.evaluation.benchmark',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--rate', type=float, default=5.0, help='requested frame rate, Hz')
    parser.add_argument('--frames', type=int, default=20, help='frames per room type')
    parser.add_argument('--scenes', type=int, default=20, help='scenes to export')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='2 room types, 5 frames, 4 scenes')
    args = parser.parse_args(argv)
    if args.rate <= 0 or args.frames <= 0 or args.scenes <= 0:
        parser.error('rate, frames, scenes: expected positive values')
    types = ROOM_TYPES[:2] if args.quick else ROOM_TYPES
    frames = 5 if args.quick else args.frames
    n_scenes = 4 if args.quick else args.scenes

    load = os.getloadavg()[0]
    how, stages, rate, cpu_rate = frame_rate(types, frames, args.seed)
    print(f'Kinect frame, 640x480, {len(types)} room types x {frames} frames; messages: {how}')
    for name, seconds in stages.items():
        print(f'  {name:24s} {seconds * 1000:7.1f} ms')
    print(f'  achieved {rate:.2f} Hz, requested {args.rate:.2f} Hz, ratio {rate / args.rate:.2f}')
    print(f'  CPU time per frame gives {cpu_rate:.2f} Hz (ratio {cpu_rate / args.rate:.2f}); '
          f'load average {load:.1f} on {os.cpu_count()} cores when it started')

    per_type = -(-n_scenes // len(ROOM_TYPES))
    with tempfile.TemporaryDirectory(prefix='sim_bridge_bench_') as out:
        t0 = time.perf_counter()
        done = 0
        for seed in range(per_type):
            for room_type in ROOM_TYPES:
                if done < n_scenes:
                    export(out, [room_type], [seed], [0], noise_seed=args.seed)
                    done += 1
        seconds = time.perf_counter() - t0
    goal = EXPORT_GOAL_S * n_scenes / 20.0
    print(f'Export of {n_scenes} scenes (640x480, 10-11 views each, stitched, labelled): '
          f'{seconds:.1f} s, {seconds / n_scenes:.2f} s per scene; goal {goal:.0f} s, '
          f'ratio goal/actual {goal / seconds:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
