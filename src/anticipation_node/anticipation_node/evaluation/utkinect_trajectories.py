"""UTKinect hand-trajectory anticipation (thesis Fig. 6.3a, Fig. 6.5, Table 6.1 last column).

Protocol. The 10 subjects are split into folds of whole subjects (assignment fixed by --seed);
every model is trained on the other subjects only. For every labelled action of a test sequence
and every observed fraction p in {0, 10, 50, 80} %, the history ends at
``t_obs = start + p (end - start)`` and the right hand is anticipated over
``clip(end - t_obs, 1 s, 3 s)``, i.e. the rest of the action, at least 1 s and at most 3 s.
The error is the modified Hausdorff distance (window 5 samples = 0.33 s) between the top-1
anticipated and the true hand trajectory, in cm.

Run ``python -m anticipation_node.evaluation.utkinect_trajectories --help``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_shared_data

from ..data_paths import UTKINECT_LABELS, default_data_dir
from ..hand_anticipation import HandTrajectoryAnticipator, NearestNeighbourFuture
from ..motion_library import RATE_HZ, to_uniform
from ..trajectory import constant_velocity, modified_hausdorff
from ..utkinect import ACTIONS, load_utkinect

FRACTIONS = (0.0, 0.1, 0.5, 0.8)
#: Hyperparameters of every sampled-CRF model in the table (the rest are the defaults of
#: ``HandTrajectoryAnticipator``); the benchmark and the shipped model use the same.
EVALUATED = dict(n_candidates=16, pose_iter=10, n_calibration=40)


def uniform_sequences(data_dir):
    """All UTKinect sequences on the 15 Hz grid, with per-frame action labels."""
    out = []
    for s in load_utkinect(data_dir):
        spans = [(ACTIONS.index(a.action), a.start_frame / 30.0, a.end_frame / 30.0)
                 for a in s.actions]
        u = to_uniform(s.times_s, s.joints, group=s.subject, label_spans=spans)
        out.append((u, spans))
    return out


def observation_points(seq, spans, n_hist, max_future):
    """(index of last observed sample, future length in samples, fraction, action) tuples."""
    pts = []
    for lab, t0, t1 in spans:
        for p in FRACTIONS:
            t_obs = t0 + p * (t1 - t0)
            i = int(np.searchsorted(seq.times, t_obs, side="right") - 1)
            nf = int(round(np.clip(t1 - t_obs, 1.0, 3.0) * RATE_HZ))
            if i < n_hist or i + nf >= len(seq.times) or nf > max_future:
                continue
            pts.append((i, nf, p, lab))
    return pts


def make_folds(subjects, n_folds, seed):
    """Subjects split into ``n_folds`` groups by a seeded permutation."""
    perm = np.random.default_rng(seed).permutation(sorted(subjects))
    return [sorted(int(s) for s in perm[k::n_folds]) for k in range(n_folds)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--folds", type=int, default=5, help="subject folds (10 subjects)")
    ap.add_argument("--dims", type=int, nargs="+", default=[1, 2, 3, 4, 5],
                    help="GPLVM latent dimensions")
    ap.add_argument("--quick", action="store_true", help="2 folds run, fewer points")
    ap.add_argument("--point-fraction", type=float, default=1.0,
                    help="evaluate a seeded random subset of the observation points (0, 1]")
    ap.add_argument("--out", type=Path, default=None, help="JSON file for the per-point errors")
    ap.add_argument("--free-poses", action="store_true",
                    help="ablation: Eq. 6.9 poses free in 42-D (keep_bones=False)")
    args = ap.parse_args(argv)
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS)
    prepare_output(ap, "--out", args.out)

    data = uniform_sequences(args.data_dir)
    folds = make_folds({u.group for u, _ in data}, args.folds, args.seed)
    if args.quick:
        folds = folds[:2]
    common = dict(EVALUATED, random_state=args.seed, keep_bones=not args.free_poses)
    if args.quick:
        common["n_calibration"] = 25
    models = {"ATCRF-like (no human model)": dict(human_model="none"),
              "HighDim-LCRF": dict(human_model="highdim"),
              "PPCA-LCRF (2-D)": dict(human_model="ppca", n_components=2)}
    for q in args.dims:
        models[f"GP-LCRF ({q}-D)"] = dict(human_model="gplvm", n_components=q)
    rows = []   # (model, fold, fraction, action, mhd_cm)
    t_start = time.time()
    for k, test_subjects in enumerate(folds):
        train = [u for u, _ in data if u.group not in test_subjects]
        test = [(u, sp) for u, sp in data if u.group in test_subjects]
        pts = [(u, pt) for u, sp in test for pt in observation_points(u, sp, 8, 45)]
        frac = 0.25 if args.quick else args.point_fraction
        if frac < 1.0:
            keep = np.random.default_rng(args.seed + k).permutation(len(pts))[
                : max(1, int(round(frac * len(pts))))]
            pts = [pts[j] for j in np.sort(keep)]
        nn = NearestNeighbourFuture().fit(train)
        for u, (i, nf, p, lab) in pts:
            true = u.hands[i + 1: i + 1 + nf]
            hist = slice(0, i + 1)
            cv = constant_velocity(u.times[hist], u.hands[hist], u.times[i + 1: i + 1 + nf])
            rows.append(("constant velocity", k, p, lab, 100 * modified_hausdorff(cv, true)))
            nnp = nn.predict(u.poses[hist], u.roots[hist], nf / RATE_HZ)
            rows.append(("nearest neighbour (42-D)", k, p, lab,
                         100 * modified_hausdorff(nnp, true)))
        for name, kw in models.items():
            t0 = time.time()
            model = HandTrajectoryAnticipator(**kw, **common).fit(train)
            for j, (u, (i, nf, p, lab)) in enumerate(pts):
                fut = model.anticipate(u.poses[: i + 1], u.roots[: i + 1], nf / RATE_HZ,
                                       top_k=1, random_state=args.seed * 100003 + j)
                rows.append((name, k, p, lab,
                             100 * modified_hausdorff(fut[0].hand, u.hands[i + 1: i + 1 + nf])))
            print(f"fold {k} {name}: w={model.model_weight_:g} {time.time() - t0:.0f}s "
                  f"({len(pts)} points)", flush=True)
    names = ["constant velocity", "nearest neighbour (42-D)"] + list(models)
    print(f"\nfolds {folds}, seed {args.seed}, {time.time() - t_start:.0f}s")
    print("| model | " + " | ".join(f"{int(100 * p)}% obs." for p in FRACTIONS) + " | all |")
    print("|---" * (len(FRACTIONS) + 2) + "|")
    for n in names:
        cells = []
        for p in FRACTIONS:
            v = [r[4] for r in rows if r[0] == n and r[2] == p]
            cells.append(f"{np.mean(v):.1f}" if v else "-")
        per_fold = [np.mean([r[4] for r in rows if r[0] == n and r[1] == k])
                    for k in range(len(folds))]
        allv = [r[4] for r in rows if r[0] == n]
        cells.append(f"{np.mean(allv):.1f} ± {np.std(per_fold) / np.sqrt(len(per_fold)):.1f}")
        print(f"| {n} | " + " | ".join(cells) + " |")
    if args.out:
        args.out.write_text(json.dumps({"folds": folds, "seed": args.seed, "rows": rows}))
    return rows


if __name__ == "__main__":
    main()
