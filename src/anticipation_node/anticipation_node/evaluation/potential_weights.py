"""Training-subject validation of the human-term weights (one weight, or one per potential).

For every fold of ``utkinect_trajectories`` (same subject folds, same ``EVALUATED`` models),
only the fold's *training* subjects are used: a model is learned with the human-term weight
fixed at 0, then ``--points`` observation points are drawn from the training sequences by
``HandTrajectoryAnticipator.calibration_points``, as the model's calibration draws them
(candidates exclude the point's own subject). The first 40 points choose the weights, as the model's calibration does; the others
score them by the top-1 modified Hausdorff distance (cm):

* ``single``: one weight ``w`` on pose + transition terms (what the models do);
* ``separate``: a weight for the configuration potential ``L(x, h)`` (Eq. 6.4) and one for the
  Gaussian transition (Eq. 6.6), each over the same grid;
* ``prior`` (weights 0) and ``oracle`` (the best of the sampled futures), for scale, and the
  best weights chosen on the scored points themselves (an upper bound of the weighting).

No test subject is read.  ``python -m anticipation_node.evaluation.potential_weights --help``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_shared_data

from ..data_paths import UTKINECT_LABELS, default_data_dir
from ..hand_anticipation import _WEIGHT_GRID, HandTrajectoryAnticipator
from .utkinect_trajectories import EVALUATED, make_folds, uniform_sequences

N_CHOOSE = 40


def top1_cm(points, w_pose, w_trans):
    """Mean top-1 MHD (cm) of ``points`` ranked by prior + w_pose pose + w_trans transition."""
    return 100 * float(np.mean([e[np.argmax(p + w_pose * a + w_trans * b)]
                                for p, a, b, e in points]))


def validate(points):
    """Scores of the weightings on ``points[N_CHOOSE:]``, weights chosen on the first N_CHOOSE."""
    choose, score = points[:N_CHOOSE], points[N_CHOOSE:]
    grid2 = [(a, b) for a in _WEIGHT_GRID for b in _WEIGHT_GRID]
    w1 = min(_WEIGHT_GRID, key=lambda w: top1_cm(choose, w, w))
    w2 = min(grid2, key=lambda ab: top1_cm(choose, *ab))
    return {"prior": top1_cm(score, 0, 0),
            "oracle": 100 * float(np.mean([e.min() for *_, e in score])),
            "single": top1_cm(score, w1, w1), "single_w": w1,
            "separate": top1_cm(score, *w2), "separate_w": list(w2),
            "single_best_on_scored": min(top1_cm(score, w, w) for w in _WEIGHT_GRID),
            "separate_best_on_scored": min(top1_cm(score, *ab) for ab in grid2)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0, help="folds and model seed, as utkinect_trajectories")
    ap.add_argument("--points", type=int, default=200, help="training points per fold (> 40)")
    ap.add_argument("--quick", action="store_true", help="2 folds, 80 points")
    ap.add_argument("--out", type=Path, default=None, help="JSON file of the per-fold results")
    args = ap.parse_args(argv)
    n = 80 if args.quick else args.points
    if n <= N_CHOOSE:
        ap.error(f"--points: expected more than {N_CHOOSE}, got {n}")
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS)
    prepare_output(ap, "--out", args.out)
    data = uniform_sequences(args.data_dir)
    folds = make_folds({u.group for u, _ in data}, 5, args.seed)[: 2 if args.quick else 5]
    models = {"HighDim-LCRF": dict(human_model="highdim"),
              "PPCA-LCRF (2-D)": dict(human_model="ppca", n_components=2),
              "GP-LCRF (2-D)": dict(human_model="gplvm", n_components=2)}
    result = {}
    for name, kw in models.items():
        rows = []
        for k, test_subjects in enumerate(folds):
            t0 = time.time()
            train = [u for u, _ in data if u.group not in test_subjects]
            model = HandTrajectoryAnticipator(**kw, **EVALUATED, random_state=args.seed,
                                              model_weight=0.0).fit(train)
            pts = model.calibration_points(train, n, np.random.default_rng(args.seed * 1000 + k))
            rows.append(validate(pts))
            print(f"{name} fold {k}: {json.dumps(rows[-1])} ({time.time() - t0:.0f} s)", flush=True)
        mean = {key: float(np.mean([r[key] for r in rows])) for key in rows[0]
                if not key.endswith("_w")}
        result[name] = {"folds": rows, "mean": mean}
        print(f"{name} mean (cm): " + ", ".join(f"{k} {v:.2f}" for k, v in mean.items()), flush=True)
    if args.out:
        args.out.write_text(json.dumps({"seed": args.seed, "points": n, "models": result}, indent=1))
    return result


if __name__ == "__main__":
    main()
