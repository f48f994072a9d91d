"""Figures of the learned human context (Fig. 3.2/5.2, Fig. 5.3, Fig. 1.2/5.8, Fig. 5.6, Fig. 5.7).

* ``affordance_top_side.png``: top- and side-view heatmaps of learned affordances
  in a 5 m x 5 m x 3 m box around a human at the centre facing right (Fig. 5.2);
* ``arrangement_object_relations.png``: object-object relations derived from the
  affordances, P(x_i | x_j) ~ sum_h psi_i(x_i, h) psi_j(x_j, h) B_h(h) (Fig. 5.3);
* ``arrangement_room_humans.png``: sampled humans (red) and placement
  probabilities (blue) in a generated test room (Fig. 1.2 / 5.8);
* ``arrangement_flcrf_K.png`` / ``arrangement_alpha_h.png`` from sweep results
  of :mod:`ilcrf_node.evaluation.arrangement` (Fig. 5.6 / 5.7), if given.

Usage::

    PYTHONPATH=src/ilcrf_node:src/sim_bridge python -m ilcrf_node.evaluation.figures \\
        --out-dir docs/figures [--k-sweep out/k.json] [--alpha-sweep out/alpha.json]
"""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from perception_node.evaluation.cli import prepare_output, require_input  # noqa: E402

from ..affordance import location_features, log_location_from, relative_features  # noqa: E402
from ..ilcrf import ILCRF  # noqa: E402
from ..poses import KIND_SITTING, KIND_STANDING, PoseLibrary, place_poses  # noqa: E402
from ..scene_adapter import generate_labelled_rooms  # noqa: E402
from ..skeleton import BONES, default_data_dir  # noqa: E402

EXTENT = 2.5  # half-width of the 5 m x 5 m box
HEIGHT = 3.0


def _grid(n=101):
    xs = np.linspace(-EXTENT, EXTENT, n)
    zs = np.linspace(0.0, HEIGHT, n // 2 + 1)
    return xs, zs


def affordance_views(theta, torso):
    """Top (y, x) and side (z, x) views of one affordance, human torso at ``torso``, facing +x."""
    xs, zs = _grid()
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing='ij')
    pts = np.stack([X, Y, Z], -1)
    d, r, _, v = relative_features(pts, 0.0, torso, 0.0)
    p = np.exp(log_location_from(theta, location_features(d, r, v)))
    return p.sum(axis=2).T, p.sum(axis=1).T


def _draw_skeleton(ax, joints, view, colour='k'):
    a, b = (0, 1) if view == 'top' else (0, 2)
    for i, j in BONES:
        ax.plot([joints[i, a], joints[j, a]], [joints[i, b], joints[j, b]], colour, lw=1)


def plot_affordances(model, library, classes, path):
    stand = int(np.flatnonzero(library.kind == KIND_STANDING)[0])
    sit = np.flatnonzero(library.kind == KIND_SITTING)
    pose = int(sit[0]) if sit.size else stand
    joints = place_poses(library, np.array([pose]), np.zeros((1, 2)), np.zeros(1))[0]
    torso = library.reference[pose]
    fig, axes = plt.subplots(2, len(classes), figsize=(2.2 * len(classes), 4.6))
    for k, name in enumerate(classes):
        theta = model.theta_[model.classes_.index(name)]
        top, side = affordance_views(theta, torso)
        for row, (img, view) in enumerate(((top, 'top'), (side, 'side'))):
            ax = axes[row, k]
            ext = [-EXTENT, EXTENT, -EXTENT, EXTENT] if view == 'top' else [-EXTENT, EXTENT, 0,
                                                                              HEIGHT]
            ax.imshow(img, origin='lower', extent=ext, cmap='hot', aspect='equal')
            _draw_skeleton(ax, joints, view, 'c')
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f'{name}\n{view}' if row == 0 else view, fontsize=8)
    fig.suptitle('Learned affordances (human at the centre, facing right; 5 m box, 3 m high)',
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def relation_views(model, library, cls_i, cls_j, n_grid=61):
    """P(x_i | x_j) top and side views: x_j at the origin (its base, facing +x), Fig. 5.3."""
    theta_i = model.theta_[model.classes_.index(cls_i)]
    theta_j = model.theta_[model.classes_.index(cls_j)]
    # B_h: humans on a grid around x_j, 8 yaws, every pose type with equal weight
    hx = np.linspace(-EXTENT, EXTENT, 26)
    yaws = 2 * np.pi * np.arange(8) / 8
    H = np.stack(np.meshgrid(hx, hx, yaws, np.arange(library.n_types), indexing='ij'),
                 -1).reshape(-1, 4)
    t = H[:, 3].astype(int)
    ref_local = library.reference[t]
    c, s = np.cos(H[:, 2]), np.sin(H[:, 2])
    ref = np.column_stack([H[:, 0] + c * ref_local[:, 0] - s * ref_local[:, 1],
                           H[:, 1] + s * ref_local[:, 0] + c * ref_local[:, 1], ref_local[:, 2]])
    # x_j: base on a 0.75 m table top at the origin
    obj_j = np.array([0.0, 0.0, 0.75])
    from ..affordance import log_affordance
    d, r, o, v = relative_features(obj_j[None], 0.0, ref, H[:, 2])
    w = np.exp(log_affordance(theta_j, d, r, o, v))
    w /= w.sum()
    keep = w > 1e-4 * w.max()
    xs = np.linspace(-EXTENT, EXTENT, n_grid)
    zs = np.linspace(0, HEIGHT, n_grid // 2 + 1)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing='ij')
    pts = np.stack([X, Y, Z], -1).reshape(-1, 3)
    total = np.zeros(len(pts))
    for h in np.flatnonzero(keep):
        d, r, _, v = relative_features(pts, 0.0, ref[h], H[h, 2])
        total += w[h] * np.exp(log_location_from(theta_i, location_features(d, r, v)))
    total = total.reshape(X.shape)
    return total.sum(axis=2).T, total.sum(axis=1).T


def plot_relations(model, library, pairs, path):
    fig, axes = plt.subplots(2, len(pairs), figsize=(2.3 * len(pairs), 4.6))
    for k, (a, b) in enumerate(pairs):
        top, side = relation_views(model, library, a, b)
        for row, img in enumerate((top, side)):
            ax = axes[row, k]
            ext = [-EXTENT, EXTENT, -EXTENT, EXTENT] if row == 0 else [-EXTENT, EXTENT, 0, HEIGHT]
            ax.imshow(img, origin='lower', extent=ext, cmap='hot', aspect='equal')
            ax.plot([0], [0 if row == 0 else 0.75], 'c^', ms=5)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f'{a} | {b}\n{"top" if row == 0 else "side"}' if row == 0 else 'side',
                         fontsize=8)
    fig.suptitle('Object-object relations derived from affordances (second object at the '
                 'centre facing right)', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_room(model, library, labelled, classes, path, seed=0):
    room = labelled.room
    res = model.arrange(room, classes, random_state=seed)
    fig, axes = plt.subplots(1, len(set(classes)), figsize=(5 * len(set(classes)), 4.6))
    axes = np.atleast_1d(axes)
    outline = np.vstack([room.outline, room.outline[:1]])
    humans = res.humans
    joints = humans.joints(library)
    for ax, name in zip(axes, dict.fromkeys(classes)):
        ax.plot(outline[:, 0], outline[:, 1], 'k-', lw=1.5)
        for lab, cen, size, yaw in zip(room.parts.labels, room.parts.centers, room.parts.sizes,
                                       room.parts.yaws):
            c, s = np.cos(yaw), np.sin(yaw)
            corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * size[:2] / 2
            pts = corners @ np.array([[c, s], [-s, c]]) + cen[:2]
            ax.plot(pts[:, 0], pts[:, 1], color='0.6', lw=0.6)
        prob = res.probabilities[np.array(res.classes) == name].sum(axis=0)
        ax.scatter(res.candidate_positions[:, 0], res.candidate_positions[:, 1], c=prob,
                   cmap='Blues', s=6, vmin=0, vmax=prob.max())
        hx = humans.reference[:, 0]
        hy = humans.reference[:, 1]
        ax.scatter(hx, hy, s=400 * res.human_weights / res.human_weights.max(), c='r', alpha=0.35)
        for k in range(min(len(humans), 6)):
            _draw_skeleton(ax, joints[k], 'top', 'r')
        sel = np.array(res.classes) == name
        ax.plot(res.positions[sel, 0], res.positions[sel, 1], 'g*', ms=12, label='placed')
        truth = labelled.arrangements[0]
        tsel = np.array(truth.classes) == name
        ax.plot(truth.positions[tsel, 0], truth.positions[tsel, 1], 'mx', ms=9, label='labelled')
        ax.set_aspect('equal')
        ax.set_title(f'{room.name}: {name}', fontsize=9)
        ax.legend(fontsize=7, loc='upper right')
    fig.suptitle('Sampled humans (red, size = weight) and placement probability (blue), '
                 'empty room', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _ilcrf_reference(alpha_json):
    """ILCRF's mean location difference at alpha_h = 1 per scenario, from an alpha_h sweep."""
    report = json.loads(Path(alpha_json).read_text())
    values = report['sweep']['values']
    if 1 not in values and 1.0 not in values:
        return {}
    per = next(iter(report['sweep']['results'][values.index(1)].values()))
    return {s: float(np.mean(per[s]['location'])) for s in per}


def plot_sweep(path_json, out, xlabel, log_x, reference=None):
    report = json.loads(Path(path_json).read_text())
    values = report['sweep']['values']
    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    for scenario, style in (('empty', 'o-'), ('partial', 's--')):
        means, stds = [], []
        for res in report['sweep']['results']:
            per = next(iter(res.values()))
            if scenario not in per:
                break
            means.append(np.mean(per[scenario]['location']))
            stds.append(np.std(per[scenario]['location']))
        if len(means) == len(values):
            name = next(iter(report['sweep']['results'][0]))
            ax.errorbar(values, means, yerr=stds, fmt=style, capsize=3,
                        label=f'{name.upper()}-{scenario}')
    for scenario, colour in (('empty', 'C0'), ('partial', 'C1')):
        if reference and scenario in reference:
            ax.axhline(reference[scenario], color=colour, ls=':', lw=1.5,
                       label=f'ILCRF-{scenario} (alpha_h = 1)')
    if log_x:
        ax.set_xscale('log')
    ax.set_xlabel(xlabel)
    ax.set_ylabel('location difference (m)')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--quick', action='store_true', help='only the affordance figure')
    parser.add_argument('--model', type=Path,
                        default=Path(__file__).resolve().parents[1] / 'data' / 'default_model.npz')
    parser.add_argument('--out-dir', type=Path, default=Path('docs/figures'))
    parser.add_argument('--k-sweep', type=Path, default=None)
    parser.add_argument('--alpha-sweep', type=Path, default=None)
    parser.add_argument('--data-dir', type=Path, default=default_data_dir(),
                        help='shared data folder (unused: the rooms are generated)')
    parser.add_argument('--only-sweeps', action='store_true', help='only the two sweep plots')
    args = parser.parse_args(argv)
    if not args.only_sweeps:
        require_input(parser, '--model', args.model,
                      'make it with: python -m ilcrf_node.evaluation.train_default_model')
    for option, path, sweep in (('--k-sweep', args.k_sweep, 'K'),
                                ('--alpha-sweep', args.alpha_sweep, 'alpha_h')):
        require_input(parser, option, path,
                      f'make it with: python -m ilcrf_node.evaluation.arrangement --sweep {sweep} '
                      f'--out {path}')
    prepare_output(parser, '--out-dir', args.out_dir, folder=True)
    if args.only_sweeps:
        _sweep_figures(args)
        return
    model = ILCRF.load(args.model)
    library = PoseLibrary.default()
    wanted = ['monitor', 'keyboard', 'mouse', 'laptop', 'tv', 'cushion', 'book', 'pan', 'shoe',
              'floor_light']
    plot_affordances(model, library, [c for c in wanted if c in model.classes_],
                     args.out_dir / 'affordance_top_side.png')
    if args.quick:
        return
    pairs = [p for p in (('monitor', 'keyboard'), ('mouse', 'keyboard'), ('remote_control', 'tv'),
                         ('cushion', 'tv'), ('utensil', 'pan'))
             if p[0] in model.classes_ and p[1] in model.classes_]
    plot_relations(model, library, pairs, args.out_dir / 'arrangement_object_relations.png')
    test = generate_labelled_rooms((('office', 1), ('living_room', 1)), n_arrangements=1,
                                   first_seed=100)
    plot_room(model, library, test[0], ['monitor', 'mouse'],
              args.out_dir / 'arrangement_room_humans_office.png', seed=args.seed)
    plot_room(model, library, test[1], ['cushion', 'tv'],
              args.out_dir / 'arrangement_room_humans_living.png', seed=args.seed)
    _sweep_figures(args)


def _sweep_figures(args):
    reference = _ilcrf_reference(args.alpha_sweep) if args.alpha_sweep else None
    if args.k_sweep:
        plot_sweep(args.k_sweep, args.out_dir / 'arrangement_flcrf_K.png',
                   'number of human skeletons K (FLCRF)', False, reference)
    if args.alpha_sweep:
        plot_sweep(args.alpha_sweep, args.out_dir / 'arrangement_alpha_h.png', 'alpha_h', True)


if __name__ == '__main__':
    main()
