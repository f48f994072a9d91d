"""Simulated robot experiment: an analogue of thesis Table 7.3 (Sec. 7.5.6).

For each of the 10 placing tasks of Table 7.3 (or every pair, with
``--all-pairs``) and each of ``--trials`` trials, the object and
the area are perceived afresh (new sensor noise and view azimuths), the NENO
shared-sparsity model (trained without the pair's object and area) ranks
sampled placements (``--scenario seso``: the SESO single SVM trained on the
pair's own training split), and a simulated gripper executes the top one: the object
is held by a fixed constraint that is moved kinematically from 10 cm above
the placement down to it in 0.5 s (a cosine velocity profile), held still
for 0.2 s and released; after 2 s more it must
have stayed within the labeller's bounds (P_stability) and be in a preferred
orientation (P_preference).  With the pre-check, each ranked placement is
first simulated with the object models (the thesis's "w/ obj models") and
the first one that stays is executed, trying "the placement with the next
highest score until it would pass the test" (Sec. 7.5.6) down the whole ranked
list (``--max-checks`` caps it); R0 is its rank, averaged over the trials in
which one passed.  A trial in which none passes executes the top-ranked
placement and is counted in ``no_pass_with``.

``--model PATH`` ranks with a saved model instead (the node's, e.g. the shipped
``models/placing_model.npz``), with ``--use own`` its task model of the pair, as
the node does for a pair it was trained on, or ``--use vote`` the vote of all its
tasks, as the node does for a new pair; no data set is read then.

The gripper stands in for the robot arms, which come later: it has no
fingers and no collision geometry.

    python -m placing_node.evaluation.robot --data out/placing/dataset.npz --seed 0 --quick
"""

import argparse
import json
import time

import numpy as np
import pybullet as pb
from scipy.spatial.transform import Rotation

from placing_node import catalog
from placing_node.cloud_models import first_stable
from placing_node.dataset import perceive
from placing_node.evaluation.learning import HYPER, TaskModels, choose_neno_C, fit_neno, make_learner
from placing_node.dataset import load_dataset
from placing_node.evaluation.build_dataset import require_dataset, require_model
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.preferences import preferred
from placing_node.ranking import PlacementModel, RankSettings, rank_placements
from placing_node.svm import fit_tally
from placing_node.world import PhysicsWorld


# the 10 placing tasks of the thesis's robotic experiments (Table 7.3)
TABLE_7_3_TASKS = ('plate|rack1', 'plate|rack3', 'plate|flat', 'martini_glass|rack1', 'martini_glass|rack3',
                   'martini_glass|flat', 'martini_glass|stemware_holder', 'bowl|rack1', 'bowl|rack3', 'bowl|flat')


def execute(object_model, area_model, rotation, translation, settings=LabelSettings(),
            approach=0.10, approach_time=0.5, hold_time=0.2):
    """Carry the object down to a placement with a kinematic gripper and release it.

    Returns
    -------
    stable : bool
    final_rotation : (3, 3) float
    """
    with PhysicsWorld(time_step=settings.time_step) as world:
        c = world.client
        world.add(area_model)
        quat = Rotation.from_matrix(rotation).as_quat()
        start = np.asarray(translation) + (0.0, 0.0, approach)
        body = world.add(object_model, position=start, quaternion=quat)
        grip = pb.createConstraint(body, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0), start,
                                   childFrameOrientation=quat, physicsClientId=c)
        n = int(round(approach_time / settings.time_step))
        for k in range(1, n + 1):
            # a smooth (cosine) velocity profile that ends at rest
            frac = 0.5 - 0.5 * np.cos(np.pi * k / n)
            pivot = start + (np.asarray(translation) - start) * frac
            pb.changeConstraint(grip, jointChildPivot=pivot, jointChildFrameOrientation=quat,
                                maxForce=50.0, physicsClientId=c)
            world.step()
        world.step(int(round(hold_time / settings.time_step)))  # hold still, then open
        pb.removeConstraint(grip, physicsClientId=c)
        p0 = world.pose(body)
        q0 = Rotation.from_quat(p0.quaternion)
        ok = True
        for step in range(1, int(round(settings.duration / settings.time_step)) + 1):
            world.step()
            if step % settings.check_every == 0:
                p = world.pose(body)
                angle = (Rotation.from_quat(p.quaternion) * q0.inv()).magnitude()
                ok &= (np.linalg.norm(p.position - p0.position) <= settings.max_translation
                       and np.rad2deg(angle) <= settings.max_rotation_deg)
        final = Rotation.from_quat(world.pose(body).quaternion).as_matrix()
    return bool(ok), final


def train_model(data, pair_index, scenario, max_iter, models=None):
    """The NENO shared-sparsity model of a pair (C chosen by the inner NENO cross-validation of
    :func:`learning.inner_neno_C` on its training tasks), or its SESO single SVM."""
    if scenario == 'neno':
        cols = np.arange(data['X'].shape[1])
        models = TaskModels(data, cols, max_iter) if models is None else models
        C, _ = choose_neno_C(data, pair_index, models)
        return PlacementModel.from_estimator(fit_neno('shared', data, pair_index, cols, max_iter, C=C))
    train = (data['pair'] == pair_index) & (data['split'] == 0)
    return PlacementModel.from_estimator(make_learner('seso', max_iter).fit(data['X'][train], data['y'][train]))


def saved_model(model, name, use):
    """Of a saved PlacementModel, pair ``name``'s own task model (``use='own'``) or all tasks."""
    if use == 'vote':
        return model
    own = model.task_model(name)
    if own is None:
        raise SystemExit(f'the model has no task model of {name}')
    return own


class _TrueModelCheck:
    """The checker of :func:`~placing_node.cloud_models.first_stable` with the true models."""

    def __init__(self, labeller):
        self.labeller = labeller

    def check(self, rotations, translations):
        """(stable, colliding), each (n,) bool, of :meth:`StabilityLabeller.label`."""
        stable, colliding, _ = self.labeller.label(rotations, translations)
        return stable, colliding


def run_pair(name, model, trials, rng, n_candidates=300, max_checks=None, log=print, reject_colliding=False):
    """Table 7.3 trials of one pair ``object|area`` ranked by ``model``; P_s, P_p (%) and R0.

    ``max_checks``: how many ranked placements the pre-check may simulate (None: all);
    placements that start in collision with the true models are skipped without counting,
    as :func:`~placing_node.cloud_models.first_stable` (the node's check) does.
    """
    o, a = name.split('|')
    obj, area = catalog.build_object(o), catalog.build_area(a)
    res = {'without': [], 'with': [], 'R0': []}
    with StabilityLabeller(obj, area, LabelSettings(batch=1)) as checker:
        for _ in range(trials):
            oc, ac = perceive(obj, rng), perceive(area, rng)
            ranked = rank_placements(oc, ac, model, n_candidates, rng,
                                     RankSettings(n_candidates=n_candidates, reject_colliding=reject_colliding))
            for mode in ('without', 'with'):
                pick = 0
                if mode == 'with':
                    screened = first_stable(_TrueModelCheck(checker), ranked.rotations,
                                            ranked.translations, 1,
                                            max_checks or len(ranked.scores))
                    pick = int(screened.passed[0]) if len(screened.passed) else None
                    res['R0'].append(np.nan if pick is None else pick + 1)
                    if pick is None:
                        pick = 0  # nothing passed: execute the top one anyway
                stable, final = execute(obj, area, ranked.rotations[pick], ranked.translations[pick])
                pref = bool(preferred(obj, a, final[None])[0])
                res[mode].append((stable, stable and pref))
    out = {'pair': name}
    for mode in ('without', 'with'):
        arr = np.array(res[mode], dtype=float)
        out[f'Ps_{mode}'] = 100 * arr[:, 0].mean()
        out[f'Pp_{mode}'] = 100 * arr[:, 1].mean()
    r0 = np.asarray(res['R0'])
    out['R0_with'] = float(np.nanmean(r0)) if np.isfinite(r0).any() else float('nan')
    out['no_pass_with'] = int(np.isnan(r0).sum())
    log(f"{name}: without check Ps {out['Ps_without']:.0f}% Pp {out['Pp_without']:.0f}%; "
        f"with check R0 {out['R0_with']:.1f} Ps {out['Ps_with']:.0f}% Pp {out['Pp_with']:.0f}% "
        f"(no placement passed in {out['no_pass_with']} of {trials})")
    return out


def main(argv=None):
    from perception_node.evaluation.cli import prepare_output  # at run time: see build_dataset
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--data', default='out/placing/dataset.npz')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--trials', type=int, default=10)
    parser.add_argument('--quick', action='store_true', help='4 pairs, 2 trials, 500 solver iterations')
    parser.add_argument('--max-iter', type=int, default=3000)
    parser.add_argument('--scenario', choices=('neno', 'seso'), default='neno',
                        help='NENO shared-sparsity models, or SESO single SVMs')
    parser.add_argument('--reject-colliding', action='store_true',
                        help="drop candidates that start inside the area's cloud model before ranking (the node's default)")
    parser.add_argument('--all-pairs', action='store_true', help='all 27 pairs, not the 10 tasks of Table 7.3')
    parser.add_argument('--model', help='rank with this saved model (.npz) instead of training from --data')
    parser.add_argument('--use', choices=('own', 'vote'), default='own',
                        help="with --model: the pair's own task model, or the vote of all tasks")
    parser.add_argument('--max-checks', type=int, default=None, metavar='N',
                        help='pre-check (simulate) at most N ranked placements, those starting in '
                             'collision not counted (default: all, as the thesis tries the next one '
                             'until one passes)')
    parser.add_argument('--out', default='out/placing/robot.json')
    args = parser.parse_args(argv)
    if args.max_checks is not None and args.max_checks < 1:
        parser.error(f'--max-checks: expected >= 1, got {args.max_checks}')
    if args.model:
        require_model(parser, args.model)
    else:
        require_dataset(parser, args.data)
    prepare_output(parser, '--out', args.out)
    rng = np.random.default_rng(args.seed)
    trials = 2 if args.quick else args.trials
    max_iter = 500 if args.quick else args.max_iter
    if args.model:
        saved = PlacementModel.load(args.model)
        names = list(saved.tasks)
    else:
        data = load_dataset(args.data)
        names = list(data['pair_names'])
        models = TaskModels(data, np.arange(data['X'].shape[1]), max_iter)
    if args.quick:
        pairs = ['plate|flat', 'plate|rack1', 'candy_cane|flat', 'spoon|flat']
    else:
        pairs = names if args.all_pairs else list(TABLE_7_3_TASKS)
    t0 = time.time()
    rows = []
    with fit_tally() as fits:  # one line for the fits that stop at max_iter, not a warning each
        for name in pairs:
            if args.model:
                model = saved_model(saved, name, args.use)
            else:
                model = train_model(data, names.index(name), args.scenario, max_iter, models)
            rows.append(run_pair(name, model, trials, rng, max_checks=args.max_checks,
                                 reject_colliding=args.reject_colliding))
    with open(args.out, 'w') as f:
        json.dump({'hyperparameters': HYPER, 'seed': args.seed, 'trials': trials,
                   'scenario': f'{args.model} ({args.use})' if args.model else args.scenario,
                   'reject_colliding': args.reject_colliding, 'max_checks': args.max_checks,
                   'rows': rows}, f, indent=1)
    print(f'\n| pair | Ps w/o check (%) | Pp w/o check (%) | R0 with check | Ps with check (%) | Pp with check (%) | trials none passed |')
    print('|---|---|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['pair']} | {r['Ps_without']:.0f} | {r['Pp_without']:.0f} | {r['R0_with']:.1f} | "
              f"{r['Ps_with']:.0f} | {r['Pp_with']:.0f} | {r['no_pass_with']} |")
    m = {k: np.nanmean([r[k] for r in rows]) for k in rows[0] if k != 'pair'}
    print(f"| average | {m['Ps_without']:.0f} | {m['Pp_without']:.0f} | {m['R0_with']:.1f} | "
          f"{m['Ps_with']:.0f} | {m['Pp_with']:.0f} | {sum(r['no_pass_with'] for r in rows)} |")
    print(f'({len(rows)} pairs x {trials} trials in {time.time() - t0:.0f} s)')
    if fits.fits:
        print(fits.summary())


if __name__ == '__main__':
    main()
