"""A data set's features recomputed from exact, complete clouds (diagnostic; thesis Fig. 7.5).

The thesis shows two kinds of clouds (Fig. 7.5): "perfect point-clouds
extracted from object models" and the raw Kinect clouds of its robot
experiments.  Our data sets use simulated Kinect views, noisy and seen only
from above (:mod:`placing_node.views`), as the issue asks.  This program asks
how much of the NENO gap those clouds cause: it keeps every placement, label
and split of a data set (the same rotations and translations, labelled by
simulation of the true models) and recomputes only the 145 features of
Sec. 7.4.1 from clouds with exact depths, no dropout, and six views from
75 degrees above to 75 degrees below, so that undersides are seen
(``--views complete``), or from the Kinect's five views from above with exact
depths and no dropout (``--views top``, noise removed but not
incompleteness).  "Exact" means PyBullet's ray hits without sensor noise,
which lie on the collision shapes' margin (about 2 mm out), as the Kinect
clouds' do before their noise.  Feed its output to
:mod:`placing_node.evaluation.neno_diagnosis`; point it only at a DEVELOPMENT
data set.

    python -m placing_node.evaluation.perfect_clouds --data out/placing/dev300_seed1.npz \\
        --seed 1 --out out/placing/dev300_seed1_perfect.npz
"""

import argparse
import time

import numpy as np

from placing_node.dataset import load_dataset, perceive_all
from placing_node.evaluation.build_dataset import require_dataset
from placing_node.features import FeatureSettings, placement_features
from placing_node.views import ViewSettings

PERFECT_VIEWS = ViewSettings(n_views=6, width=128, height=96, max_incidence_deg=89.0, dropout=0.0,
                             elevations_deg=(75.0, 45.0, 15.0, -15.0, -45.0, -75.0), noise_scale=0.0)
# the Kinect's five views from above, with exact depths and no dropout: noise without incompleteness
EXACT_TOP_VIEWS = ViewSettings(dropout=0.0, noise_scale=0.0)
VIEWS = {'complete': PERFECT_VIEWS, 'top': EXACT_TOP_VIEWS}


def perfect_clouds(pairs, seed, settings=PERFECT_VIEWS):
    """Exact, complete clouds of the objects and areas of ``pairs``, in their model frames.

    Parameters
    ----------
    pairs : sequence of (object, area) names of :mod:`placing_node.catalog`
    seed : int, seeds the view azimuths
    settings : ViewSettings

    Returns
    -------
    dict name -> (n, 3) float64, metres (:func:`placing_node.dataset.perceive_all`)
    """
    return perceive_all(np.random.default_rng(seed), settings, pairs)


def refeaturised(data, clouds, settings=FeatureSettings()):
    """A copy of ``data`` whose ``X`` and ``cloud_<name>`` come from ``clouds``.

    Parameters
    ----------
    data : dict of arrays, from :func:`placing_node.dataset.load_dataset`
    clouds : dict name -> (n, 3) float64, metres, model frame
    settings : FeatureSettings

    Returns
    -------
    dict of arrays, the same placements, labels and splits
    """
    X = np.empty_like(data['X'])
    for p, name in enumerate(data['pair_names']):
        obj, area = str(name).split('|')
        rows = np.nonzero(data['pair'] == p)[0]
        if len(rows):
            X[rows] = placement_features(clouds[obj], clouds[area], data['rotations'][rows],
                                         data['translations'][rows], settings)
    out = dict(data, X=X)
    out.update({f'cloud_{k}': v for k, v in clouds.items()})
    return out


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', required=True, help='a DEVELOPMENT data set from build_dataset')
    parser.add_argument('--seed', type=int, default=1, help='seeds the view azimuths')
    parser.add_argument('--views', choices=sorted(VIEWS), default='complete',
                        help='complete: six exact views around the model; top: the Kinect views, exact')
    parser.add_argument('--out', required=True, help='output .npz path')
    args = parser.parse_args(argv)
    require_dataset(parser, args.data, recipe='--seed 1 --per-split 300')
    prepare_output(parser, '--out', args.out)
    data = load_dataset(args.data)
    pairs = [tuple(str(n).split('|')) for n in data['pair_names']]
    t0 = time.perf_counter()
    clouds = perfect_clouds(pairs, args.seed, VIEWS[args.views])
    for name in sorted(clouds):
        print(f'{name:>16s}: {len(data[f"cloud_{name}"]):5d} Kinect points -> {len(clouds[name]):5d} exact')
    out = refeaturised(data, clouds)
    np.savez_compressed(args.out, **out)
    print(f'{len(out["X"])} placements re-featurised in {time.perf_counter() - t0:.1f} s -> {args.out}')


if __name__ == '__main__':
    main()
