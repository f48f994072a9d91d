"""Derive the six pose types of Sec. 3.1 from UTKinect-Action3D by k-means.

Usage::

    python -m ilcrf_node.evaluation.derive_poses --seed 0 \
        [--data-dir ../shared/data] [--out src/ilcrf_node/ilcrf_node/data/pose_types.npz]
"""

import argparse
import json
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_shared_data

from ..poses import KIND_NAMES, derive_pose_types
from ..skeleton import UTKINECT_LABELS, default_data_dir, load_utkinect_poses


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--data-dir', type=Path, default=default_data_dir())
    parser.add_argument('--out', type=Path,
                        default=Path(__file__).resolve().parents[1] / 'data' / 'pose_types.npz')
    parser.add_argument('--n-types', type=int, default=6)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='use every 5th frame')
    args = parser.parse_args(argv)
    require_shared_data(parser, args.data_dir, UTKINECT_LABELS)
    prepare_output(parser, '--out', args.out)
    poses, _ = load_utkinect_poses(args.data_dir, step=5 if args.quick else 1)
    library = derive_pose_types(poses, n_types=args.n_types, random_state=args.seed)
    library.save(args.out)
    summary = [{'type': i, 'kind': KIND_NAMES[int(library.kind[i])],
                'skeletons': int(library.counts[i]),
                'seat_height_m': None if np.isnan(library.seat_height[i])
                else round(float(library.seat_height[i]), 3),
                'head_height_m': round(float(library.joints[i, 0, 2]), 3)}
               for i in range(library.n_types)]
    print(json.dumps({'frames': int(len(poses)), 'out': str(args.out), 'types': summary}, indent=1))


if __name__ == '__main__':
    main()
