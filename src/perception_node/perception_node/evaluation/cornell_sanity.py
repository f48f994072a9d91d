"""Sanity check of our node features against the Cornell RGB-D scene statistics.

The same 52 columns (the check fails if the names differ from the data
set's header) and, for classes that both have, comparable ranges: for each
class and feature, the median of our segments is compared with the 10th-90th
percentile range of the Cornell segments of that class. Our segments are
those of sim_bridge test rooms, each given the class of its majority
ground-truth part (segments less than 90 % one class are left out).

What it can show: that the geometric columns (extents, heights, normals,
spectra, wall distance) behave like the data set's for walls, floors,
table tops and so on. What it cannot: the colour and HOG columns of a
rendered room with procedural textures are not those of real photographs,
so they are reported but not expected to agree.

Usage::

    python -m perception_node.evaluation.cornell_sanity [--data-dir DIR] [--rooms 2]
        [--views 4] [--seed 0] [--quick] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from ..features import NODE_FEATURE_NAMES
from ..pipeline import PerceptionParams, segment_scene
from .cli import prepare_output, require_shared_data
from .frames import room_frames

GEOMETRIC = ('horizontalExtent', 'zExtent', 'centroid_z', 'normal_z', 'linearness',
             'planarness', 'scatter', 'distance_from_wall')


def default_data_dir() -> Path:
    """``$SHARED_DATA_DIR``, else ``<repo root>/../shared/data``."""
    env = os.environ.get('SHARED_DATA_DIR')
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[4] / '..' / 'shared' / 'data'


def load_cornell(data_dir: Path):
    """Cornell node features of the office and home scenes.

    Returns
    -------
    names : tuple of str
        The 52 feature names of the office file's header.
    classes : (n,) str array
        Each segment's label name (``labels.txt``, 1-based).
    values : (n, 52) float64
    """
    root = Path(data_dir) / 'cornell_rgbd_scenes'
    if not root.is_dir():
        raise FileNotFoundError(f'Cornell data not found at {root} (use --data-dir or '
                                f'SHARED_DATA_DIR)')
    label_names = (root / 'labels.txt').read_text().split()
    names, rows = None, []
    for part in ('office', 'home'):
        lines = (root / f'{part}_data_nodefeats.txt').read_text().splitlines()
        header = [ln[1:].strip() for ln in lines if ln.startswith('#')]
        if part == 'office':
            names = tuple(header[3:])
        rows += [ln.split() for ln in lines if ln and ln[0] not in '#@']
    data = np.array(rows, dtype=np.float64)
    classes = np.array([label_names[int(k) - 1] for k in data[:, 2]])
    return names, classes, data[:, 3:]


def our_segments(frames, params):
    """Node features and majority class of our pure segments."""
    from sim_bridge.scene_format import PART_LABELS

    classes, values = [], []
    for frame in frames:
        scene = segment_scene(frame.points, frame.rgb, frame.eye, params)
        lab = scene.labels
        for k, seg_id in enumerate(scene.nodes.segment_ids):
            m = (lab == seg_id) & (frame.part >= 0)
            if not np.any(m):
                continue
            counts = np.bincount(frame.part_label[m])
            if counts.max() < 0.9 * m.sum():
                continue
            classes.append(PART_LABELS[int(np.argmax(counts))])
            values.append(scene.nodes.values[k])
    return np.array(classes), np.array(values).reshape(-1, len(NODE_FEATURE_NAMES))


def compare(cornell_classes, cornell_values, our_classes, our_values, min_segments=5):
    """Per class and column: Cornell p10/median/p90 and our median; inside-range flags."""
    rows = []
    for cls in sorted(set(cornell_classes) & set(our_classes)):
        c = cornell_values[cornell_classes == cls]
        o = our_values[our_classes == cls]
        if len(c) < min_segments or len(o) < min_segments:
            continue
        for j, name in enumerate(NODE_FEATURE_NAMES):
            cv, ov = c[:, j], o[:, j]
            ov = ov[np.isfinite(ov)]
            if len(ov) == 0:
                continue
            p10, med, p90 = np.percentile(cv, [10, 50, 90])
            ours = float(np.median(ov))
            rows.append({'class': cls, 'feature': name, 'cornell_n': int(len(c)),
                         'ours_n': int(len(ov)), 'cornell_p10': float(p10),
                         'cornell_median': float(med), 'cornell_p90': float(p90),
                         'ours_median': ours, 'inside': bool(p10 <= ours <= p90)})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--data-dir', type=Path, default=None,
                        help='folder holding cornell_rgbd_scenes/ (default: $SHARED_DATA_DIR, '
                             'else <repo>/../shared/data)')
    parser.add_argument('--rooms', type=int, default=2, help='test rooms per type (default 2)')
    parser.add_argument('--views', type=int, default=4, help='views per room (default 4)')
    parser.add_argument('--seed', type=int, default=0, help='Kinect noise seed (default 0)')
    parser.add_argument('--quick', action='store_true', help='1 room per type, 2 views')
    parser.add_argument('--json', help='write the comparison rows to this JSON file')
    args = parser.parse_args(argv)
    data_dir = require_shared_data(parser, args.data_dir or default_data_dir(),
                                   *(f'cornell_rgbd_scenes/{name}' for name in (
                                       'labels.txt', 'office_data_nodefeats.txt',
                                       'home_data_nodefeats.txt')))
    prepare_output(parser, '--json', args.json)
    names, c_classes, c_values = load_cornell(data_dir)
    if names != NODE_FEATURE_NAMES:
        print(f'column names differ from the data set header:\n ours {NODE_FEATURE_NAMES}\n '
              f'data {names}', file=sys.stderr)
        return 1
    print(f'columns: the 52 names equal the header of office_data_nodefeats.txt; '
          f'{len(c_values)} Cornell segments')
    from sim_bridge.scene_format import ROOM_TYPES
    rooms, views = (1, 2) if args.quick else (args.rooms, args.views)
    frames = room_frames(ROOM_TYPES, range(rooms), views_per_room=views, noise_seed=args.seed)
    o_classes, o_values = our_segments(frames, PerceptionParams())
    rows = compare(c_classes, c_values, o_classes, o_values)
    classes = sorted({r['class'] for r in rows})
    print(f'{len(o_values)} pure segments of ours; classes with >= 5 segments in both: '
          f'{", ".join(classes)}')
    print(f'\n{"class":14s} {"feature":18s} {"Cornell p10":>11s} {"median":>9s} {"p90":>9s} '
          f'{"ours median":>11s}  inside')
    for r in rows:
        if r['feature'] in GEOMETRIC or r['feature'] in ('HAvg', 'SAvg', 'VAvg'):
            print(f'{r["class"]:14s} {r["feature"]:18s} {r["cornell_p10"]:11.4g} '
                  f'{r["cornell_median"]:9.4g} {r["cornell_p90"]:9.4g} {r["ours_median"]:11.4g}  '
                  f'{"yes" if r["inside"] else "NO"}')
    geo = [r for r in rows if r['feature'] in GEOMETRIC]
    col = [r for r in rows if r['feature'] not in GEOMETRIC]
    print(f'\nour median inside the Cornell 10-90 % range: geometric columns '
          f'{sum(r["inside"] for r in geo)}/{len(geo)}, colour and HOG columns '
          f'{sum(r["inside"] for r in col)}/{len(col)}')
    if args.json:
        with open(args.json, 'w') as fh:
            json.dump({'rows': rows, 'classes': classes,
                       'command': 'python -m perception_node.evaluation.cornell_sanity '
                                  + ' '.join(argv if argv is not None else sys.argv[1:])},
                      fh, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
