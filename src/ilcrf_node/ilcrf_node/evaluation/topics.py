"""Affordance topics shared across object types (Sec. 4.2.2, footnote 3; the thesis found 11 for 19).

Learns the ILCRF with omega_y sampled from DP(alpha_psi, B_psi) on every
generated room and reports how many topics the object types share.  Usage::

    PYTHONPATH=src/ilcrf_node:src/sim_bridge python -m ilcrf_node.evaluation.topics --seed 0
"""

import argparse
import json
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output

from ..ilcrf import ILCRF
from ..scene_adapter import generate_labelled_rooms
from ..skeleton import default_data_dir


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true')
    parser.add_argument('--alpha-psi', type=float, default=1.0)
    parser.add_argument('--train-iter', type=int, default=20)
    parser.add_argument('--arrangements', type=int, default=4)
    parser.add_argument('--out', type=Path, default=None)
    parser.add_argument('--data-dir', type=Path, default=default_data_dir(),
                        help='shared data folder (unused: the rooms are generated)')
    args = parser.parse_args(argv)
    prepare_output(parser, '--out', args.out)
    if args.quick:
        rooms = generate_labelled_rooms((('office', 2), ('kitchen', 2), ('living_room', 2)),
                                        n_arrangements=2)
    else:
        rooms = generate_labelled_rooms(n_arrangements=args.arrangements)
    model = ILCRF(affordance_topics=True, alpha_psi=args.alpha_psi,
                  n_train_iter=5 if args.quick else args.train_iter, random_state=args.seed)
    model.fit(rooms)
    topics = {}
    for c, t in zip(model.classes_, model.class_topic_):
        topics.setdefault(int(t), []).append(c)
    report = {'classes': len(model.classes_), 'topics': len(topics),
              'topic_members': list(topics.values()),
              'topic_theta': {str(t): model.topic_theta_[t].round(3).tolist() for t in topics},
              'n_topics_trace': model.trace_['n_topics'],
              'alpha_psi': args.alpha_psi, 'seed': args.seed}
    print(f"{report['classes']} object types share {report['topics']} affordance topics:")
    for members in topics.values():
        print('  ' + ', '.join(members))
    print('topics per sweep:', report['n_topics_trace'])
    if args.out is not None:
        args.out.write_text(json.dumps(report, indent=1))
        np.savez(args.out.with_suffix('.npz'), topic_theta=model.topic_theta_,
                 class_topic=model.class_topic_, classes=np.array(model.classes_))


if __name__ == '__main__':
    main()
