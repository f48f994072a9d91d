"""Figures of placing_node: the perceived clouds (cf. Fig. 7.5) and top-ranked placements.

    python -m placing_node.evaluation.figures --data out/placing/dataset.npz --seed 0 --outdir docs/figures
"""

import argparse
import os

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from placing_node import catalog  # noqa: E402
from placing_node.dataset import load_dataset, perceive  # noqa: E402
from placing_node.evaluation.build_dataset import require_dataset  # noqa: E402
from placing_node.evaluation.robot import train_model  # noqa: E402
from placing_node.ranking import RankSettings, rank_placements  # noqa: E402
from placing_node.svm import fit_tally  # noqa: E402


def _scatter(ax, pts, color, size=1.0):
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=size, c=color, depthshade=False, linewidths=0)


def _equal(ax, pts):
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2 + 1e-3
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_axis_off()


def clouds_figure(rng, path):
    names = list(catalog.OBJECT_BUILDERS) + list(catalog.AREA_BUILDERS)
    fig = plt.figure(figsize=(15, 6))
    for k, name in enumerate(names):
        model = catalog.build_object(name) if name in catalog.OBJECT_BUILDERS else catalog.build_area(name)
        pts = perceive(model, rng)
        ax = fig.add_subplot(2, 8, k + 1, projection='3d')
        ax.view_init(elev=25, azim=-60)
        _scatter(ax, pts, pts[:, 2], 0.8)
        _equal(ax, pts)
        ax.set_title(f'{name}\n{len(pts)} points', fontsize=8)
    fig.suptitle('Perceived clouds: 5 simulated Kinect views, biased toward the top (noisy, incomplete)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def ranked_figure(data, rng, path, pairs=(1, 4, 16, 23), max_iter=1500):
    fig = plt.figure(figsize=(14, 4))
    for k, p in enumerate(pairs):
        o, a = data['pair_names'][p].split('|')
        model = train_model(data, p, 'neno', max_iter)
        oc, ac = perceive(catalog.build_object(o), rng), perceive(catalog.build_area(a), rng)
        top = rank_placements(oc, ac, model, 1, rng, RankSettings(n_candidates=300))
        placed = oc @ top.rotations[0].T + top.translations[0]
        ax = fig.add_subplot(1, len(pairs), k + 1, projection='3d')
        ax.view_init(elev=20, azim=-70)
        _scatter(ax, ac, '0.6', 0.6)
        _scatter(ax, placed, 'tab:red', 1.2)
        _equal(ax, np.concatenate([ac, placed]))
        ax.set_title(f'{o} in {a}\n(NENO shared sparsity, top 1)', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/dataset.npz')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='only the clouds figure')
    parser.add_argument('--outdir', default='docs/figures')
    args = parser.parse_args(argv)
    if not args.quick:
        require_dataset(parser, args.data)
    os.makedirs(args.outdir, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    clouds_figure(rng, os.path.join(args.outdir, 'placing_clouds.png'))
    if not args.quick:
        with fit_tally() as fits:  # one line for the fits that stop at max_iter, not a warning each
            ranked_figure(load_dataset(args.data), rng, os.path.join(args.outdir, 'placing_ranked.png'))
        print(fits.summary())


if __name__ == '__main__':
    main()
