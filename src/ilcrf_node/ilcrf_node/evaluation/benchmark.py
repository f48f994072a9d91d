"""Speed benchmark of Alg. 2 (issue targets: 20 objects in an empty room <= 2 s, one object <= 0.3 s).

Times the whole request as the node runs it (room preparation, i.e. B_h and the
candidate placements, plus the Gibbs sampler) on generated empty rooms, and
prints each time with its ratio to the target.  Wall time on a shared machine
varies with the load, so the process CPU time is printed too.  Usage::

    PYTHONPATH=src/ilcrf_node:src/sim_bridge python -m ilcrf_node.evaluation.benchmark --seed 0
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import require_input

from ..ilcrf import ILCRF
from ..scene_adapter import generate_labelled_rooms
from ..skeleton import default_data_dir

TARGETS = {20: 2.0, 1: 0.3}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='one room, one repeat')
    parser.add_argument('--model', type=Path,
                        default=Path(__file__).resolve().parents[1] / 'data' / 'default_model.npz')
    parser.add_argument('--sweeps', type=int, default=40, help='Gibbs sweeps (burn-in a quarter)')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--data-dir', type=Path, default=default_data_dir(),
                        help='shared data folder (unused: the rooms are generated)')
    args = parser.parse_args(argv)
    require_input(parser, '--model', args.model,
                  'make it with: python -m ilcrf_node.evaluation.train_default_model')
    model = ILCRF.load(args.model)
    model.n_test_iter, model.burn_in = args.sweeps, max(1, args.sweeps // 4)
    counts = (('office', 1),) if args.quick else (('office', 1), ('kitchen', 1),
                                                  ('living_room', 1))
    rooms = generate_labelled_rooms(counts, n_arrangements=1, first_seed=100)
    rng = np.random.default_rng(args.seed)
    rows = []
    for labelled in rooms:
        arr = labelled.arrangements[0]
        for n in (1, 20):
            classes = list(rng.choice(arr.classes, size=n, replace=n > len(arr)))
            wall, cpu = [], []
            for rep in range(1 if args.quick else args.repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                model.arrange(labelled.room, classes, random_state=[args.seed, rep])
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            rows.append({'room': labelled.room.name, 'objects': n, 'sweeps': args.sweeps,
                         'wall_s': float(np.median(wall)), 'cpu_s': float(np.median(cpu)),
                         'target_s': TARGETS[n],
                         'cpu_ratio_to_target': float(np.median(cpu) / TARGETS[n])})
            print(f"{labelled.room.name:18s} {n:2d} objects: wall {rows[-1]['wall_s']:.2f} s, "
                  f"cpu {rows[-1]['cpu_s']:.2f} s, target {TARGETS[n]:.1f} s, "
                  f"cpu/target {rows[-1]['cpu_ratio_to_target']:.2f}", flush=True)
    print(json.dumps(rows))


if __name__ == '__main__':
    main()
