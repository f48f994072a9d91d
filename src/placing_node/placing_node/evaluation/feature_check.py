"""Recompute the features of a data set's placements and compare them with the stored ones.

A data set from ``build_dataset`` stores, with each placement's features ``X``,
the clouds and poses they were computed from.  This program computes them again
with the current :func:`placing_node.features.placement_features`, pair by
pair, and prints how many values differ and the largest relative difference:
``0`` and ``0`` when the code computes what the code that built the data set
computed, bit for bit (the check of a change meant only to make it faster).

    python -m placing_node.evaluation.feature_check --data out/placing/dev300_seed1.npz
"""

import argparse
import time

import numpy as np

from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset
from placing_node.features import FeatureSettings, placement_features


def compare_features(data, settings=FeatureSettings(), pairs=None, log=None):
    """Compare the stored features of a data set with freshly computed ones.

    Parameters
    ----------
    data : dict of arrays, from :func:`placing_node.dataset.load_dataset`
    settings : FeatureSettings, those the data set was built with
    pairs : sequence of int, optional, indices into ``data['pair_names']`` (default: all)
    log : callable taking a str, optional, called with one line per pair

    Returns
    -------
    dict
        ``values`` (int, values compared), ``unequal`` (int, values that differ),
        ``worst_relative`` (float, largest ``|new - old| / |old|`` among them, ``inf``
        where ``old`` is 0; 0.0 when none differ) and ``seconds`` (float, time spent
        computing features).
    """
    names = [str(n) for n in data['pair_names']]
    values = unequal = 0
    worst = 0.0
    seconds = 0.0
    for p in range(len(names)) if pairs is None else pairs:
        obj, area = names[p].split('|')
        rows = np.flatnonzero(data['pair'] == p)
        if not len(rows):
            continue
        t = time.perf_counter()
        new = placement_features(data[f'cloud_{obj}'], data[f'cloud_{area}'],
                                 data['rotations'][rows], data['translations'][rows], settings)
        seconds += time.perf_counter() - t
        old = data['X'][rows]
        differ = new != old
        values += old.size
        unequal += int(differ.sum())
        if differ.any():
            with np.errstate(divide='ignore'):
                worst = max(worst, float(np.max(np.abs(new - old)[differ] / np.abs(old[differ]))))
        if log:
            log(f'{names[p]:>32s}: {len(rows):5d} placements, '
                f'{int(differ.sum())} of {old.size} values differ')
    return {'values': values, 'unequal': unequal, 'worst_relative': worst, 'seconds': seconds}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', required=True, help='a data set from build_dataset (the development one)')
    parser.add_argument('--quick', action='store_true', help='the first 4 pairs only')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data, recipe='--seed 1 --per-split 300')
    data = load_dataset(args.data)
    pairs = range(min(4, len(data['pair_names']))) if args.quick else None
    out = compare_features(data, pairs=pairs, log=print)
    print(f"{out['values']} values compared ({out['values'] // data['X'].shape[1]} placements), "
          f"{out['unequal']} differ, largest relative difference {out['worst_relative']:.3g}; "
          f"features computed in {out['seconds']:.1f} s")


if __name__ == '__main__':
    main()
