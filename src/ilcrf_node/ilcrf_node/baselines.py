"""The baselines of Table 5.2 and a factory for every compared method.

* Chance: objects placed uniformly at random on the candidate placements.
* Obj [54]: heuristic object-object relations, placing objects in sequence:
  each new object takes as reference the already placed object whose learned
  Gaussian (:mod:`object_relations`) has the smallest variance, and samples its
  location and orientation from that Gaussian (Sec. 5.2, footnote 1).
* Human+obj [54]: the placement distributions inferred by Obj and by ILCRF-H,
  combined linearly (equal weights, fixed before any evaluation) and maximised.
* CRF, ILCRF-H, ILCRF-Aff, ILCRF-NSH, FLCRF and ILCRF are :class:`ILCRF`
  with the hyperparameters listed in :data:`ILCRF_VARIANTS`.
"""

from __future__ import annotations

import numpy as np

from .errors import ArrangementError
from .ilcrf import ILCRF, ArrangementResult
from .object_relations import ObjectRelations
from .scene_data import Arrangement, LabelledRoom

#: Keyword arguments of :class:`ILCRF` that make each model variant of Table 5.2.
ILCRF_VARIANTS = {
    'crf': {'human_mode': 'none'},
    'ilcrf_h': {'use_object_edges': False},
    'ilcrf_aff': {'shared_affordance': True},
    'ilcrf_nsh': {'human_mode': 'per_object'},
    'flcrf': {'human_mode': 'fixed'},
    'ilcrf': {},
}

METHODS = ('chance', 'obj', 'crf', 'ilcrf_h', 'human_obj', 'ilcrf_aff', 'ilcrf_nsh', 'flcrf',
           'ilcrf')
METHOD_LABELS = {'chance': 'Chance', 'obj': 'Obj.', 'crf': 'CRF', 'ilcrf_h': 'ILCRF-H',
                 'human_obj': 'Human+obj', 'ilcrf_aff': 'ILCRF-Aff.', 'ilcrf_nsh': 'ILCRF-NSH',
                 'flcrf': 'FLCRF', 'ilcrf': 'ILCRF'}


def _empty_humans(geo):
    return geo.humans.subset(np.zeros(0, dtype=np.int64))


class _GeometryMixin:
    """Room preparation shared with :class:`ILCRF` (same candidate grids)."""

    def _check_fitted(self):
        if not hasattr(self, 'classes_'):
            raise RuntimeError('arrange: the model is not fitted; call fit() first')

    def _check_request(self, room, classes, existing, geometry):
        self._check_fitted()
        classes = tuple(classes)
        if not classes:
            raise ArrangementError('classes: nothing to place (expected at least one object type)')
        unknown = sorted({c for c in classes if c not in self.classes_})
        if unknown:
            raise ArrangementError(f'classes: unknown object type(s) {unknown}; the model knows '
                                   f'{list(self.classes_)}')
        geo = self.geometry_model_.prepare(room) if geometry is None else geometry
        existing = Arrangement.empty() if existing is None else existing
        existing = existing.subset(np.array([c in self.classes_ for c in existing.classes],
                                            dtype=bool))
        return classes, geo, existing

    def prepare(self, room):
        return self.geometry_model_.prepare(room)


class ChanceArranger(_GeometryMixin):
    """Chance: every object at a uniformly random candidate placement.

    Parameters
    ----------
    geometry : dict, optional
        :class:`ILCRF` keyword arguments that set the candidate grids.
    """

    def __init__(self, geometry=None):
        self.geometry = geometry

    def fit(self, rooms, geometries=None):
        rooms = list(rooms)
        if not rooms or not all(isinstance(r, LabelledRoom) for r in rooms):
            raise TypeError('rooms: expected a non-empty sequence of LabelledRoom')
        self.classes_ = tuple(sorted({c for r in rooms for a in r.arrangements
                                      for c in a.classes}))
        self.geometry_model_ = ILCRF(**(self.geometry or {}))
        return self

    def arrange(self, room, classes, existing=None, random_state=0, geometry=None,
                callback=None, n_iter=None):
        classes, geo, _ = self._check_request(room, classes, existing, geometry)
        rng = np.random.default_rng(random_state)
        places = geo.placements
        k = rng.integers(len(places), size=len(classes))
        prob = np.full((len(classes), len(places)), 1.0 / len(places))
        return ArrangementResult(classes, places.positions[k].copy(),
                                 places.yaws[rng.integers(len(places.yaws), size=len(classes))],
                                 np.full(len(classes), 1.0 / len(places)),
                                 places.positions.copy(), prob, _empty_humans(geo), np.zeros(0))


def reference_distribution(relations, a, places, ref_class, ref_pos, ref_yaw):
    """Obj's distribution for an object of class ``a`` given placed objects.

    Returns
    -------
    ref : int or None
        Index of the reference object (smallest learned variance), None if
        no placed object is linked to class ``a``.
    prob : (c,) float64
        The reference's Gaussian over the candidates (uniform without one).
    """
    c = len(places)
    if len(ref_class) == 0:
        return None, np.full(c, 1.0 / c)
    linked = relations.edge_[a, ref_class]
    if not linked.any():
        return None, np.full(c, 1.0 / c)
    spread = np.where(linked, relations.location_spread()[a, ref_class], np.inf)
    ref = int(np.argmin(spread))
    logp, _ = relations.log_location(a, places.positions, ref_class[ref:ref + 1],
                                     ref_pos[ref:ref + 1], ref_yaw[ref:ref + 1])
    p = np.exp(logp - logp.max())
    return ref, p / p.sum()


class ObjectHeuristicArranger(_GeometryMixin):
    """Obj [54]: sequential placement from the lowest-variance object-object relation.

    Parameters
    ----------
    relations : dict, optional
        Keyword arguments of :class:`ObjectRelations`.
    geometry : dict, optional
        :class:`ILCRF` keyword arguments that set the candidate grids.
    """

    def __init__(self, relations=None, geometry=None):
        self.relations = relations
        self.geometry = geometry

    def fit(self, rooms, geometries=None):
        rooms = list(rooms)
        if not rooms or not all(isinstance(r, LabelledRoom) for r in rooms):
            raise TypeError('rooms: expected a non-empty sequence of LabelledRoom')
        arrs = [a for r in rooms for a in r.arrangements if len(a)]
        self.classes_ = tuple(sorted({c for a in arrs for c in a.classes}))
        self.relations_ = ObjectRelations(**(self.relations or {})).fit(arrs, self.classes_)
        self.geometry_model_ = ILCRF(**(self.geometry or {}))
        return self

    def arrange(self, room, classes, existing=None, random_state=0, geometry=None,
                callback=None, n_iter=None):
        classes, geo, existing = self._check_request(room, classes, existing, geometry)
        rng = np.random.default_rng(random_state)
        places = geo.placements
        index = {c: i for i, c in enumerate(self.classes_)}
        ref_cls = [index[c] for c in existing.classes]
        ref_pos = list(existing.positions)
        ref_yaw = list(existing.yaws)
        out_pos, out_yaw, prob = [], [], []
        for name in classes:
            a = index[name]
            rc, rp, ry = np.array(ref_cls, dtype=np.int64), np.reshape(ref_pos, (-1, 3)), \
                np.array(ref_yaw, dtype=np.float64)
            ref, p = reference_distribution(self.relations_, a, places, rc, rp, ry)
            if ref is None:
                k = int(rng.integers(len(places)))
                yaw = places.yaws[rng.integers(len(places.yaws))]
            else:
                b = rc[ref]
                local = rng.multivariate_normal(self.relations_.mean_[a, b],
                                                self.relations_.cov_[a, b])
                c, s = np.cos(ry[ref]), np.sin(ry[ref])
                world = rp[ref] + np.array([c * local[0] - s * local[1],
                                            s * local[0] + c * local[1], local[2]])
                k = int(places.nearest(world[None])[0])
                yaw = ry[ref] + rng.normal(self.relations_.yaw_mean_[a, b],
                                           self.relations_.yaw_std_[a, b])
                yaw = places.yaws[places.nearest_yaw(np.array([yaw]))[0]]
            out_pos.append(places.positions[k])
            out_yaw.append(yaw)
            prob.append(p)
            ref_cls.append(a)
            ref_pos.append(places.positions[k])
            ref_yaw.append(yaw)
        prob = np.array(prob)
        return ArrangementResult(classes, np.array(out_pos), np.array(out_yaw),
                                 prob[np.arange(len(classes)),
                                      places.nearest(np.array(out_pos))],
                                 places.positions.copy(), prob, _empty_humans(geo), np.zeros(0))


class HumanObjArranger(_GeometryMixin):
    """Human+obj [54]: w * P_ILCRF-H + (1 - w) * P_Obj, maximised, object by object.

    Parameters
    ----------
    weight : float in [0, 1]
        Weight of the human-context distribution (0.5: no preference, fixed a priori).
    ilcrf : dict, optional
        Keyword arguments of the ILCRF-H model.
    relations : dict, optional
    """

    def __init__(self, weight=0.5, ilcrf=None, relations=None):
        self.weight = weight
        self.ilcrf = ilcrf
        self.relations = relations

    def fit(self, rooms, geometries=None):
        if not 0.0 <= self.weight <= 1.0:
            raise ValueError(f'weight: expected a weight in [0, 1], got {self.weight!r}')
        kwargs = dict(self.ilcrf or {})
        kwargs['use_object_edges'] = False
        self.human_ = ILCRF(**kwargs).fit(rooms, geometries=geometries)
        self.obj_ = ObjectHeuristicArranger(relations=self.relations).fit(rooms)
        self.classes_ = self.human_.classes_
        self.geometry_model_ = self.human_
        return self

    @classmethod
    def from_models(cls, human, obj, weight=0.5):
        """Combine an already fitted ILCRF-H and Obj (saves fitting ILCRF-H twice)."""
        if human.use_object_edges or not hasattr(human, 'theta_'):
            raise ValueError('human: expected a fitted ILCRF with use_object_edges=False')
        out = cls(weight=weight)
        out.human_, out.obj_, out.classes_, out.geometry_model_ = human, obj, human.classes_, human
        return out

    def arrange(self, room, classes, existing=None, random_state=0, geometry=None,
                callback=None, n_iter=None):
        classes, geo, existing = self._check_request(room, classes, existing, geometry)
        human = self.human_.arrange(room, classes, existing=existing, random_state=random_state,
                                    geometry=geo, callback=callback, n_iter=n_iter)
        places = geo.placements
        index = {c: i for i, c in enumerate(self.obj_.classes_)}
        ref_cls = [index[c] for c in existing.classes if c in index]
        keep = [c in index for c in existing.classes]
        ref_pos = list(existing.positions[keep])
        ref_yaw = list(existing.yaws[keep])
        out_pos, scores, prob = [], [], []
        for q, name in enumerate(classes):
            a = index.get(name)
            if a is None:
                p_obj = np.full(len(places), 1.0 / len(places))
            else:
                _, p_obj = reference_distribution(self.obj_.relations_, a, places,
                                                  np.array(ref_cls, dtype=np.int64),
                                                  np.reshape(ref_pos, (-1, 3)),
                                                  np.array(ref_yaw, dtype=np.float64))
            p = self.weight * human.probabilities[q] + (1.0 - self.weight) * p_obj
            k = int(np.argmax(p))
            out_pos.append(places.positions[k])
            scores.append(p[k])
            prob.append(p)
            if a is not None:
                ref_cls.append(a)
                ref_pos.append(places.positions[k])
                ref_yaw.append(human.yaws[q])
        return ArrangementResult(classes, np.array(out_pos), human.yaws.copy(), np.array(scores),
                                 places.positions.copy(), np.array(prob), human.humans,
                                 human.human_weights)


def make_method(name, ilcrf_kwargs=None, n_humans=5):
    """An unfitted estimator for one method of Table 5.2.

    Parameters
    ----------
    name : str
        One of :data:`METHODS`.
    ilcrf_kwargs : dict, optional
        Common :class:`ILCRF` keyword arguments (iterations, grids, seed, alpha_h).
    n_humans : int
        K of FLCRF.
    """
    kwargs = dict(ilcrf_kwargs or {})
    if name == 'chance':
        return ChanceArranger(geometry=kwargs)
    if name == 'obj':
        return ObjectHeuristicArranger(geometry=kwargs)
    if name == 'human_obj':
        return HumanObjArranger(ilcrf=kwargs)
    if name not in ILCRF_VARIANTS:
        raise ValueError(f'name: expected one of {METHODS}, got {name!r}')
    kwargs.update(ILCRF_VARIANTS[name])
    if name == 'flcrf':
        kwargs['n_humans'] = n_humans
    return ILCRF(**kwargs)
