"""Build the simulation-labelled placing data set (thesis Sec. 7.5.1).

    python -m placing_node.evaluation.build_dataset --seed 0 --quick
    python -m placing_node.evaluation.build_dataset --seed 0 --per-split 900 --out out/placing/dataset.npz
"""

import argparse
import time
from dataclasses import replace

import numpy as np

from placing_node.candidates import CandidateSettings
from placing_node.dataset import DatasetSettings, build_dataset


# The start-up checks of the programs are perception_node's (perception_node.evaluation.cli);
# every program imports it when it runs (in these checks and at the top of its main), not with
# the module, so that placing_node's modules import with this package alone (test_ros_free).

def require_dataset(parser, path, recipe='--seed 0'):
    """Return the data set ``path`` (``--data``), or end with ``parser.error`` (exit 2) naming
    the ``build_dataset`` command (``recipe``: its seed and size options) that makes it."""
    from perception_node.evaluation.cli import require_input
    return require_input(parser, '--data', path, 'make it with: python -m '
                         f'placing_node.evaluation.build_dataset {recipe} --out {path}')


def require_model(parser, path):
    """Return the saved model ``path`` (``--model``), or end with ``parser.error`` (exit 2)."""
    from perception_node.evaluation.cli import require_input
    return require_input(parser, '--model', path, 'make it with: python -m '
                         f'placing_node.evaluation.train_model --out {path}')


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see above
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='100 placements per pair and split')
    parser.add_argument('--per-split', type=int, default=900, help='placements sampled per pair and split')
    parser.add_argument('--canonical-fraction', type=float, default=CandidateSettings().canonical_fraction,
                        help='fraction of candidates in one of the six axis-aligned orientations (the rest '
                             'uniformly random; a diagnostic, the data sets of docs/ use the default)')
    parser.add_argument('--out', default='out/placing/dataset.npz', help='output .npz path')
    args = parser.parse_args(argv)
    if not 0 <= args.canonical_fraction <= 1:
        parser.error(f'--canonical-fraction: expected [0, 1], got {args.canonical_fraction}')
    prepare_output(parser, '--out', args.out)
    per_split = 100 if args.quick else args.per_split
    settings = replace(DatasetSettings(), per_split=per_split,
                       candidates=replace(CandidateSettings(), canonical_fraction=args.canonical_fraction))
    t0 = time.time()
    data = build_dataset(args.seed, settings, log=lambda m: print(m, flush=True))
    np.savez_compressed(args.out, **data)
    c = data['counts']
    print(f'sampled {c[:, 2].sum()}, colliding {c[:, 3].sum()}, kept {c[:, 4].sum()}, '
          f'stable {c[:, 5].sum()}, positive {c[:, 6].sum()} in {time.time() - t0:.0f} s -> {args.out}')


if __name__ == '__main__':
    main()
