"""Figures of docs/results/anticipation.md (thesis Fig. 6.2-6.5 counterparts).

* ``anticipation_latent_spaces.png``: GPLVM vs PPCA 2-D latent spaces of the UTKinect skeletons
  (training subjects of the first fold), intensity ``-D/2 ln sigma^2(x) - 1/2 ||x||^2``,
  points coloured by action (Fig. 6.2 beside Fig. 6.4);
* ``anticipation_trajectory_error.png``: hand-trajectory MHD vs observed fraction, per model
  and per latent dimension (Fig. 6.3 a, Fig. 6.5), from the JSON of ``utkinect_trajectories``;
* ``anticipation_pre3_horizon.png``: Pre@3 of sub-activities and affordances vs horizon
  (Fig. 6.3 b, c), from the JSON of ``cad120_labels``.

Run ``python -m anticipation_node.evaluation.figures --help``.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from perception_node.evaluation.cli import prepare_output, require_input, require_shared_data

from ..data_paths import UTKINECT_LABELS, default_data_dir


def latent_figure(data_dir, out, seed=0, quick=False):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..gplvm import GPLVM
    from ..ppca import PPCA
    from ..utkinect import ACTIONS
    from .utkinect_trajectories import make_folds, uniform_sequences
    data = uniform_sequences(data_dir)
    folds = make_folds({u.group for u, _ in data}, 5, seed)
    train = [u for u, _ in data if u.group not in folds[0]]
    P = np.concatenate([u.poses for u in train])
    L = np.concatenate([u.labels for u in train])
    keep = L >= 0
    P, L = P[keep], L[keep]
    take = np.linspace(0, len(P) - 1, 1500 if quick else 3000).astype(int)
    P, L = P[take], L[take]
    models = {"GPLVM (GP-LCRF)": GPLVM(n_components=2, n_active=150 if quick else 300,
                                       max_iter=100 if quick else 300, random_state=seed).fit(P),
              "PPCA": PPCA(n_components=2).fit(P)}
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    cmap = plt.get_cmap("tab10")
    for ax, (name, m) in zip(axes, models.items()):
        X = m.transform(P)
        lo, hi = X.min(0) - 0.3 * X.std(0), X.max(0) + 0.3 * X.std(0)
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 120), np.linspace(lo[1], hi[1], 120))
        G = np.column_stack([gx.ravel(), gy.ravel()])
        dens = m.latent_log_density(G).reshape(gx.shape)
        ax.imshow(dens, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="gray",
                  aspect="auto")
        for k, a in enumerate(ACTIONS):
            s = L == k
            ax.scatter(X[s, 0], X[s, 1], s=4, color=cmap(k), label=a)
        ax.set_title(f"{name}: 2-D latent space of UTKinect skeletons")
        ax.set_xlabel("x1")
        ax.set_ylabel("x2")
    axes[1].legend(markerscale=3, fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def trajectory_figure(json_path, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = json.loads(Path(json_path).read_text())["rows"]
    names = list(dict.fromkeys(r[0] for r in rows))
    fr = sorted({r[2] for r in rows})
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for n in names:
        y = [np.mean([r[4] for r in rows if r[0] == n and r[2] == p]) for p in fr]
        ax = axes[1] if n.startswith("GP-LCRF") else axes[0]
        ax.plot([100 * p for p in fr], y, marker="o", label=n)
        if n.startswith("GP-LCRF (2"):
            axes[0].plot([100 * p for p in fr], y, marker="o", label=n)
    for ax, title in zip(axes, ("models (Fig. 6.3 a)", "GP-LCRF latent dimension (Fig. 6.5)")):
        ax.set_xlabel("observed part of the action (%)")
        ax.set_ylabel("hand trajectory MHD (cm)")
        ax.set_title(title)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def horizon_figure(json_path, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = json.loads(Path(json_path).read_text())
    res, folds = d["results"], d["folds"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, key, title in ((axes[0], "sub", "sub-activity (Fig. 6.3 b)"),
                           (axes[1], "aff", "object affordance (Fig. 6.3 c)")):
        for name, per in res.items():
            hs = sorted(int(h) for h in per[folds[0]])
            y = [np.mean([per[s][str(h)][key]["pre3"] for s in folds]) for h in hs]
            ax.plot(hs, y, marker="o", label=name)
        ax.set_xlabel("future prediction time (s)")
        ax.set_ylabel("Pre@3 (%)")
        ax.set_title(title)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--figures-dir", type=Path, default=Path("docs/figures"))
    ap.add_argument("--utkinect-json", type=Path, default=None)
    ap.add_argument("--cad-json", type=Path, default=None)
    ap.add_argument("--quick", action="store_true", help="smaller latent-space fit")
    args = ap.parse_args(argv)
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS)
    for option, path, program in (("--utkinect-json", args.utkinect_json, "utkinect_trajectories"),
                                  ("--cad-json", args.cad_json, "cad120_labels")):
        require_input(ap, option, path, "make it with: python -m "
                      f"anticipation_node.evaluation.{program} --out {path}")
    prepare_output(ap, "--figures-dir", args.figures_dir, folder=True)
    latent_figure(args.data_dir, args.figures_dir / "anticipation_latent_spaces.png", args.seed,
                  args.quick)
    if args.utkinect_json:
        trajectory_figure(args.utkinect_json,
                          args.figures_dir / "anticipation_trajectory_error.png")
    if args.cad_json:
        horizon_figure(args.cad_json, args.figures_dir / "anticipation_pre3_horizon.png")
    print(f"figures written to {args.figures_dir}")


if __name__ == "__main__":
    main()
