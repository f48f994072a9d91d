"""Train the default ILCRF model shipped with the package (``ilcrf_node/data/default_model.npz``).

It is trained on every generated room of the evaluation set (7 offices, 7
kitchens, 6 living rooms, 4 arrangements each, sim_bridge layout seeds 0-6),
so it is for the node, not for measuring: the cross-validated numbers come from
:mod:`ilcrf_node.evaluation.arrangement`.  Usage::

    PYTHONPATH=src/ilcrf_node:src/sim_bridge \\
        python -m ilcrf_node.evaluation.train_default_model --seed 0
"""

import argparse
import json
import sys
from pathlib import Path

from perception_node.evaluation.cli import prepare_output, require_input

from ..ilcrf import ILCRF
from ..scene_adapter import generate_labelled_rooms, load_scene_files
from ..skeleton import default_data_dir

#: How to get a ``--scene-dir`` (the programs that take one refuse a missing one with it).
SCENE_DIR_HOW = 'a folder of sim_bridge scene JSON files; without --scene-dir the rooms are generated'


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='6 rooms, 2 arrangements, 5 sweeps')
    parser.add_argument('--scene-dir', type=Path, default=None,
                        help='train on these scene JSON files instead of generated rooms')
    parser.add_argument('--data-dir', type=Path, default=default_data_dir(),
                        help='shared data folder (unused: the rooms are generated)')
    parser.add_argument('--train-iter', type=int, default=20)
    parser.add_argument('--out', type=Path,
                        default=Path(__file__).resolve().parents[1] / 'data' / 'default_model.npz')
    args = parser.parse_args(argv)
    require_input(parser, '--scene-dir', args.scene_dir, SCENE_DIR_HOW)
    prepare_output(parser, '--out', args.out)
    if args.scene_dir is not None:
        rooms = load_scene_files(sorted(args.scene_dir.glob('*.json')))
    elif args.quick:
        rooms = generate_labelled_rooms((('office', 2), ('kitchen', 2), ('living_room', 2)),
                                        n_arrangements=2)
    else:
        rooms = generate_labelled_rooms(n_arrangements=4)
    model = ILCRF(n_train_iter=5 if args.quick else args.train_iter, random_state=args.seed)
    model.fit(rooms)
    model.save(args.out)
    print(json.dumps({'out': str(args.out), 'rooms': len(rooms), 'classes': list(model.classes_),
                      'humans_per_scene': float(model.humans_per_scene_.mean())}),
          file=sys.stdout)


if __name__ == '__main__':
    main()
