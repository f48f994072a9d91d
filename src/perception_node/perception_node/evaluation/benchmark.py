"""Speed benchmark: segmentation with features of 640 x 480 Kinect frames.

Prints rates, not pass/fail: median milliseconds per frame, Hz, the ratio to
the Kinect's 30 Hz and the ratio to two baselines on the same frames (plain
Open3D DBSCAN, and the foundation's RANSAC plane removal + DBSCAN). The
issue's goal is at most 100 ms median (>= 10 Hz) for segmentation with the
52 node features and the Eq. 2.1 edge features, on 2 cores.

Frames are default views of sim_bridge rooms with about a quarter of the
pixels without a return (views with 15-40 % NaN are kept).

Usage::

    python -m perception_node.evaluation.benchmark [--frames 12] [--repeats 5] [--seed 0]
        [--quick] [--json out.json]

Wall-clock time depends on what else runs on the machine; the program also
prints the process CPU time per frame and the load average, so that a
reader can tell a slow machine from a slow algorithm.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from ..pipeline import PerceptionParams, segment_scene
from ..plane_clustering import PlaneClusteringParams, segment_planes_and_clusters
from .baselines import dbscan_segmentation
from .cli import prepare_output
from .frames import room_frames

KINECT_HZ = 30.0
TARGET_MS = 100.0


def _time(fn, repeats):
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return wall, cpu


def run(frames, repeats, params):
    """Time every method on every frame.

    Returns
    -------
    dict of method name -> {'wall': [s...], 'cpu': [s...]}
    """
    methods = {
        'region_growing (segmentation only)':
            lambda f: params.region_growing().fit(f.points, f.eye),
        'region_growing + node + edge features':
            lambda f: segment_scene(f.points, f.rgb, f.eye, params),
        'dbscan (plain Open3D)':
            lambda f: dbscan_segmentation(f.points),
        'plane removal + dbscan (foundation)':
            lambda f: segment_planes_and_clusters(f.points, PlaneClusteringParams()),
    }
    out = {name: {'wall': [], 'cpu': []} for name in methods}
    for frame in frames:
        for name, fn in methods.items():
            fn(frame)  # warm-up (imports, caches)
            wall, cpu = _time(lambda: fn(frame), repeats)
            out[name]['wall'] += wall
            out[name]['cpu'] += cpu
    return out


def report(times, frames, stream=sys.stdout):
    """Print the table; return the summary as a dict."""
    summary = {}
    for name, t in times.items():
        wall_ms = 1000.0 * float(np.median(t['wall']))
        cpu_ms = 1000.0 * float(np.median(t['cpu']))
        summary[name] = {'median_ms': wall_ms, 'median_cpu_ms': cpu_ms, 'hz': 1000.0 / wall_ms,
                         'p90_ms': 1000.0 * float(np.percentile(t['wall'], 90))}
    ours = summary['region_growing + node + edge features']
    base = summary['dbscan (plain Open3D)']
    found = summary['plane removal + dbscan (foundation)']
    nan = np.mean([f.nan_fraction for f in frames])
    pts = np.mean([np.isfinite(f.points[..., 0]).sum() for f in frames])
    print(f'{len(frames)} frames of {frames[0].points.shape[1]} x {frames[0].points.shape[0]} '
          f'({frames[0].points.shape[0] * frames[0].points.shape[1]} points, '
          f'{100 * nan:.0f} % NaN, {pts:.0f} valid on average); load average '
          f'{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs', file=stream)
    print(f'{"method":42s} {"median ms":>10s} {"p90 ms":>8s} {"CPU ms":>8s} {"Hz":>7s}',
          file=stream)
    for name, s in summary.items():
        print(f'{name:42s} {s["median_ms"]:10.1f} {s["p90_ms"]:8.1f} {s["median_cpu_ms"]:8.1f} '
              f'{s["hz"]:7.1f}', file=stream)
    print(f'segmentation + features: {ours["hz"]:.1f} Hz = {ours["hz"] / KINECT_HZ:.2f} x the '
          f'Kinect\'s {KINECT_HZ:.0f} Hz; {base["median_ms"] / ours["median_ms"]:.2f} x the rate '
          f'of plain DBSCAN, {found["median_ms"] / ours["median_ms"]:.2f} x that of plane '
          f'removal + DBSCAN; goal <= {TARGET_MS:.0f} ms: '
          f'{"met" if ours["median_ms"] <= TARGET_MS else "NOT met"} (wall clock)', file=stream)
    summary['_frames'] = {'count': len(frames), 'nan_fraction': float(nan), 'valid_points': pts,
                          'load_average': os.getloadavg()[0], 'cpus': os.cpu_count(),
                          'scenes': sorted({f.scene_id for f in frames})}
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--frames', type=int, default=12, help='frames to time (default 12)')
    parser.add_argument('--repeats', type=int, default=5, help='timings per frame (default 5)')
    parser.add_argument('--seed', type=int, default=0, help='first room layout seed (default 0)')
    parser.add_argument('--quick', action='store_true', help='3 frames, 3 repeats')
    parser.add_argument('--json', help='also write the summary to this JSON file')
    args = parser.parse_args(argv)
    if args.frames < 1 or args.repeats < 1:
        parser.error('--frames and --repeats must be >= 1')
    prepare_output(parser, '--json', args.json)
    n_frames, repeats = (3, 3) if args.quick else (args.frames, args.repeats)
    from sim_bridge.scene_format import ROOM_TYPES
    frames = []
    seed = args.seed
    while len(frames) < n_frames:
        # Two views per room, across the room types, until there are enough.
        for frame in room_frames(ROOM_TYPES, [seed], views_per_room=2, min_nan=0.15,
                                 max_nan=0.40, noise_seed=args.seed):
            frames.append(frame)
            if len(frames) == n_frames:
                break
        seed += 1
    times = run(frames, repeats, PerceptionParams())
    summary = report(times, frames)
    summary['_frames']['command'] = 'python -m perception_node.evaluation.benchmark ' + \
        ' '.join(argv if argv is not None else sys.argv[1:])
    if args.json:
        with open(args.json, 'w') as fh:
            json.dump(summary, fh, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
