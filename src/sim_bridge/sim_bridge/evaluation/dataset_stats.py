"""What the generated rooms contain, and how often the generator's rules hold, as Markdown.

Usage::

    python -m sim_bridge.evaluation.dataset_stats [--seeds 0-19] [--arrangements 0-2] [--quick]

Counts per room type (layouts, L shapes, floor areas, furniture and objects per scene,
the arrangement categories that occur) and the rule checks of the tests over every scene:
supports within 1 cm, no interpenetration, desks with a chair, monitors facing a chair,
sofas facing the TV. The generator is deterministic: the same arguments print the same table.
"""
from __future__ import annotations

import argparse
import collections
import math
import sys

import numpy as np

from sim_bridge.dataset_export import parse_int_ranges
from sim_bridge.geometry import polygon_signed_area
from sim_bridge.room_generator import generate_room
from sim_bridge.scene_format import (ARRANGEMENT_CATEGORIES, ROOM_TYPES, find_overlaps,
                                     support_part)


def _angle(v, w):
    c = np.dot(v, w) / (np.linalg.norm(v) * np.linalg.norm(w))
    return math.degrees(math.acos(np.clip(c, -1.0, 1.0)))


def rule_checks(scene) -> collections.Counter:
    """(rule, passed) counts of one scene."""
    out = collections.Counter()
    out['no interpenetration', not find_overlaps(scene, tolerance=0.001)] += 1
    for item in scene.items:
        try:
            support_part(scene, item, tolerance=0.01)
            out['rests on its support (1 cm)', True] += 1
        except ValueError:
            out['rests on its support (1 cm)', False] += 1
    chairs = [f for f in scene.furniture if f.category == 'chair']
    for desk in (f for f in scene.furniture if f.category == 'desk'):
        ok = any(np.linalg.norm(np.subtract(desk.position[:2], c.position[:2])) < 1.0
                 and _angle(c.facing(), np.subtract(desk.position[:2], c.position[:2])) < 35
                 for c in chairs)
        out['desk has a chair facing it', ok] += 1
    for mon in (o for o in scene.objects if o.category == 'monitor'):
        angles = [_angle(mon.facing(), np.subtract(c.position[:2], mon.position[:2]))
                  for c in chairs if math.dist(c.position[:2], mon.position[:2]) < 1.8]
        out['monitor faces a chair (30 deg)', bool(angles) and min(angles) < 30] += 1
    sofas = [f for f in scene.furniture if f.category == 'sofa']
    for tv in (o for o in scene.objects if o.category == 'tv'):
        for sofa in sofas:
            to_tv = np.subtract(tv.position[:2], sofa.position[:2])
            out['sofa faces the TV and the TV the sofa (15 deg)',
                _angle(sofa.facing(), to_tv) < 15 and _angle(tv.facing(), -to_tv) < 15] += 1
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m sim_bridge.evaluation.dataset_stats',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', default='0-19')
    parser.add_argument('--arrangements', default='0-2')
    parser.add_argument('--quick', action='store_true', help='seeds 0-4, arrangement 0')
    args = parser.parse_args(argv)
    try:
        seeds = parse_int_ranges('0-4' if args.quick else args.seeds, 'seeds')
        arrangements = parse_int_ranges('0' if args.quick else args.arrangements, 'arrangements')
    except ValueError as exc:
        parser.error(str(exc))
    print(f'Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}), arrangements {arrangements}.\n')
    print('| room type | scenes | distinct layouts | L-shaped | floor area m2 (min-max) | '
          'furniture / scene (median, min-max) | objects / scene (median, min-max) | '
          'categories seen |')
    print('|---|---|---|---|---|---|---|---|')
    rules = collections.Counter()
    seen_all = set()
    for room_type in ROOM_TYPES:
        layouts, areas, n_l, n_f, n_o, cats = set(), [], 0, [], [], set()
        for seed in seeds:
            for arrangement in arrangements:
                scene = generate_room(room_type, seed, arrangement)
                layouts.add(repr((scene.room, scene.furniture)))
                if arrangement == arrangements[0]:
                    areas.append(polygon_signed_area(np.asarray(scene.room.outline)))
                    n_l += len(scene.room.outline) > 4
                n_f.append(len(scene.furniture))
                n_o.append(len(scene.objects))
                cats |= {o.category for o in scene.objects}
                rules.update(rule_checks(scene))
        seen_all |= cats
        print(f'| {room_type} | {len(n_o)} | {len(layouts)} | {n_l}/{len(seeds)} | '
              f'{min(areas):.1f}-{max(areas):.1f} | {np.median(n_f):.0f}, {min(n_f)}-{max(n_f)} | '
              f'{np.median(n_o):.0f}, {min(n_o)}-{max(n_o)} | '
              f'{len(cats & set(ARRANGEMENT_CATEGORIES))}/19 |')
    missing = sorted(set(ARRANGEMENT_CATEGORIES) - seen_all)
    print(f'\nArrangement categories seen over all types: '
          f'{len(set(ARRANGEMENT_CATEGORIES) & seen_all)}/19'
          + (f' (missing: {", ".join(missing)})' if missing else '') + '\n')
    print('| rule | checked | held |')
    print('|---|---|---|')
    for name in sorted({k for k, _ in rules}):
        total = rules[name, True] + rules[name, False]
        print(f'| {name} | {total} | {rules[name, True]} ({100.0 * rules[name, True] / total:.1f} %) |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
