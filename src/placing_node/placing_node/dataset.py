"""The simulation-labelled placing data set of thesis Sec. 7.5.1.

For each object-area pair of ``catalog.PAIRS`` a training and a test split of
random placements are sampled from the perceived clouds, placements whose
start pose interpenetrates the true models are eliminated, and the rest are
labelled by rigid-body simulation (:mod:`placing_node.labeller`).  A placement
is positive when it is stable *and* in a preferred orientation
(:mod:`placing_node.preferences`), as the thesis labelled stable but
non-preferred placements negative.

The data set is one ``.npz`` file (no pickles) with flat arrays: ``X``
(n, 145), ``y``, ``stable``, ``preferred``, ``pair`` (index into
``pair_names``), ``split`` (0 train, 1 test), ``rotations``, ``translations``,
and the perceived clouds (``cloud_<name>``) the features were computed from.
"""

from dataclasses import dataclass

import numpy as np

from placing_node import catalog
from placing_node.candidates import CandidateSettings, sample_candidates
from placing_node.features import FeatureSettings, placement_features
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.preferences import preferred
from placing_node.views import ViewSettings, capture
from placing_node.world import PhysicsWorld


@dataclass(frozen=True)
class DatasetSettings:
    """How many placements to sample per pair and split, and the sub-settings."""

    per_split: int = 900
    views: ViewSettings = ViewSettings()
    candidates: CandidateSettings = CandidateSettings()
    labels: LabelSettings = LabelSettings()
    features: FeatureSettings = FeatureSettings()


def perceive(model, rng, settings=ViewSettings(), position=(0.0, 0.0, 0.0), quaternion=(0, 0, 0, 1)):
    """Point cloud (n, 3), metres, of ``model`` alone in a world, seen by simulated Kinect views.

    Objects are seen in their upright pose (the model frame); the cloud is in
    the model frame when the pose is the identity.
    """
    with PhysicsWorld() as world:
        body = world.add(model, position=position, quaternion=quaternion)
        lo, hi = model.bounds
        centre = np.asarray(position) + (lo + hi) / 2
        return capture(world, body, centre, np.linalg.norm(hi - lo) / 2, settings, rng)


def perceive_all(rng, settings=ViewSettings(), pairs=catalog.PAIRS):
    """Clouds of the objects (object frame) and areas (area frame) of ``pairs``, by name."""
    objects = [n for n in catalog.OBJECT_BUILDERS if any(o == n for o, _ in pairs)]
    areas = [n for n in catalog.AREA_BUILDERS if any(a == n for _, a in pairs)]
    clouds = {name: perceive(catalog.build_object(name), rng, settings) for name in objects}
    clouds.update({name: perceive(catalog.build_area(name), rng, settings) for name in areas})
    return clouds


def build_pair(object_name, area_name, object_cloud, area_cloud, n, rng, settings=DatasetSettings()):
    """Sample, collision-check, simulate and featurise ``n`` placements of one pair.

    Returns
    -------
    dict of arrays for the non-colliding placements: X, y, stable, preferred,
    rotations, translations; and ``n_sampled``, ``n_colliding`` (ints).
    """
    obj, area = catalog.build_object(object_name), catalog.build_area(area_name)
    rot, trans = sample_candidates(object_cloud, area_cloud, n, rng, settings.candidates)
    with StabilityLabeller(obj, area, settings.labels) as lab:
        stable, colliding, final = lab.label(rot, trans)
    keep = ~colliding
    pref = preferred(obj, area_name, final)
    X = placement_features(object_cloud, area_cloud, rot[keep], trans[keep], settings.features)
    return {'X': X, 'stable': stable[keep], 'preferred': pref[keep], 'y': (stable & pref)[keep],
            'rotations': rot[keep], 'translations': trans[keep],
            'n_sampled': len(rot), 'n_colliding': int(colliding.sum())}


def build_dataset(seed, settings=DatasetSettings(), pairs=catalog.PAIRS, log=None):
    """Build the whole data set; return a dict of flat arrays ready for ``np.savez``."""
    rng = np.random.default_rng(seed)
    clouds = perceive_all(rng, settings.views, pairs)
    parts = []
    counts = []
    for p, (o, a) in enumerate(pairs):
        for split in (0, 1):
            d = build_pair(o, a, clouds[o], clouds[a], settings.per_split, rng, settings)
            m = len(d['y'])
            d.update(pair=np.full(m, p), split=np.full(m, split))
            parts.append(d)
            counts.append((p, split, d['n_sampled'], d['n_colliding'], m, int(d['stable'].sum()),
                           int(d['y'].sum())))
            if log:
                log(f'{o:>14s} {a:>16s} {"train" if split == 0 else "test"}: sampled {d["n_sampled"]}, '
                    f'colliding {d["n_colliding"]}, kept {m}, stable {int(d["stable"].sum())}, '
                    f'positive {int(d["y"].sum())}')
    out = {k: np.concatenate([d[k] for d in parts]) for k in
           ('X', 'y', 'stable', 'preferred', 'rotations', 'translations', 'pair', 'split')}
    out['pair_names'] = np.array([f'{o}|{a}' for o, a in pairs])
    out['counts'] = np.array(counts, dtype=np.int64)
    out['seed'] = np.array(seed)
    for name, cloud in clouds.items():
        out[f'cloud_{name}'] = cloud
    return out


def load_dataset(path):
    """Load a data set written by :func:`build_dataset` (``allow_pickle=False``)."""
    with np.load(path, allow_pickle=False) as f:
        return {k: f[k] for k in f.files}
