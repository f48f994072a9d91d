"""Scene arrangement evaluation of Sec. 5.2 (Table 5.2, Fig. 5.6, Fig. 5.7).

Rooms come from the sim_bridge generator (7 offices, 7 kitchens, 6 living rooms
by default, like the thesis's 20 rooms, each with several arrangements) or from
a folder of scene JSON files.  Five-fold cross-validation by room with folds
fixed by ``--seed``; two scenarios:

* partial: a test arrangement with every instance of one object type removed;
  the method places that type (as many instances as were removed), with the
  rest of the arrangement as context;
* empty: the test room with no objects; the method places every object of the
  arrangement.

Metrics: location difference (3-D distance to the nearest labelled object of
the same type) and height difference, averaged per object type, then over all
queries of a fold; reported as mean and standard deviation over the folds.

Examples::

    python -m ilcrf_node.evaluation.arrangement --quick
    python -m ilcrf_node.evaluation.arrangement --seed 0 --out out/table52.json
    python -m ilcrf_node.evaluation.arrangement --methods ilcrf --sweep alpha_h
    python -m ilcrf_node.evaluation.arrangement --methods flcrf --sweep K
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_input

from ..arrangement_metrics import placement_errors
from ..baselines import METHOD_LABELS, METHODS, HumanObjArranger, make_method
from ..ilcrf import ILCRF
from ..scene_adapter import generate_labelled_rooms, load_scene_files
from ..skeleton import default_data_dir
from .train_default_model import SCENE_DIR_HOW

SCENARIOS = ('partial', 'empty')


def make_folds(n_rooms, n_folds, seed):
    """Test-room indices of each fold: a seeded permutation cut into ``n_folds`` parts."""
    if not 2 <= n_folds <= n_rooms:
        raise ValueError(f'n_folds: expected 2..{n_rooms}, got {n_folds}')
    perm = np.random.default_rng(seed).permutation(n_rooms)
    return [np.sort(part) for part in np.array_split(perm, n_folds)]


def make_queries(rooms, test_idx, scenario, rng, max_classes=None, max_arrangements=None):
    """Arrangement queries of one fold.

    Returns
    -------
    list of dict
        ``room``, ``arrangement`` (indices), ``classes`` (to place), ``existing``
        (Arrangement of the context objects or None) and ``truth``.
    """
    out = []
    for r in test_idx:
        arrs = rooms[r].arrangements[:max_arrangements]
        for a, arr in enumerate(arrs):
            if len(arr) == 0:
                continue
            if scenario == 'empty':
                out.append({'room': int(r), 'arrangement': a, 'classes': arr.classes,
                            'existing': None, 'truth': arr})
                continue
            types = sorted(set(arr.classes))
            if max_classes is not None and len(types) > max_classes:
                types = sorted(rng.choice(types, size=max_classes, replace=False).tolist())
            for t in types:
                mask = np.array([c == t for c in arr.classes])
                out.append({'room': int(r), 'arrangement': a,
                            'classes': tuple(c for c in arr.classes if c == t),
                            'existing': arr.subset(~mask), 'truth': arr})
    return out


def fit_methods(names, train_rooms, train_geos, ilcrf_kwargs, n_humans):
    """Fit every method once (Human+obj reuses the fitted ILCRF-H and Obj)."""
    fitted = {}
    for name in names:
        if name == 'human_obj':
            continue
        fitted[name] = make_method(name, ilcrf_kwargs, n_humans=n_humans).fit(
            train_rooms, geometries=train_geos)
    if 'human_obj' in names:
        human = fitted.get('ilcrf_h') or make_method('ilcrf_h', ilcrf_kwargs).fit(
            train_rooms, geometries=train_geos)
        obj = fitted.get('obj') or make_method('obj', ilcrf_kwargs).fit(train_rooms)
        fitted['human_obj'] = HumanObjArranger.from_models(human, obj)
    return fitted


def run(rooms, methods, scenarios=SCENARIOS, n_folds=5, seed=0, ilcrf_kwargs=None, n_humans=5,
        max_classes=None, max_arrangements=None, log=print):
    """Cross-validate methods on rooms; returns per-fold mean errors and per-class errors.

    Returns
    -------
    dict
        ``results[method][scenario] = {'location': [per fold], 'height': [per fold],
        'per_class': {class: [location, ...]}, 'queries': int}``.
    """
    ilcrf_kwargs = dict(ilcrf_kwargs or {})
    ilcrf_kwargs.setdefault('random_state', seed)
    geo_model = ILCRF(**ilcrf_kwargs)
    geos = [geo_model.prepare(r.room) for r in rooms]
    folds = make_folds(len(rooms), n_folds, seed)
    results = {m: {s: {'location': [], 'height': [], 'per_class': {}, 'queries': 0}
                   for s in scenarios} for m in methods}
    for f, test_idx in enumerate(folds):
        train_idx = np.setdiff1d(np.arange(len(rooms)), test_idx)
        kwargs = dict(ilcrf_kwargs, random_state=int(ilcrf_kwargs['random_state']) + f)
        t0 = time.time()
        fitted = fit_methods(methods, [rooms[i] for i in train_idx], [geos[i] for i in train_idx],
                             kwargs, n_humans)
        log(f'fold {f}: trained {len(fitted)} methods on {len(train_idx)} rooms '
            f'in {time.time() - t0:.0f} s')
        for scenario in scenarios:
            q_rng = np.random.default_rng([seed, f, SCENARIOS.index(scenario)])
            queries = make_queries(rooms, test_idx, scenario, q_rng, max_classes,
                                   max_arrangements)
            for name in methods:
                t0 = time.time()
                loc, height = [], []
                per_class = results[name][scenario]['per_class']
                for qi, q in enumerate(queries):
                    res = fitted[name].arrange(rooms[q['room']].room, q['classes'],
                                               existing=q['existing'],
                                               random_state=[seed, f, qi],
                                               geometry=geos[q['room']])
                    for cls, (dl, dh) in placement_errors(res.classes, res.positions,
                                                          q['truth']).items():
                        loc.append(dl)
                        height.append(dh)
                        per_class.setdefault(cls, []).append(dl)
                entry = results[name][scenario]
                entry['location'].append(float(np.mean(loc)))
                entry['height'].append(float(np.mean(height)))
                entry['queries'] += len(queries)
                log(f'fold {f} {scenario:7s} {name:9s}: location {np.mean(loc):.2f} m, '
                    f'height {np.mean(height):.2f} m ({len(queries)} queries, '
                    f'{time.time() - t0:.0f} s)')
    return results


def table(results, scenarios=SCENARIOS):
    """Markdown table in the layout of Table 5.2 (mean +- std over folds)."""
    head = '| method | ' + ' | '.join(f'{s} location (m) | {s} height (m)' for s in scenarios)
    lines = [head + ' |', '|---' * (1 + 2 * len(scenarios)) + '|']
    for name, per in results.items():
        cells = []
        for s in scenarios:
            loc, hgt = np.array(per[s]['location']), np.array(per[s]['height'])
            cells += [f'{loc.mean():.2f} ± {loc.std():.2f}', f'{hgt.mean():.2f} ± {hgt.std():.2f}']
        lines.append(f'| {METHOD_LABELS.get(name, name)} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def load_rooms(args):
    if args.scene_dir is not None:
        paths = sorted(Path(args.scene_dir).glob('*.json'))
        if not paths:
            raise SystemExit(f'--scene-dir: no *.json scene files in {args.scene_dir}')
        return load_scene_files(paths)
    counts = (('office', args.rooms_per_type[0]), ('kitchen', args.rooms_per_type[1]),
              ('living_room', args.rooms_per_type[2]))
    return generate_labelled_rooms(counts, n_arrangements=args.arrangements,
                                   first_seed=args.first_layout_seed)


def build_parser():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0, help='folds, training and sampling seed')
    parser.add_argument('--quick', action='store_true',
                        help='2 arrangements per room, 1 type per partial query, short chains')
    parser.add_argument('--methods', nargs='+', default=list(METHODS), choices=METHODS)
    parser.add_argument('--scenarios', nargs='+', default=list(SCENARIOS), choices=SCENARIOS)
    parser.add_argument('--folds', type=int, default=5)
    parser.add_argument('--scene-dir', type=Path, default=None,
                        help='folder of sim_bridge scene JSON files (default: generate rooms)')
    parser.add_argument('--data-dir', type=Path, default=default_data_dir(),
                        help='shared data folder (unused by this evaluation; rooms are generated)')
    parser.add_argument('--rooms-per-type', type=int, nargs=3, default=[7, 7, 6],
                        metavar=('OFFICE', 'KITCHEN', 'LIVING'))
    parser.add_argument('--arrangements', type=int, default=4, help='arrangements per room')
    parser.add_argument('--first-layout-seed', type=int, default=0)
    parser.add_argument('--max-classes', type=int, default=4,
                        help='object types per arrangement in the partial scenario (seeded)')
    parser.add_argument('--alpha-h', type=float, default=1.0)
    parser.add_argument('--n-humans', type=int, default=5, help='K of FLCRF')
    parser.add_argument('--train-iter', type=int, default=20)
    parser.add_argument('--test-iter', type=int, default=40)
    parser.add_argument('--burn-in', type=int, default=10)
    parser.add_argument('--sweep', choices=('none', 'alpha_h', 'K'), default='none')
    parser.add_argument('--sweep-values', type=float, nargs='+', default=None)
    parser.add_argument('--out', type=Path, default=None, help='write the results as JSON')
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    require_input(parser, '--scene-dir', args.scene_dir, SCENE_DIR_HOW)
    prepare_output(parser, '--out', args.out)
    if args.quick:
        args.arrangements = min(args.arrangements, 2)
        args.max_classes = 1
        args.train_iter, args.test_iter, args.burn_in = 8, 16, 5
    rooms = load_rooms(args)
    n_arr = sum(len(r.arrangements) for r in rooms)
    print(f'{len(rooms)} rooms, {n_arr} labelled arrangements, '
          f'{sum(len(a) for r in rooms for a in r.arrangements)} objects', file=sys.stderr)
    base = {'alpha_h': args.alpha_h, 'n_train_iter': args.train_iter,
            'n_test_iter': args.test_iter, 'burn_in': args.burn_in, 'random_state': args.seed}
    log = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    report = {'command': ' '.join(['python -m ilcrf_node.evaluation.arrangement']
                                  + (sys.argv[1:] if argv is None else list(argv))),
              'rooms': len(rooms), 'arrangements': n_arr, 'settings': vars(args) | {
                  'scene_dir': str(args.scene_dir), 'data_dir': str(args.data_dir),
                  'out': str(args.out)}}
    if args.sweep == 'none':
        results = run(rooms, args.methods, args.scenarios, args.folds, args.seed, base,
                      args.n_humans, args.max_classes, log=log)
        report['results'] = results
        print(table(results, args.scenarios))
    else:
        default = [0.1, 1, 10, 100, 1000, 10000] if args.sweep == 'alpha_h' \
            else [1, 2, 3, 5, 8, 12, 20]
        values = args.sweep_values or default
        report['sweep'] = {'parameter': args.sweep, 'values': values, 'results': []}
        for value in values:
            kwargs = dict(base)
            n_humans = args.n_humans
            if args.sweep == 'alpha_h':
                kwargs['alpha_h'] = float(value)
            else:
                n_humans = int(value)
            log(f'--- {args.sweep} = {value}')
            res = run(rooms, args.methods, args.scenarios, args.folds, args.seed, kwargs,
                      n_humans, args.max_classes, log=log)
            report['sweep']['results'].append(res)
            for name, per in res.items():
                print(f'{args.sweep}={value} {name}: ' + ', '.join(
                    f"{s} {np.mean(per[s]['location']):.2f} ± {np.std(per[s]['location']):.2f} m"
                    for s in args.scenarios), flush=True)
    if args.out is not None:
        args.out.write_text(json.dumps(report, indent=1, default=str))


if __name__ == '__main__':
    main()
