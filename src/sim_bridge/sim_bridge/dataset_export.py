"""Write generated scenes and their stitched, labelled Kinect clouds to a folder.

Usage::

    python -m sim_bridge.dataset_export --out DIR --types office,kitchen,living_room,bedroom \\
        --seeds 0-19 [--arrangements 0-2] [--voxel 0.02] [--seed 0] [--quick]

Layout of DIR:

* ``scenes/<scene_id>.json``: the scene (docs/scene_format.md);
* ``clouds/<scene_id>.npz``: the stitched cloud (no pickles; read with :func:`load_cloud`):
  ``points`` (n, 3) float32 m world frame, ``rgb`` (n, 3) uint8, ``labels`` (n,) uint16
  into ``label_names``, ``instances`` (n,) int32 into ``instance_names``, ``view`` (n,)
  uint16, ``camera_to_world`` (k, 4, 4), ``label_names``, ``instance_names`` and
  ``instance_categories`` (``'floor'``, ``'wall'`` or the item's category) as unicode arrays;
* ``index.json``: one entry per scene (ids, files, point and object counts) and the options.

No use site of the generator is written anywhere.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from sim_bridge.kinect import SimulatedKinect
from sim_bridge.room_generator import DEFAULT_ARRANGEMENTS, generate_room
from sim_bridge.scene_format import PART_LABELS, ROOM_TYPES, SCENE_FORMAT_VERSION, save_scene
from sim_bridge.views import default_views
from sim_bridge.world import LabelledCloud, SceneWorld, stitch

CLOUD_KEYS = ('points', 'rgb', 'labels', 'instances', 'view', 'camera_to_world', 'label_names',
              'instance_names', 'instance_categories')


def parse_int_ranges(text: str, name: str = 'seeds') -> list:
    """``'0-3,7'`` -> ``[0, 1, 2, 3, 7]``.

    Raises
    ------
    ValueError
        Naming ``name`` when the text is not comma-separated non-negative integers or
        ``a-b`` ranges with a <= b.
    """
    out = []
    for token in str(text).split(','):
        token = token.strip()
        try:
            if '-' in token:
                a, b = (int(t) for t in token.split('-', 1))
                if a > b or a < 0:
                    raise ValueError
                out.extend(range(a, b + 1))
            else:
                v = int(token)
                if v < 0:
                    raise ValueError
                out.append(v)
        except ValueError:
            raise ValueError(f'{name}: expected non-negative integers or ranges like "0-19,25", '
                             f'got {text!r}') from None
    return sorted(set(out))


def capture_scene(scene, width=640, height=480, voxel_m=0.02, noise_seed=0, textures=True,
                  n_turn=6, corners=True):
    """Render a scene from its default views and stitch the labelled cloud.

    Returns
    -------
    cloud : LabelledCloud
    instance_names : list of str
    instance_categories : list of str
    """
    with SceneWorld(scene, textures=textures) as world:
        kinect = SimulatedKinect(world.client_id, width=width, height=height,
                                 random_state=noise_seed)
        frames, truths = [], []
        for pose in default_views(scene, n_turn=n_turn, corners=corners):
            frame = kinect.capture(pose)
            frames.append(frame)
            truths.append(world.ground_truth(frame))
        cloud = stitch(frames, truths, voxel_m=voxel_m)
        names = list(world.instance_names)
    categories = [n if n == 'floor' else 'wall' if n.startswith('wall_') else scene.item(n).category
                  for n in names]
    return cloud, names, categories


def save_cloud(path, cloud: LabelledCloud, instance_names, instance_categories) -> Path:
    """Write a labelled cloud as compressed .npz (no object arrays)."""
    path = Path(path)
    np.savez_compressed(path, points=cloud.points, rgb=cloud.rgb, labels=cloud.labels,
                        instances=cloud.instances, view=cloud.view,
                        camera_to_world=cloud.camera_to_world,
                        label_names=np.array(PART_LABELS), instance_names=np.array(instance_names),
                        instance_categories=np.array(instance_categories))
    return path


def load_cloud(path) -> dict:
    """Read an exported cloud; returns a dict of the arrays in :data:`CLOUD_KEYS`.

    Raises
    ------
    ValueError
        When a key is missing or the point arrays disagree in length.
    """
    with np.load(path, allow_pickle=False) as data:
        missing = [k for k in CLOUD_KEYS if k not in data.files]
        if missing:
            raise ValueError(f'{path}: not a sim_bridge cloud, missing {", ".join(missing)}')
        out = {k: data[k] for k in CLOUD_KEYS}
    n = len(out['points'])
    if any(len(out[k]) != n for k in ('rgb', 'labels', 'instances', 'view')):
        raise ValueError(f'{path}: per-point arrays have different lengths')
    return out


def export(out_dir, room_types, seeds, arrangements, width=640, height=480, voxel_m=0.02,
           noise_seed=0, textures=True, n_turn=6, corners=True, log=None) -> dict:
    """Generate, render and write scenes; returns the index written to ``index.json``."""
    for t in room_types:
        if t not in ROOM_TYPES:
            raise ValueError(f'types: unknown room type {t!r}; expected some of {", ".join(ROOM_TYPES)}')
    out_dir = Path(out_dir)
    (out_dir / 'scenes').mkdir(parents=True, exist_ok=True)
    (out_dir / 'clouds').mkdir(parents=True, exist_ok=True)
    entries = []
    start = time.perf_counter()
    for t in room_types:
        for seed in seeds:
            for arrangement in arrangements:
                t0 = time.perf_counter()
                scene = generate_room(t, seed, arrangement)
                rng_seed = [int(noise_seed), ROOM_TYPES.index(t), int(seed), int(arrangement)]
                cloud, names, categories = capture_scene(
                    scene, width, height, voxel_m, np.random.SeedSequence(rng_seed), textures,
                    n_turn, corners)
                scene_file = save_scene(scene, out_dir / 'scenes' / f'{scene.scene_id}.json')
                cloud_file = save_cloud(out_dir / 'clouds' / f'{scene.scene_id}.npz', cloud, names,
                                        categories)
                entries.append({'scene_id': scene.scene_id, 'room_type': t, 'seed': seed,
                                'arrangement': arrangement,
                                'scene_file': str(scene_file.relative_to(out_dir)),
                                'cloud_file': str(cloud_file.relative_to(out_dir)),
                                'n_points': int(len(cloud.points)),
                                'n_views': int(len(cloud.camera_to_world)),
                                'n_furniture': len(scene.furniture), 'n_objects': len(scene.objects)})
                if log is not None:
                    log(f'{scene.scene_id}: {len(cloud.points)} points from '
                        f'{len(cloud.camera_to_world)} views, {time.perf_counter() - t0:.1f} s')
    index = {'format': 'sim_bridge-dataset', 'scene_format_version': SCENE_FORMAT_VERSION,
             'label_names': list(PART_LABELS),
             'options': {'width': width, 'height': height, 'voxel_m': voxel_m,
                         'noise_seed': noise_seed, 'textures': textures, 'n_turn': n_turn,
                         'corners': corners},
             'seconds': round(time.perf_counter() - start, 2), 'scenes': entries}
    (out_dir / 'index.json').write_text(json.dumps(index, indent=1) + '\n', encoding='utf-8')
    return index


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m sim_bridge.dataset_export',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', required=True, help='output folder (created)')
    parser.add_argument('--types', default=','.join(ROOM_TYPES),
                        help='comma-separated room types (default: all four)')
    parser.add_argument('--seeds', default='0-19', help='layout seeds, e.g. 0-19 or 0,3,5')
    parser.add_argument('--arrangements', default=f'0-{DEFAULT_ARRANGEMENTS - 1}',
                        help='arrangement indices per room (default 0-2)')
    parser.add_argument('--voxel', type=float, default=0.02,
                        help='voxel side of the stitched cloud, metres (0 keeps every point)')
    parser.add_argument('--seed', type=int, default=0, help='seed of the sensor noise')
    parser.add_argument('--width', type=int, default=640)
    parser.add_argument('--height', type=int, default=480)
    parser.add_argument('--no-textures', action='store_true', help='plain colours only')
    parser.add_argument('--quick', action='store_true',
                        help='320x240 images, 4 turning views, no corner views, arrangement 0')
    args = parser.parse_args(argv)
    try:
        types = [t.strip() for t in args.types.split(',') if t.strip()]
        seeds = parse_int_ranges(args.seeds, 'seeds')
        arrangements = [0] if args.quick else parse_int_ranges(args.arrangements, 'arrangements')
        if args.voxel < 0:
            raise ValueError(f'voxel: expected >= 0 metres, got {args.voxel}')
    except ValueError as exc:
        parser.error(str(exc))
    width, height = (320, 240) if args.quick else (args.width, args.height)
    index = export(args.out, types, seeds, arrangements, width=width, height=height,
                   voxel_m=args.voxel, noise_seed=args.seed, textures=not args.no_textures,
                   n_turn=4 if args.quick else 6, corners=not args.quick,
                   log=lambda msg: print(msg, flush=True))
    n = len(index['scenes'])
    print(f'wrote {n} scenes to {os.fspath(args.out)} in {index["seconds"]:.1f} s '
          f'({index["seconds"] / max(n, 1):.2f} s per scene)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
