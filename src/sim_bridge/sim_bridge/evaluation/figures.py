"""The picture of four generated rooms seen by the simulated Kinect, labels coloured.

Usage::

    python -m sim_bridge.evaluation.figures --out docs/figures/sim_four_rooms.png [--seed 0]
    python -m sim_bridge.evaluation.figures --arrangements --out docs/figures/sim_arrangements.png

For one room of each type (layout seed ``--seed``, arrangement 0) it shows: the RGB image
of the view that sees most furniture and objects, the same view with each pixel coloured by
its ground-truth part label, and the stitched cloud of all default views from above,
coloured by label.
"""
from __future__ import annotations

import argparse
import sys

import matplotlib
import numpy as np

from sim_bridge.kinect import SimulatedKinect
from sim_bridge.room_generator import generate_room
from sim_bridge.geometry import rectangle_corners
from sim_bridge.scene_format import OBJECT_CLASSES, PART_LABELS, ROOM_TYPES
from sim_bridge.views import default_views
from sim_bridge.world import NO_LABEL, SceneWorld, stitch

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the headless backend)

_BACKGROUND = ('wall', 'floor')


def label_palette() -> np.ndarray:
    """(len(PART_LABELS), 3) float RGB: a distinct colour per part label, walls and floor grey."""
    cmap = np.concatenate([plt.get_cmap('tab20').colors, plt.get_cmap('tab20b').colors,
                           plt.get_cmap('Dark2').colors])
    colours = np.array(cmap[:len(PART_LABELS)], dtype=float)
    colours[PART_LABELS.index('wall')] = (0.82, 0.82, 0.82)
    colours[PART_LABELS.index('floor')] = (0.62, 0.62, 0.62)
    return colours


def colour_labels(labels: np.ndarray) -> np.ndarray:
    """RGB image (float) of a label image; black where there is no label."""
    palette = np.vstack([label_palette(), np.zeros((1, 3))])
    idx = np.where(labels == NO_LABEL, len(PART_LABELS), labels)
    return palette[idx]


def render_room(room_type, seed, width=640, height=480):
    """RGB and labels of the best view and the stitched cloud of one generated room."""
    scene = generate_room(room_type, seed, 0)
    with SceneWorld(scene) as world:
        kinect = SimulatedKinect(world.client_id, width=width, height=height,
                                 random_state=seed)
        frames, truths = [], []
        for pose in default_views(scene):
            frames.append(kinect.capture(pose))
            truths.append(world.ground_truth(frames[-1]))
    background = [PART_LABELS.index(n) for n in _BACKGROUND] + [NO_LABEL]
    score = [np.isin(t.labels, background, invert=True).sum() for t in truths]
    best = int(np.argmax(score))
    return scene, frames[best], truths[best], stitch(frames, truths, voxel_m=0.02)


def four_rooms_figure(seed=0, out='docs/figures/sim_four_rooms.png', width=640, height=480):
    """Draw and save the figure; returns the path."""
    fig, axes = plt.subplots(3, 4, figsize=(20, 13.5))
    present = set()
    palette = label_palette()
    for col, room_type in enumerate(ROOM_TYPES):
        scene, frame, truth, cloud = render_room(room_type, seed, width, height)
        present |= set(np.unique(cloud.labels).tolist())
        axes[0, col].imshow(frame.rgb)
        axes[0, col].set_title(f'{scene.scene_id}: Kinect RGB', fontsize=11)
        axes[1, col].imshow(colour_labels(truth.labels))
        axes[1, col].set_title('same view, ground-truth part labels', fontsize=11)
        order = np.argsort(cloud.points[:, 2])   # draw high points last, as seen from above
        pts, lab = cloud.points[order], cloud.labels[order]
        step = max(1, len(pts) // 60000)
        axes[2, col].scatter(pts[::step, 0], pts[::step, 1], c=palette[lab[::step]], s=0.5,
                             linewidths=0)
        axes[2, col].set_aspect('equal')
        axes[2, col].set_title(f'stitched cloud, {len(cloud.camera_to_world)} views, from above',
                               fontsize=11)
        axes[2, col].set_xlabel('x (m)')
        axes[2, col].set_ylabel('y (m)')
        for ax in axes[:2, col]:
            ax.set_xticks([])
            ax.set_yticks([])
    handles = [plt.Line2D([], [], marker='s', ls='', color=palette[k], markersize=9,
                          label=PART_LABELS[k]) for k in sorted(present)]
    fig.legend(handles=handles, loc='lower center', ncol=min(12, len(handles)), fontsize=10,
               frameon=False)
    fig.suptitle(f'sim_bridge: generated rooms (layout seed {seed}, arrangement 0) seen by the '
                 f'simulated Kinect', fontsize=14)
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def arrangements_figure(seed=0, out='docs/figures/sim_arrangements.png', n_arrangements=3):
    """Top views of the alternative arrangements of one room of each type."""
    fig, axes = plt.subplots(len(ROOM_TYPES), n_arrangements,
                             figsize=(5.2 * n_arrangements, 4.6 * len(ROOM_TYPES)))
    cmap = plt.get_cmap('tab20')
    categories = sorted(OBJECT_CLASSES)
    colour = {c: cmap(i % 20) for i, c in enumerate(categories)}
    for row, room_type in enumerate(ROOM_TYPES):
        for col in range(n_arrangements):
            ax = axes[row, col]
            scene = generate_room(room_type, seed, col)
            outline = np.vstack([scene.room.outline, scene.room.outline[:1]])
            ax.plot(outline[:, 0], outline[:, 1], 'k-', lw=1.5)
            for item in scene.furniture:
                c = rectangle_corners(item.position[:2], item.size[:2], item.yaw)
                ax.fill(c[:, 0], c[:, 1], facecolor=(0.85, 0.85, 0.85), edgecolor='0.4', lw=0.8)
                f = item.facing() * min(item.size[0], 0.4) * 0.5
                ax.annotate('', xy=np.add(item.position[:2], f), xytext=item.position[:2],
                            arrowprops=dict(arrowstyle='->', color='0.4', lw=0.8))
                ax.text(item.position[0], item.position[1], item.category, fontsize=6,
                        color='0.25', ha='center', va='top')
            for item in scene.objects:
                c = rectangle_corners(item.position[:2], item.size[:2], item.yaw)
                ax.fill(c[:, 0], c[:, 1], facecolor=colour[item.category], edgecolor='k', lw=0.4)
            ax.set_aspect('equal')
            ax.set_title(f'{scene.scene_id}: {len(scene.objects)} objects', fontsize=10)
    handles = [plt.Line2D([], [], marker='s', ls='', color=colour[c], markersize=8, label=c)
               for c in categories]
    fig.legend(handles=handles, loc='lower center', ncol=10, fontsize=9, frameon=False)
    fig.suptitle(f'Alternative arrangements (columns) of the same furniture, layout seed {seed}; '
                 f'grey: furniture with its front, colour: objects', fontsize=12)
    fig.tight_layout(rect=(0, 0.04, 1, 0.98))
    fig.savefig(out, dpi=70)
    plt.close(fig)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m sim_bridge.evaluation.figures',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', default='docs/figures/sim_four_rooms.png')
    parser.add_argument('--seed', type=int, default=0, help='layout seed of the four rooms')
    parser.add_argument('--quick', action='store_true', help='render at 320x240')
    parser.add_argument('--arrangements', action='store_true',
                        help='draw the top views of three arrangements per room type instead')
    args = parser.parse_args(argv)
    if args.seed < 0:
        parser.error(f'seed: expected >= 0, got {args.seed}')
    # imported here, not with the module: sim_bridge's modules import with this package alone
    from perception_node.evaluation.cli import prepare_output
    prepare_output(parser, '--out', args.out)
    if args.arrangements:
        print(arrangements_figure(args.seed, args.out))
        return 0
    size = (320, 240) if args.quick else (640, 480)
    print(four_rooms_figure(args.seed, args.out, *size))
    return 0


if __name__ == '__main__':
    sys.exit(main())
