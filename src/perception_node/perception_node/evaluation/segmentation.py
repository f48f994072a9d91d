"""Segmentation quality on sim_bridge rooms against their ground-truth parts.

For every frame (default views of generated rooms) the smoothness-based
region growing of thesis Sec. 2.1 and the two baselines (plain Open3D
DBSCAN; the foundation's RANSAC plane removal + DBSCAN) are scored with
:mod:`.metrics`: the fraction of segments at least 90 % one part, and Hoover
et al.'s correct / over- / under-segmentation / missed rates (T = 0.8).

Protocol: parameters were chosen on the *development* rooms (layout seeds
100 and up, ``--dev``) and the tabletop demo room (``--tabletop``: which of
its three objects the region growing finds); the reported numbers come from
the *test* rooms (seeds 0 and up), which were not looked at while choosing them.

Usage::

    python -m perception_node.evaluation.segmentation [--rooms 3] [--views 4] [--seed 0]
        [--dev | --tabletop] [--param NAME=VALUE ...] [--quick] [--json out.json]
        [--figure docs/figures/perception_room_segments.png]
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from ..pipeline import PerceptionParams, segment_scene
from ..plane_clustering import PlaneClusteringParams, segment_planes_and_clusters
from .baselines import dbscan_segmentation
from .cli import prepare_output
from .frames import room_frames, tabletop_frame
from .metrics import SegmentationScores, add, part_recall, rates, score

DEV_SEED_OFFSET = 100
METHODS = ('region_growing', 'dbscan', 'plane_removal_dbscan')


def segment_all(frame, params):
    """Labels of every method for one frame, as (h, w) int arrays."""
    ours = segment_scene(frame.points, frame.rgb, frame.eye, params).labels
    dbscan = dbscan_segmentation(frame.points)
    planes = segment_planes_and_clusters(frame.points, PlaneClusteringParams()).labels
    return {'region_growing': ours, 'dbscan': dbscan,
            'plane_removal_dbscan': planes.reshape(frame.points.shape[:2])}


def evaluate(frames, params, room_types=()):
    """Score all methods over frames.

    Returns
    -------
    totals : dict method -> SegmentationScores
    by_type : dict room type -> dict method -> SegmentationScores
    shown : (frame, labels) of the frame with the most scored parts (for the figure)
    """
    zero = SegmentationScores(*([0] * len(SegmentationScores._fields)))
    totals = {m: zero for m in METHODS}
    by_type = {}
    shown, most = None, -1
    for frame in frames:
        labels = segment_all(frame, params)
        room_type = next((t for t in room_types if frame.scene_id.startswith(t)), frame.scene_id)
        for name, lab in labels.items():
            s = score(lab, frame.part)
            totals[name] = add(totals[name], s)
            by_type.setdefault(room_type, {m: zero for m in METHODS})
            by_type[room_type][name] = add(by_type[room_type][name], s)
        n_parts = score(labels['region_growing'], frame.part).parts
        if n_parts > most:
            shown, most = (frame, labels), n_parts
    return totals, by_type, shown


def figure(frame, labels, path):
    """RGB, our segments, the DBSCAN baseline's, and the ground-truth parts of one frame."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    def colour(lab, seed):
        lab = np.asarray(lab)
        out = np.zeros(lab.shape + (3,))
        ids, inv = np.unique(lab, return_inverse=True)
        palette = np.random.default_rng(seed).uniform(0.25, 1.0, (len(ids), 3))
        out[...] = palette[inv.reshape(lab.shape)]
        out[lab < 0] = 0.0
        return out

    fig, axes = plt.subplots(1, 4, figsize=(20, 4.2))
    panels = [(frame.rgb, 'Kinect colour image'),
              (colour(labels['region_growing'], 1),
               f'region growing (Sec. 2.1): {labels["region_growing"].max() + 1} segments'),
              (colour(labels['dbscan'], 2), f'plain DBSCAN: {labels["dbscan"].max() + 1} segments'),
              (colour(frame.part, 3), f'ground-truth parts ({len(np.unique(frame.part)) - 1})')]
    for ax, (img, title) in zip(axes, panels):
        ax.imshow(img)
        ax.set_title(title, fontsize=11)
        ax.axis('off')
    fig.suptitle(f'{frame.scene_id}, view {frame.view} (black: no return or unlabelled)',
                 fontsize=12)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _table(totals, stream):
    print(f'{"method":24s} {"segments":>8s} {"pure>=90%":>9s} {"pts pure":>8s} {"correct":>8s} '
          f'{"over":>6s} {"under":>6s} {"missed":>7s} {"noise":>6s} {"coverage":>8s}', file=stream)
    for name in METHODS:
        r = rates(totals[name])
        print(f'{name:24s} {r["segments"]:8d} {r["pure90"]:9.3f} {r["pure90_points"]:8.3f} '
              f'{r["correct"]:8.3f} '
              f'{r["over"]:6.3f} {r["under"]:6.3f} {r["missed"]:7.3f} {r["noise"]:6.3f} '
              f'{r["coverage"]:8.3f}', file=stream)


def tabletop_parts(params, noise_seed=0, stream=None):
    """Print and return, per part of the tabletop demo room, what the region growing finds.

    Returns
    -------
    dict of instance name -> {'points', 'segments', 'covered'}: its visible points, the
    segments at least 90 % of it, and the fraction of it they cover (0: the part is lost)
    """
    stream = sys.stdout if stream is None else stream
    frame, names = tabletop_frame(noise_seed)
    labels = segment_scene(frame.points, frame.rgb, frame.eye, params).labels
    recall = part_recall(labels, frame.part)
    print(f'tabletop demo room, default view, Kinect noise seed {noise_seed}: '
          f'{labels.max() + 1} segments', file=stream)
    print(f'{"part":12s} {"points":>7s} {"segments":>8s} {"covered":>8s}', file=stream)
    out = {}
    for part, (points, segments, covered) in recall.items():
        print(f'{names[part]:12s} {points:7d} {segments:8d} {covered:8.3f}', file=stream)
        out[names[part]] = dict(points=points, segments=segments, covered=covered)
    return out


def _overrides(items, parser):
    """``['absorb_rounds=2', ...]`` -> PerceptionParams keyword arguments, typed like the defaults."""
    defaults = PerceptionParams().as_dict()
    out = {}
    for item in items:
        name, sep, value = item.partition('=')
        if not sep or name not in defaults:
            parser.error(f'--param: expected NAME=VALUE with NAME one of {sorted(defaults)}, '
                         f'got {item!r}')
        kind = type(defaults[name])
        try:
            out[name] = (value.lower() in ('1', 'true', 'yes')) if kind is bool else kind(value)
        except ValueError:
            parser.error(f'--param {name}: expected a {kind.__name__}, got {value!r}')
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rooms', type=int, default=3, help='rooms per room type (default 3)')
    parser.add_argument('--views', type=int, default=4, help='views per room (default 4)')
    parser.add_argument('--seed', type=int, default=0, help='Kinect noise seed (default 0)')
    which = parser.add_mutually_exclusive_group()
    which.add_argument('--dev', action='store_true',
                       help=f'development rooms (layout seeds {DEV_SEED_OFFSET}+) instead of test')
    which.add_argument('--tabletop', action='store_true',
                       help='instead of rooms, which parts (the mug, ...) of the tabletop demo '
                            'room the region growing finds (a development check, as --dev)')
    parser.add_argument('--quick', action='store_true', help='1 room per type, 2 views')
    parser.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                        help='override a PerceptionParams field of the region growing, e.g. '
                             'absorb_rounds=2 (repeatable)')
    parser.add_argument('--json', help='write the rates to this JSON file')
    parser.add_argument('--figure', help='write a picture of the segments of the frame with the '
                                         'most parts here (PNG)')
    args = parser.parse_args(argv)
    if args.rooms < 1 or args.views < 1:
        parser.error('--rooms and --views must be >= 1')
    if args.tabletop and args.figure:
        parser.error('--figure: the figure is of a room; not with --tabletop')
    prepare_output(parser, '--json', args.json)
    prepare_output(parser, '--figure', args.figure)
    params = PerceptionParams(**_overrides(args.param, parser))
    command = 'python -m perception_node.evaluation.segmentation ' + ' '.join(
        argv if argv is not None else sys.argv[1:])
    if args.tabletop:
        parts = tabletop_parts(params, args.seed)
        if args.json:
            with open(args.json, 'w') as fh:
                json.dump({'noise_seed': args.seed, 'params': params.as_dict(),
                           'parts': parts, 'command': command}, fh, indent=2)
        return 0
    rooms, views = (1, 2) if args.quick else (args.rooms, args.views)
    from sim_bridge.scene_format import ROOM_TYPES
    offset = DEV_SEED_OFFSET if args.dev else 0
    seeds = list(range(offset, offset + rooms))
    t0 = time.perf_counter()
    frames = list(room_frames(ROOM_TYPES, seeds, views_per_room=views, noise_seed=args.seed))
    totals, by_type, shown = evaluate(frames, params, room_types=ROOM_TYPES)
    print(f'{len(frames)} frames: {rooms} {"development" if args.dev else "test"} room(s) of each '
          f'of {", ".join(ROOM_TYPES)} (layout seeds {seeds[0]}-{seeds[-1]}), {views} views each; '
          f'{time.perf_counter() - t0:.0f} s')
    _table(totals, sys.stdout)
    for room_type, t in by_type.items():
        print(f'\n{room_type}:')
        _table(t, sys.stdout)
    if args.figure and shown is not None:
        figure(*shown, args.figure)
        print(f'\nfigure: {args.figure}')
    if args.json:
        out = {'frames': len(frames), 'seeds': seeds, 'views': views, 'noise_seed': args.seed,
               'params': params.as_dict(),
               'totals': {m: rates(t) for m, t in totals.items()},
               'by_type': {rt: {m: rates(t) for m, t in d.items()} for rt, d in by_type.items()},
               'command': command}
        with open(args.json, 'w') as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
