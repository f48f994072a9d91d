"""CAD-120 anticipation of sub-activity and affordance labels (Table 6.1, Fig. 6.3 b, c).

Protocol. 4-fold leave-one-subject-out cross-validation over the 112 videos with 2-D boxes
(subjects 1, 3, 4, 5). In every test video, after each segment t (all of segments 1..t
observed, none of what follows), the model anticipates one distribution over futures reaching
10 s ahead; for a horizon of d seconds, every frame in (end of t, end of t + d] that exists
in the video is scored against its true label: micro P/R@1 (top-1 accuracy), macro F1@1 and
Pre@3 (true label among the three most probable). Frames are pooled within a fold; the table
gives the mean over folds ± its standard error. The same video order and sampling seeds are used
for every model. Nothing is tuned on the test subject: the latent-term weight is chosen on the
training videos; design options are chosen per held-out subject by ``--inner`` validation (leave
one subject out over the *other* subjects; score: ``inner_scores``) and passed per fold with
``--fold-param``.

Run ``python -m anticipation_node.evaluation.cad120_labels --help``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_shared_data

from ..activity_anticipation import ActivityAnticipator, frame_label_distribution
from ..cad120 import FRAME_RATE_HZ, load_cad120_boxes
from ..data_paths import CAD120_BOXES, default_data_dir
from ..metrics import labeling_metrics

MODELS = {"Chance": dict(variant="chance"),
          "ATCRF-KGS-like": dict(variant="atcrf-kgs"),
          "ATCRF-like": dict(variant="atcrf"),
          "HighDim-LCRF": dict(variant="highdim"),
          "PPCA-LCRF": dict(variant="ppca"),
          "GP-LCRF": dict(variant="gplvm")}
HORIZONS = tuple(range(1, 11))


def frame_labels(video, frames):
    """True (sub-activity, affordance) of absolute frame numbers ``frames`` (-1 if unlabelled)."""
    a = np.full(len(frames), -1)
    o = np.full(len(frames), -1)
    for s in video.segments:
        sel = (frames >= s.start) & (frames <= s.end)
        a[sel], o[sel] = s.sub_activity, s.affordance
    return a, o


def evaluate_fold(model, test_videos, seed, max_horizon=10.0, stride=1):
    """Per-horizon arrays of true labels and anticipated distributions for one fold."""
    out = {d: ([], [], [], []) for d in HORIZONS if d <= max_horizon}
    n = 0
    for v in test_videos:
        last_frame = v.segments[-1].end
        for t in range(1, len(v.segments), stride):
            fut = model.anticipate(v.segments[:t], horizon_s=max_horizon,
                                   random_state=seed * 1000003 + n, object_type=v.object_type)
            n += 1
            end = v.segments[t - 1].end
            frames = np.arange(end + 1, min(end + int(max_horizon * FRAME_RATE_HZ),
                                            last_frame) + 1)
            if len(frames) == 0:
                continue
            ta, to = frame_labels(v, frames)
            pa, po = frame_label_distribution(fut, (frames - end) / FRAME_RATE_HZ)
            for d in out:
                sel = ((frames - end) <= d * FRAME_RATE_HZ) & (ta >= 0)
                out[d][0].append(ta[sel]); out[d][1].append(pa[sel])
                out[d][2].append(to[sel]); out[d][3].append(po[sel])
    res = {}
    for d, (ta, pa, to, po) in out.items():
        res[d] = {"sub": labeling_metrics(np.concatenate(ta), np.vstack(pa), random_state=seed),
                  "aff": labeling_metrics(np.concatenate(to), np.vstack(po), random_state=seed)}
    return res, n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=list(MODELS))
    ap.add_argument("--n-components", type=int, default=2)
    ap.add_argument("--quick", action="store_true",
                    help="two folds, every second observation point, 5 s horizon")
    ap.add_argument("--subjects", nargs="+", default=None,
                    help="test only these held-out subjects (default: every subject)")
    ap.add_argument("--no-object-type", action="store_true",
                    help="ablation: no object-class feature")
    ap.add_argument("--history-order", type=int, default=2, choices=(1, 2),
                    help="order of the anticipatory transition (activity grammar)")
    ap.add_argument("--no-match-context", action="store_true",
                    help="ablation: sample future segments by state only")
    ap.add_argument("--inner", action="store_true",
                    help="inner validation: for each held-out subject, leave-one-subject-out "
                         "over the *other* subjects only (the held-out subject is never used); "
                         "for choosing the design on training data")
    ap.add_argument("--param", nargs="*", default=[], metavar="NAME=VALUE",
                    help="extra ActivityAnticipator keyword arguments, e.g. n_samples=4")
    ap.add_argument("--fold-param", nargs="*", default=[], metavar="SUBJECT:NAME=VALUE",
                    help="ActivityAnticipator keyword argument for one held-out subject only "
                         "(its outer fold, and its inner splits with --inner), e.g. the option "
                         "that subject's own --inner validation chose: "
                         "Subject1:calibration='\"cross-fit\"'")
    ap.add_argument("--out", type=Path, default=None, help="JSON file of all metrics")
    args = ap.parse_args(argv)
    require_shared_data(ap, args.data_dir, CAD120_BOXES)
    prepare_output(ap, "--out", args.out)
    extra = {}
    for item in args.param:
        name, _, value = item.partition("=")
        if not value:
            ap.error(f"--param: expected NAME=VALUE, got {item!r}")
        extra[name] = json.loads(value)
    fold_extra = {}
    for item in args.fold_param:
        subj, _, rest = item.partition(":")
        name, _, value = rest.partition("=")
        if not subj or not value:
            ap.error(f"--fold-param: expected SUBJECT:NAME=VALUE, got {item!r}")
        fold_extra.setdefault(subj, {})[name] = json.loads(value)
    videos = load_cad120_boxes(args.data_dir)
    subjects = sorted({v.subject for v in videos})
    folds = subjects[:2] if args.quick else subjects
    if args.subjects:
        unknown = set(args.subjects) - set(subjects)
        if unknown:
            ap.error(f"--subjects: unknown {sorted(unknown)}; the data has {subjects}")
        folds = [s for s in subjects if s in args.subjects]
    if set(fold_extra) - set(subjects):
        ap.error(f"--fold-param: unknown {sorted(set(fold_extra) - set(subjects))}; the data "
                 f"has {subjects}")
    max_h = 5.0 if args.quick else 10.0
    splits = []
    for subj in folds:
        if args.inner:
            pool = [v for v in videos if v.subject != subj]
            for inner in sorted({v.subject for v in pool}):
                splits.append((f"{subj}/{inner}", [v for v in pool if v.subject != inner],
                               [v for v in pool if v.subject == inner]))
        else:
            splits.append((subj, [v for v in videos if v.subject != subj],
                           [v for v in videos if v.subject == subj]))
    folds = [key for key, _, _ in splits]
    results = {m: {} for m in args.models}
    weights = {}
    t0 = time.time()
    for subj, train, test in splits:
        for name in args.models:
            t1 = time.time()
            kw = dict(MODELS[name], use_object_type=not args.no_object_type,
                      history_order=args.history_order, match_context=not args.no_match_context,
                      **extra)
            kw.update(fold_extra.get(subj.split("/")[0], {}))
            if kw["variant"] in ("ppca", "gplvm"):
                kw["n_components"] = args.n_components
            model = ActivityAnticipator(**kw, random_state=args.seed).fit(train)
            res, n = evaluate_fold(model, test, args.seed, max_h, stride=2 if args.quick else 1)
            results[name][subj] = res
            w = getattr(model, "latent_weight_", None)
            weights.setdefault(name, {})[subj] = w
            print(f"{subj} {name}: {n} anticipations, w={w}, {time.time() - t1:.0f}s",
                  flush=True)
    print(f"\nfolds {folds}, seed {args.seed}, {time.time() - t0:.0f}s")
    keys = [("sub", "micro_pr1"), ("sub", "macro_f1"), ("sub", "pre3"),
            ("aff", "micro_pr1"), ("aff", "macro_f1"), ("aff", "pre3")]

    def cell(name, d, key):
        v = [results[name][s][d][key[0]][key[1]] for s in folds]
        return f"{np.mean(v):.1f} ± {np.std(v, ddof=1) / np.sqrt(len(v)) if len(v) > 1 else 0:.1f}"

    d3 = 3
    print(f"\nAnticipation {d3} s ahead (mean over folds ± s.e.)")
    print("| model | sub P/R@1 | sub F1@1 | sub Pre@3 | aff P/R@1 | aff F1@1 | aff Pre@3 |")
    print("|---|---|---|---|---|---|---|")
    for name in args.models:
        print(f"| {name} | " + " | ".join(cell(name, d3, k) for k in keys) + " |")
    hs = [d for d in HORIZONS if d <= max_h]
    for key, title in ((("sub", "pre3"), "sub-activity Pre@3"), (("aff", "pre3"), "affordance Pre@3"),
                       (("sub", "micro_pr1"), "sub-activity P/R@1"),
                       (("aff", "micro_pr1"), "affordance P/R@1")):
        print(f"\n{title} by horizon (s)")
        print("| model | " + " | ".join(f"{d}" for d in hs) + " |")
        print("|---" * (len(hs) + 1) + "|")
        for name in args.models:
            print(f"| {name} | " + " | ".join(
                f"{np.mean([results[name][s][d][key[0]][key[1]] for s in folds]):.1f}"
                for d in hs) + " |")
    if args.inner:
        print("\nInner-validation score per held-out subject (mean of the six 3 s metrics over "
              "its inner splits; the held-out subject itself is never used)")
        for name in args.models:
            print(f"{name}: " + ", ".join(
                f"{outer} {score:.2f}" for outer, score in
                inner_scores(results[name], d3, keys).items()))
    if args.out:
        args.out.write_text(json.dumps({"folds": folds, "seed": args.seed, "params": extra,
                                        "fold_params": fold_extra, "results": results,
                                        "latent_weights": weights}, default=float))
    return results


def inner_scores(model_results, horizon, keys):
    """Selection score per outer (held-out) subject from inner-validation results.

    Parameters
    ----------
    model_results : dict
        ``"outer/inner"`` split name -> per-horizon metrics (``evaluate_fold``).
    horizon : int, seconds
    keys : sequence of (label kind, metric name)

    Returns
    -------
    dict, outer subject -> mean over its inner splits of the mean of the ``keys`` metrics (%).
    """
    by_outer = {}
    for split, res in model_results.items():
        outer = split.split("/")[0]
        by_outer.setdefault(outer, []).append(
            np.mean([res[horizon][kind][metric] for kind, metric in keys]))
    return {outer: float(np.mean(v)) for outer, v in by_outer.items()}


if __name__ == "__main__":
    main()
