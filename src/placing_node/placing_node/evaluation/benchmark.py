"""Speed benchmark of placing_node (a benchmark, not a timed test).

Measures, per object-area pair, on perceived clouds:

* features of 1,000 candidate placements (target: at most 1 s);
* ranking one object with 300 candidates (target: at most 0.5 s);
* simulated stability checks, one at a time and batched (target: at most
  0.1 s per check; the thesis took 3.8 s).

and prints the ratios to the targets (< 1 means faster than the target).

``--large-table`` times instead the node's work for one request with
``check_stability`` on a large flat table: a 1 m x 1 m grid of 199 x 199
points 5 mm apart (39,601 points; the area's collision model takes at most
``CloudModelSettings.max_area_voxels`` = 40,000 voxels of 5 mm, and the grid
fills 33,489), with a box and a plate, the node's default settings and the
shipped model (neither ``box|table`` nor ``plate|table`` is one of its tasks, so the
vote of all tasks ranks, as in the node).

    python -m placing_node.evaluation.benchmark --seed 0 --quick
    python -m placing_node.evaluation.benchmark --seed 0 --large-table [--no-area-merge]
"""

import argparse
import time

import numpy as np

from placing_node import catalog
from placing_node.candidates import sample_candidates
from placing_node.cloud_models import CloudModelSettings, CloudStabilityChecker, area_model_from_cloud, first_stable
from placing_node.dataset import perceive
from placing_node.features import placement_features
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.ranking import (PlacementModel, RankSettings, check_placing_clouds, rank_placements,
                                  shipped_model_path)
from placing_node.views import voxel_downsample

THESIS_CHECK_S = 3.8
RANK_TARGET_S = 0.5
CHECK_TARGET_S = 0.1


def _best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def large_table(side=199, spacing=0.005):
    """A flat table top, (side * side, 3) float, metres: a square grid at z = 0 centred on the origin."""
    g = (np.arange(side) - (side - 1) / 2) * spacing
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])


def box_cloud(rng, half_extents=(0.04, 0.03, 0.02), n=400):
    """Points on the faces of a box (n, 3), metres, centred on the origin (an 8 x 6 x 4 cm box)."""
    pts = rng.uniform(-1.0, 1.0, (n, 3))
    pts[np.arange(n), rng.integers(0, 3, n)] = rng.choice([-1.0, 1.0], n)
    return pts * half_extents


def time_request(object_points, area_points, model, seed, top_k=5, max_checks=30, settings=RankSettings()):
    """Time the node's work for one request with ``check_stability`` (seconds).

    As ``placing_node.node`` does it (:func:`placing_node.ranking.rank_and_screen`, split
    into its three stages to time them): check the clouds and build the collision models
    from them (``build_s``); sample ``settings.n_candidates`` candidates, drop those that
    start in collision and rank the rest (``rank_s``); simulate the best-ranked in order
    until ``top_k`` stay, at most ``max_checks`` (``check_s``; ``simulated`` of them,
    ``stayed`` stayed).

    Parameters
    ----------
    object_points : (n_o, 3) float, metres (centred here, as the node centres it)
    area_points : (n_a, 3) float, metres, z up
    model : PlacementModel, already chosen for the pair (``for_pair``)
    seed : int, of the candidate sampling (the node's ``seed`` parameter)
    """
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    obj, area = check_placing_clouds(object_points - object_points.mean(axis=0), area_points, settings)
    with CloudStabilityChecker(obj, area, settings.collision_models) as checker:
        t1 = time.perf_counter()
        ranked = rank_placements(obj, area, model, settings.n_candidates, rng, settings, checker)
        t2 = time.perf_counter()
        screened = first_stable(checker, ranked.rotations, ranked.translations, top_k, max_checks)
        t3 = time.perf_counter()
    return {'build_s': t1 - t0, 'rank_s': t2 - t1, 'check_s': t3 - t2,
            'simulated': screened.checked, 'stayed': len(screened.passed)}


def large_table_benchmark(seed, repeats, model_path=None, area_merge=True):
    """Print the times of :func:`time_request` on :func:`large_table` for a box and a plate
    (the best of ``repeats``; each repeat does the same seeded work) and their ratios to the targets.

    ``area_merge`` false times the area model without its flat merge
    (``CloudModelSettings.area_merge``); everything else is the node's default.
    """
    rng = np.random.default_rng(seed)
    table = large_table()
    saved = PlacementModel.load(model_path or shipped_model_path())
    # the node's defaults: 300 candidates, hull / parts models
    settings = RankSettings(reject_colliding=True,
                            collision_models=CloudModelSettings(area_merge=area_merge))
    voxels = len(voxel_downsample(table, settings.collision_models.area_voxel))
    parts = len(area_model_from_cloud(table, settings.collision_models).parts)
    print(f'1 m x 1 m table: {len(table)} points, {voxels} voxels of 5 mm (at most '
          f'{settings.collision_models.max_area_voxels} accepted), {parts} convex parts '
          f"(area_merge {'true' if area_merge else 'false'}); top_k 5, at most 30 simulated, "
          f'{settings.n_candidates} candidates, colliding ones dropped; best of {repeats}')
    print('\n| object | points | build (s) | rank (s) | rank / 0.5 s target | check (s) | simulated | '
          'check per simulation (s) | per simulation / 0.1 s target | stayed |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for name, cloud in (('box', box_cloud(rng)), ('plate', perceive(catalog.build_object('plate'), rng))):
        model, _ = saved.for_pair(name, 'table')
        runs = [time_request(cloud, table, model, seed, settings=settings) for _ in range(repeats)]
        best = {k: min(r[k] for r in runs) for k in ('build_s', 'rank_s', 'check_s')}
        simulated, stayed = runs[0]['simulated'], runs[0]['stayed']
        per_check = best['check_s'] / max(simulated, 1)
        print(f"| {name} | {len(cloud)} | {best['build_s']:.2f} | {best['rank_s']:.2f} | "
              f"{best['rank_s'] / RANK_TARGET_S:.2f} | {best['check_s']:.2f} | {simulated} | {per_check:.3f} | "
              f"{per_check / CHECK_TARGET_S:.2f} | {stayed} |", flush=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='4 pairs, 1 repeat, 64 simulated checks')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--large-table', action='store_true',
                        help='only: one request with check_stability on a 1 m x 1 m table of 39,601 points, '
                             'a box and a plate (what docs/results/placing.md reports under "The node")')
    parser.add_argument('--no-area-merge', action='store_true',
                        help='with --large-table: the area model without merging flat neighbouring parts '
                             '(CloudModelSettings.area_merge false; 169 slabs instead of 1)')
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f'--repeats: expected >= 1, got {args.repeats}')
    if args.no_area_merge and not args.large_table:
        parser.error('--no-area-merge: only with --large-table (the other checks use the true models)')
    if args.large_table:
        large_table_benchmark(args.seed, 1 if args.quick else args.repeats, area_merge=not args.no_area_merge)
        return
    rng = np.random.default_rng(args.seed)
    pairs = [catalog.PAIRS[i] for i in (0, 1, 17, 23)] if args.quick else list(catalog.PAIRS)
    repeats = 1 if args.quick else args.repeats
    n_sim = 64 if args.quick else 256
    model = PlacementModel(np.zeros((1, 145)), [0.0], ['zero'])
    rows = []
    for o, a in pairs:
        obj, area = catalog.build_object(o), catalog.build_area(a)
        oc, ac = perceive(obj, rng), perceive(area, rng)
        rot, trans = sample_candidates(oc, ac, 1000, rng)
        t_feat = _best_of(lambda: placement_features(oc, ac, rot, trans), repeats)
        t_rank = _best_of(lambda: rank_placements(oc, ac, model, 5, np.random.default_rng(0),
                                                  RankSettings(n_candidates=300)), repeats)
        t_free = _best_of(lambda: rank_placements(oc, ac, model, 5, np.random.default_rng(0),
                                                  RankSettings(n_candidates=300, reject_colliding=True)), repeats)
        sims = {}
        for batch in (1, 32):
            with StabilityLabeller(obj, area, LabelSettings(batch=batch)) as lab:
                k = n_sim if batch > 1 else n_sim // 8
                t = time.perf_counter()
                _, colliding, _ = lab.label(rot[:k], trans[:k])
                sims[batch] = (time.perf_counter() - t) / k
        rows.append((o, a, len(oc), len(ac), t_feat, t_rank, sims[1], sims[32], t_free))
        print(f'{o:>14s} {a:>16s}: {len(oc):5d}/{len(ac):5d} pts  features(1000) {t_feat:.3f} s  '
              f'rank(300) {t_rank:.3f} s ({t_free:.3f} s collision-free)  check {sims[1] * 1e3:.1f} ms single, '
              f'{sims[32] * 1e3:.1f} ms batched', flush=True)
    r = np.array([row[4:] for row in rows])
    print('\n| measure | median | worst | target | median / target | thesis / median |')
    print('|---|---|---|---|---|---|')
    print(f'| features of 1,000 candidates (s) | {np.median(r[:, 0]):.3f} | {r[:, 0].max():.3f} | 1.0 | '
          f'{np.median(r[:, 0]):.2f} | |')
    print(f'| ranking one object, 300 candidates (s) | {np.median(r[:, 1]):.3f} | {r[:, 1].max():.3f} | 0.5 | '
          f'{np.median(r[:, 1]) / RANK_TARGET_S:.2f} | |')
    print(f'| ranking one object, 300 candidates, colliding ones dropped first (the node\'s default) (s) | '
          f'{np.median(r[:, 4]):.3f} | {r[:, 4].max():.3f} | 0.5 | {np.median(r[:, 4]) / RANK_TARGET_S:.2f} | |')
    for col, label in ((2, 'one at a time'), (3, 'batched, 32 worlds in one')):
        print(f'| stability check, {label} (s) | {np.median(r[:, col]):.4f} | {r[:, col].max():.4f} | 0.1 | '
              f'{np.median(r[:, col]) / CHECK_TARGET_S:.2f} | {THESIS_CHECK_S / np.median(r[:, col]):.0f}x |')


if __name__ == '__main__':
    main()
