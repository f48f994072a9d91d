"""How well the cloud-model stability check agrees with the true-model labeller.

For every object-area pair (``catalog.PAIRS``), the object and the area are
perceived (simulated Kinect views, as for the data set), ``--per-pair``
candidate placements are sampled from the clouds as the data set generator
does, and each is simulated twice: with the true models
(:class:`~placing_node.labeller.StabilityLabeller`, the data set's labels)
and with models built from the clouds
(:class:`~placing_node.cloud_models.CloudStabilityChecker`, what the node
does).  A placement counts as stable for a model when it does not start in
collision with it and stays.  Reported, over the placements the true
labeller keeps (no start collision, as in the data set):

* agreement: the fraction with the same stable / unstable label;
* false-stable rate: the fraction of truly unstable placements the cloud
  check calls stable, and the fraction of cloud-stable ones that are truly
  unstable (what a caller of the node would see);
* the time of one check (one placement at a time, 2 s at 240 Hz with early
  stop) and of building the models.

Then, for the 10 tasks of Table 7.3 (``--requests``), the node's work for a
request with ``check_stability`` is timed: ranking 300 candidates with the
shipped model, building the models and simulating the best-ranked
placements until ``top_k`` = 5 stay (at most 30), with the node's default
settings (:class:`~placing_node.cloud_models.CloudModelSettings`).  The
placements simulated are labelled with the true models too (start collision, and
stability of those returned).

    python -m placing_node.evaluation.cloud_check --seed 0 --per-pair 100 --out out/placing/cloud_check.json
"""

import argparse
import json
import time

import numpy as np

from placing_node import catalog
from placing_node.candidates import sample_candidates
from placing_node.cloud_models import CloudModelSettings, CloudStabilityChecker
from placing_node.dataset import perceive
from placing_node.evaluation.build_dataset import require_model
from placing_node.evaluation.robot import TABLE_7_3_TASKS
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.preferences import preferred
from placing_node.ranking import PlacementModel, RankSettings, rank_and_screen, shipped_model_path



def run_pair(object_name, area_name, n, rng, variants):
    """True labels and each variant's labels (and timings) for ``n`` sampled placements of a pair."""
    obj, area = catalog.build_object(object_name), catalog.build_area(area_name)
    oc, ac = perceive(obj, rng), perceive(area, rng)
    rot, trans = sample_candidates(oc, ac, n, rng)
    with StabilityLabeller(obj, area, LabelSettings()) as lab:
        true_stable, true_colliding, _ = lab.label(rot, trans)
    out = {'pair': f'{object_name}|{area_name}', 'true_stable': true_stable.tolist(),
           'true_colliding': true_colliding.tolist()}
    for name, settings in variants.items():
        t0 = time.perf_counter()
        with CloudStabilityChecker(oc, ac, settings) as checker:
            t_build = time.perf_counter() - t0
            t0 = time.perf_counter()
            res = [checker.check(rot[i:i + 1], trans[i:i + 1]) for i in range(len(rot))]
            t_check = (time.perf_counter() - t0) / len(rot)
            n_parts = len(checker.object_model.shape.parts)
            n_boxes = len(checker.area_model.parts)
        out[name] = {'stable': [bool(s[0]) for s, _ in res], 'colliding': [bool(c[0]) for _, c in res],
                     'build_s': t_build, 'check_s': t_check, 'object_parts': n_parts, 'area_boxes': n_boxes}
    return out


def summarise(rows, name):
    """Agreement and false-stable rates of variant ``name`` over the true labeller's kept placements."""
    t_st, c_st, c_col = [], [], []
    for r in rows:
        keep = ~np.array(r['true_colliding'])
        t_st.append(np.array(r['true_stable'])[keep])
        c_st.append((np.array(r[name]['stable']) & ~np.array(r[name]['colliding']))[keep])
        c_col.append(np.array(r[name]['colliding'])[keep])
    t, c, col = (np.concatenate(a) for a in (t_st, c_st, c_col))
    return {'variant': name, 'n': int(len(t)), 'true_stable': int(t.sum()), 'cloud_stable': int(c.sum()),
            'agreement': float(np.mean(t == c)),
            'false_stable_rate': float(np.mean(c[~t])) if (~t).any() else float('nan'),
            'unstable_among_cloud_stable': float(np.mean(~t[c])) if c.any() else float('nan'),
            'missed_stable_rate': float(np.mean(~c[t])) if t.any() else float('nan'),
            'cloud_colliding_rate': float(np.mean(col)),
            # what the node's reject_colliding filter costs: truly stable placements it drops
            'stable_dropped_by_filter': float(np.mean(col[t])) if t.any() else float('nan'),
            'median_check_s': float(np.median([r[name]['check_s'] for r in rows])),
            'max_check_s': float(np.max([r[name]['check_s'] for r in rows])),
            'median_build_s': float(np.median([r[name]['build_s'] for r in rows]))}


def time_request(object_name, area_name, model, rng, top_k=5, max_checks=30, n_candidates=300,
                 settings=CloudModelSettings(), known_pair=True):
    """Time the node's work for one request with check_stability (seconds) and label its answer.

    The request is ranked as the node ranks it: by the pair's own task model
    when ``model`` has one and ``known_pair`` (``known_pair_model``), else by the vote.
    """
    model, _ = model.for_pair(object_name, area_name, known_pair)
    obj, area = catalog.build_object(object_name), catalog.build_area(area_name)
    oc, ac = perceive(obj, rng), perceive(area, rng)
    centre = oc.mean(axis=0)
    t0 = time.perf_counter()
    ranked, screened = rank_and_screen(oc - centre, ac, model, n_candidates, rng,
                                       RankSettings(n_candidates=n_candidates, reject_colliding=True,
                                                    collision_models=settings), top_k, max_checks)
    total = time.perf_counter() - t0
    # the simulated placements, labelled with the true models too; the true model's frame is
    # the cloud's (perceive keeps the model frame)
    rot = ranked.rotations[:screened.examined]
    trans = ranked.translations[:screened.examined] - rot @ centre
    with StabilityLabeller(obj, area, LabelSettings()) as lab:
        stable, colliding, final = lab.label(rot, trans)
    truly = (stable & ~colliding)[screened.passed]
    liked = truly & preferred(obj, area_name, final[screened.passed])
    return {'task': f'{object_name}|{area_name}', 'total_s': total,
            'examined': screened.examined, 'checked': screened.checked, 'colliding': screened.colliding, 'passed': len(screened.passed),
            'truly_colliding': int(colliding.sum()), 'truly_stable': truly.tolist(),
            'truly_stable_preferred': liked.tolist()}


# object model / area model of each variant; 'hull' is the node's default (area parts with
# CloudModelSettings.area_merge's default), 'hull_unmerged' the same without the flat merge
VARIANTS = {
    'parts': CloudModelSettings(decomposition='parts', area_model='parts'),
    'hull': CloudModelSettings(decomposition='hull', area_model='parts'),
    'hull_unmerged': CloudModelSettings(decomposition='hull', area_model='parts', area_merge=False),
    'cubes': CloudModelSettings(decomposition='parts', area_model='cubes'),
    'hull_cubes': CloudModelSettings(decomposition='hull', area_model='cubes'),
}


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--per-pair', type=int, default=100, help='placements per pair (0: only the timed requests)')
    parser.add_argument('--quick', action='store_true', help='4 pairs, 20 placements each')
    parser.add_argument('--variants', nargs='+', default=['hull', 'parts'], choices=list(VARIANTS),
                        help='cloud-model variants (object / area): parts = parts / parts, hull = hull / parts '
                             '(the default), hull_unmerged = hull / parts without merging flat neighbouring '
                             'parts (area_merge false), cubes = parts / cubes, hull_cubes = hull / cubes')
    parser.add_argument('--requests', type=int, default=10,
                        help='time this many requests with check_stability (Table 7.3 tasks; 0: none)')
    parser.add_argument('--model', default=shipped_model_path(),
                        help='placing model (.npz) of the timed requests; default: the shipped model')
    parser.add_argument('--vote', action='store_true',
                        help="rank the timed requests by the vote of all tasks (the node's known_pair_model false)")
    parser.add_argument('--pairs', nargs='+', metavar='OBJECT|AREA', default=None,
                        help='only these pairs (default: all 27), e.g. martini_glass|stemware_holder')
    parser.add_argument('--out', default='out/placing/cloud_check.json')
    args = parser.parse_args(argv)
    require_model(parser, args.model)
    prepare_output(parser, '--out', args.out)
    variants = {v: VARIANTS[v] for v in args.variants}
    rng = np.random.default_rng(args.seed)
    pairs = catalog.PAIRS
    if args.pairs:
        unknown = [p for p in args.pairs if tuple(p.split('|')) not in set(pairs)]
        if unknown:
            parser.error(f'--pairs: unknown pairs {unknown}; known: ' + ' '.join('|'.join(p) for p in pairs))
        pairs = [tuple(p.split('|')) for p in args.pairs]
    n = args.per_pair
    if args.quick:
        pairs = [('plate', 'rack1'), ('mug', 'flat'), ('martini_glass', 'stemware_holder'), ('spoon', 'pen_holder')]
        n = 20
    t0 = time.time()
    rows = []
    for o, a in (pairs if n > 0 else []):  # --per-pair 0: the timed requests only
        rows.append(run_pair(o, a, n, rng, variants))
        line = ', '.join(f"{v} {summarise(rows[-1:], v)['agreement']:.2f}" for v in variants)
        print(f'{o}|{a}: agreement {line}', flush=True)
    summary = [summarise(rows, v) for v in variants] if rows else []
    model = PlacementModel.load(args.model)
    requests = [time_request(*task.split('|'), model, rng, known_pair=not args.vote)
                for task in TABLE_7_3_TASKS[:args.requests]]
    with open(args.out, 'w') as f:
        json.dump({'seed': args.seed, 'per_pair': n, 'summary': summary, 'rows': rows, 'requests': requests},
                  f, indent=1)
    if summary:
        print_summary(summary)
        print(f'({len(rows)} pairs x {n} placements in {time.time() - t0:.0f} s)')
    if requests:
        print_requests(requests)


def print_summary(summary):
    """The agreement table of :func:`summarise` rows, in Markdown."""
    print('\n| variant | placements | truly stable | cloud-stable | agreement | false-stable rate | '
          'unstable among cloud-stable | missed stable | stable dropped by the collision filter | '
          'median check (s) | worst pair check (s) | median build (s) |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|')
    for s in summary:
        print(f"| {s['variant']} | {s['n']} | {s['true_stable']} | {s['cloud_stable']} | {s['agreement']:.3f} | "
              f"{s['false_stable_rate']:.3f} | {s['unstable_among_cloud_stable']:.3f} | {s['missed_stable_rate']:.3f} | "
              f"{s.get('stable_dropped_by_filter', float('nan')):.3f} | {s['median_check_s']:.4f} | {s['max_check_s']:.4f} | {s['median_build_s']:.2f} |")


def print_requests(requests):
    """The table of :func:`time_request` rows, in Markdown."""
    print('\n| task | total (s) | examined | simulated | in collision with the true models | passed | '
          'truly stable | truly stable and preferred |')
    print('|---|---|---|---|---|---|---|---|')
    for r in requests:
        print(f"| {r['task'].replace('|', ' / ')} | {r['total_s']:.2f} | {r['examined']} | {r['checked']} | "
              f"{r['truly_colliding']} | {r['passed']} | {sum(r['truly_stable'])} | "
              f"{sum(r['truly_stable_preferred'])} |")
    totals = [r['total_s'] for r in requests]
    passed = sum(r['passed'] for r in requests)
    print(f'request with check_stability: median {np.median(totals):.2f} s, max {np.max(totals):.2f} s; '
          f"{sum(sum(r['truly_stable']) for r in requests)} of {passed} returned placements truly stable, "
          f"{sum(sum(r['truly_stable_preferred']) for r in requests)} also preferred")


if __name__ == '__main__':
    main()
