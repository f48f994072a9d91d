"""What ``feature_stride = 2`` costs: node features from every 2nd row and column against all.

The node features (thesis Eq. 2.1, ``phi_o``; :func:`~perception_node.features.node_features`)
of each segment are computed twice on the same segmentation, from every point
(``stride=1``) and from every ``--stride``-th row and column (the pipeline's
``feature_stride``), and compared column by column, segment by segment. The frames are
default views of the *development* rooms (layout seeds 100 and up), on which the default was
chosen, never the test rooms.

Printed per feature (a group of columns: the largest difference of its columns, per segment):
the median, 95th percentile and largest ``|stride s - stride 1|`` over the segments found at
both strides, the fraction of segments where it is identical, the segments where it is NaN at
one stride only (no HOG cell, say; counted as an inf difference), and the median CPU time per
frame of the node features at each stride.

Usage::

    python -m perception_node.evaluation.feature_stride [--rooms 2] [--views 3] [--seed 0]
        [--stride 2] [--quick] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from ..features import NODE_FEATURE_NAMES, node_features
from ..pipeline import PerceptionParams
from .cli import prepare_output
from .frames import room_frames
from .segmentation import DEV_SEED_OFFSET

#: Feature groups of the table, with their units: name -> column names.
GROUPS = {
    'colour histograms': [n for n in NODE_FEATURE_NAMES if '_hist' in n],
    'HAvg (deg)': ['HAvg'],
    'SAvg': ['SAvg'],
    'VAvg': ['VAvg'],
    'horizontalExtent (m)': ['horizontalExtent'],
    'zExtent (m)': ['zExtent'],
    'centroid_z (m)': ['centroid_z'],
    'normal_z': ['normal_z'],
    'spectra (m^2)': ['linearness', 'planarness', 'scatter'],
    'HOG': [n for n in NODE_FEATURE_NAMES if n.startswith('HOG')],
    'distance_from_wall (m)': ['distance_from_wall'],
}


def column_differences(full, strided):
    """``|strided - full|`` of the segments found in both feature tables.

    Parameters
    ----------
    full, strided : SegmentFeatures
        Features of one segmentation at stride 1 and at a larger stride.

    Returns
    -------
    diff : (k, 52) float64
        One row per segment id of both tables (ascending ids). Where both values are NaN
        (no HOG cell, say) the difference is 0; where only one is, it is inf.
    lost : int
        Segments of ``full`` that have no point at the larger stride.
    """
    common, i, j = np.intersect1d(full.segment_ids, strided.segment_ids, return_indices=True)
    a, b = full.values[i], strided.values[j]
    diff = np.abs(a - b)
    both = np.isnan(a) & np.isnan(b)
    diff[both] = 0.0
    diff[np.isnan(diff)] = np.inf
    return diff, len(full.segment_ids) - len(common)


def compare(frames, params, stride):
    """Segment each frame once and time and compare its node features at stride 1 and ``stride``.

    Parameters
    ----------
    frames : iterable of LabelledFrame
    params : PerceptionParams
        The segmentation (its ``feature_stride`` is not used).
    stride : int >= 2

    Returns
    -------
    dict
        ``diff`` (k, 52) float64 over all frames' segments, ``segments`` (k), ``lost`` (segments
        with no point at ``stride``), ``frames``, ``cpu_ms`` {1: [...], stride: [...]} per frame.
    """
    diffs, lost, cpu, n_frames = [], 0, {1: [], stride: []}, 0
    for frame in frames:
        labels = params.region_growing().fit_predict(frame.points, frame.eye)
        tables = {}
        for s in (1, stride):
            c0 = time.process_time()
            tables[s] = node_features(frame.points, labels, frame.rgb, frame.eye, stride=s)
            cpu[s].append(1000.0 * (time.process_time() - c0))
        diff, gone = column_differences(tables[1], tables[stride])
        diffs.append(diff)
        lost += gone
        n_frames += 1
    diff = np.concatenate(diffs) if diffs else np.zeros((0, len(NODE_FEATURE_NAMES)))
    return {'diff': diff, 'segments': len(diff), 'lost': lost, 'frames': n_frames, 'cpu_ms': cpu}


def summarise(diff):
    """Median, 95th percentile and largest difference of each group in :data:`GROUPS`.

    Parameters
    ----------
    diff : (k, 52) float64
        From :func:`column_differences`.

    Returns
    -------
    dict of group name -> {'median', 'p95', 'max', 'identical', 'one_sided'} (identical:
    fraction of segments whose columns of the group are equal at both strides; one_sided:
    segments with a value at one stride only, NaN at the other, whose difference is inf)
    """
    out = {}
    for name, columns in GROUPS.items():
        worst = diff[:, [NODE_FEATURE_NAMES.index(c) for c in columns]].max(axis=1, initial=0.0)
        if len(worst) == 0:
            out[name] = {'median': float('nan'), 'p95': float('nan'), 'max': float('nan'),
                         'identical': float('nan'), 'one_sided': 0}
            continue
        with np.errstate(invalid='ignore'):   # inf - inf between two one-sided segments
            p95 = float(np.percentile(worst, 95))
        out[name] = {'median': float(np.median(worst)), 'p95': np.inf if np.isnan(p95) else p95,
                     'max': float(worst.max()), 'identical': float(np.mean(worst == 0.0)),
                     'one_sided': int(np.sum(worst == np.inf))}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rooms', type=int, default=2,
                        help='development rooms per room type (default 2)')
    parser.add_argument('--views', type=int, default=3, help='views per room (default 3)')
    parser.add_argument('--seed', type=int, default=0, help='Kinect noise seed (default 0)')
    parser.add_argument('--stride', type=int, default=PerceptionParams().feature_stride,
                        help='the stride compared with every point (default: the pipeline\'s '
                             'feature_stride, %(default)s)')
    parser.add_argument('--quick', action='store_true', help='1 room per type, 1 view')
    parser.add_argument('--json', help='also write the table to this JSON file')
    args = parser.parse_args(argv)
    if args.rooms < 1 or args.views < 1:
        parser.error('--rooms and --views must be >= 1')
    if args.stride < 2:
        parser.error(f'--stride: expected an int >= 2 (1 is what it is compared with), '
                     f'got {args.stride}')
    if args.seed < 0:
        parser.error(f'--seed: expected >= 0, got {args.seed}')
    prepare_output(parser, '--json', args.json)
    rooms, views = (1, 1) if args.quick else (args.rooms, args.views)
    from sim_bridge.scene_format import ROOM_TYPES
    seeds = list(range(DEV_SEED_OFFSET, DEV_SEED_OFFSET + rooms))
    t0 = time.perf_counter()
    result = compare(room_frames(ROOM_TYPES, seeds, views_per_room=views, noise_seed=args.seed),
                     PerceptionParams(), args.stride)
    table = summarise(result['diff'])
    cpu = {s: float(np.median(t)) if t else float('nan') for s, t in result['cpu_ms'].items()}
    print(f'{result["frames"]} frames: development rooms of {", ".join(ROOM_TYPES)} (layout seeds '
          f'{seeds[0]}-{seeds[-1]}), {views} views each; {result["segments"]} segments at both '
          f'strides ({result["lost"]} with no point at stride {args.stride}); load average '
          f'{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; {time.perf_counter() - t0:.0f} s')
    print(f'{"|stride " + str(args.stride) + " - stride 1|":24s} {"median":>9s} {"p95":>9s} '
          f'{"max":>9s} {"identical":>9s} {"one-sided":>9s}')
    for name, row in table.items():
        print(f'{name:24s} {row["median"]:9.4g} {row["p95"]:9.4g} {row["max"]:9.4g} '
              f'{row["identical"]:9.3f} {row["one_sided"]:9d}')
    print(f'node features, median CPU ms per frame: stride {args.stride} {cpu[args.stride]:.1f}, '
          f'stride 1 {cpu[1]:.1f}')
    if args.json:
        out = {'frames': result['frames'], 'seeds': seeds, 'views': views,
               'noise_seed': args.seed, 'stride': args.stride, 'segments': result['segments'],
               'lost': result['lost'], 'groups': table,
               'median_cpu_ms': {str(s): v for s, v in cpu.items()},
               'load_average': os.getloadavg()[0],
               'command': 'python -m perception_node.evaluation.feature_stride '
                          + ' '.join(argv if argv is not None else sys.argv[1:])}
        with open(args.json, 'w') as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
