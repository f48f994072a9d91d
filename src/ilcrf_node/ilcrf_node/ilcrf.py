"""The infinite latent CRF for scene arrangement (Definition 3, Eq. 4.3-4.10, Alg. 2).

Every object i is a node y_i (its placement) linked to one latent human
h_{z_i}; the humans come from a Dirichlet process DP(alpha_h, B_h) and the
edge potential is the object's affordance (Eq. 3.1); objects are also linked
to each other by the Gaussian potentials of :mod:`object_relations` (E_Y).

Learning (Table 4.1, "Scene Arrangement / train"): labels y are given; Gibbs
sampling alternates z (Eq. 4.6), h (Eq. 4.7) and the affordance parameters
(Eq. 4.9, as the MAP estimate of Sec. 4.2.2).  With ``affordance_topics=True``
the affordance of each object type is also sampled from a second DP over
topics shared across types (Eq. 4.8 with footnote 3).

Inference (Alg. 2): z (Eq. 4.6), h (Eq. 4.7) and y (Eq. 4.10) are sampled in
turn, and each object goes where its samples fall most often
(the neighbourhood of Step 3).

The variants of Table 5.2 are hyperparameters of the same estimator:
``human_mode='none'`` is the CRF, ``use_object_edges=False`` is ILCRF-H,
``shared_affordance=True`` is ILCRF-Aff, ``human_mode='per_object'`` is
ILCRF-NSH and ``human_mode='fixed'`` with ``n_humans=K`` is FLCRF.

B_h is the uniform distribution over the physically valid configurations of
:func:`physics.human_candidates`, so Eq. 4.7 is sampled exactly, over every
candidate at once.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .affordance import (N_PARAMS, AffordancePrior, fit_affordance, location_features,
                         log_affordance, log_location_from, log_location_terms,
                         log_orientation_term, relative_features)
from .candidates import PlacementCandidates, placement_candidates
from .crp import crp_log_prior, normalise_log, sample_log
from .errors import ArrangementError
from .object_relations import ObjectRelations
from .physics import HumanCandidates, OccupancyGrid, human_candidates
from .poses import PoseLibrary
from .scene_data import Arrangement, LabelledRoom, Room

HUMAN_MODES = ('dp', 'fixed', 'per_object', 'none')


@dataclass(frozen=True)
class RoomGeometry:
    """What a room offers: B_h's support and the candidate placements."""

    room: Room
    humans: HumanCandidates
    placements: PlacementCandidates


@dataclass(frozen=True)
class ArrangementResult:
    """The answer of Alg. 2 for one scene.

    Attributes
    ----------
    classes : tuple of str, length n
    positions : (n, 3) float64, metres
    yaws : (n,) float64, radians
    scores : (n,) float64
        Fraction of the Gibbs samples that fell in the chosen neighbourhood.
    candidate_positions : (c, 3) float64, metres
    probabilities : (n, c) float64
        Placement probability of each object over the candidates (the
        conditional of Eq. 4.10 averaged over the samples; rows sum to 1).
    humans : HumanCandidates
        Distinct humans sampled after burn-in, most frequent first.
    human_weights : (k,) float64
        Fraction of the human samples that chose each (sums to 1); empty for
        models without humans.
    """

    classes: tuple
    positions: np.ndarray
    yaws: np.ndarray
    scores: np.ndarray
    candidate_positions: np.ndarray
    probabilities: np.ndarray
    humans: HumanCandidates
    human_weights: np.ndarray


def log_psi_matrix(theta_rows, positions, yaws, humans):
    """log psi^ho of every object against every human (Eq. 3.1), (n, M).

    Parameters
    ----------
    theta_rows : (n, 8) float64
        The affordance of each object.
    positions : (n, 3) float64, metres
    yaws : (n,) float64, radians
    humans : HumanCandidates, M of them
    """
    d, r, o, v = relative_features(positions[:, None, :], yaws[:, None],
                                   humans.reference[None, :, :], humans.yaw[None, :])
    return log_affordance(theta_rows[:, None, :], d, r, o, v)


def marginal_log_psi(theta_rows, places, humans, rng, n_sample=128):
    """log sum_y psi^ho(y, h) over the candidate placements y, for every human h, (n, M).

    Alg. 2 samples z, h and y in turn; with a single free object this chain
    rarely leaves the first human it meets, because the object follows the
    human and the human follows the object.  During burn-in we therefore
    sample z and h with the free objects' placements summed out (a partially
    collapsed Gibbs step: the object-object terms are left out of the sum).
    The sum runs over a random subset of ``n_sample`` candidates and keeps only
    the location terms (the orientation term sums to one over its bins).

    Parameters
    ----------
    theta_rows : (n, 8) float64
    places : PlacementCandidates
    humans : HumanCandidates
    rng : numpy.random.Generator
    n_sample : int

    Returns
    -------
    (n, M) float64
    """
    if theta_rows.shape[0] == 0:
        return np.zeros((0, len(humans)))
    pick = rng.choice(len(places), size=min(n_sample, len(places)), replace=False)
    d, r, _, v = relative_features(places.positions[pick][:, None, :], 0.0,
                                   humans.reference[None], humans.yaw[None])
    feats = location_features(d, r, v)
    uniq, inverse = np.unique(theta_rows, axis=0, return_inverse=True)
    out = np.empty((len(uniq), len(humans)))
    scale = np.log(len(places) / len(pick))
    for u in range(len(uniq)):
        loc = log_location_from(uniq[u], feats)
        top = loc.max(axis=0)
        out[u] = top + np.log(np.exp(loc - top).sum(axis=0)) + scale
    return out[inverse.ravel()]


class _HumanState:
    """Latent humans of one scene: z (object -> component) and h (component -> candidate)."""

    def __init__(self, mode, n_obj, humans, alpha, n_aux, n_fixed, rng):
        self.mode, self.alpha, self.n_aux, self.humans = mode, alpha, n_aux, humans
        if mode == 'per_object':
            self.z = np.arange(n_obj)
            self.h = humans.sample_prior(rng, n_obj)
        elif mode == 'fixed':
            self.z = rng.integers(n_fixed, size=n_obj)
            self.h = humans.sample_prior(rng, n_fixed)
        else:
            # Alg. 2 Step 1: z random in 1..N, H sampled from B_h; keep non-empty ones.
            z = rng.integers(max(n_obj, 1), size=n_obj)
            used, self.z = np.unique(z, return_inverse=True)
            self.h = humans.sample_prior(rng, used.size)
        self.counts = np.bincount(self.z, minlength=len(self.h))

    def sample_z(self, L, rng):
        """Eq. 4.6 for every object in turn (or the finite-K analogue)."""
        if self.mode == 'per_object':
            return
        for i in range(L.shape[0]):
            k_old = self.z[i]
            self.counts[k_old] -= 1
            if self.mode == 'fixed':
                n_fixed = len(self.h)
                logp = np.log(self.counts + self.alpha / n_fixed) + L[i, self.h]
                k = sample_log(rng, logp)
            else:
                aux = self.humans.sample_prior(rng, self.n_aux)
                if self.counts[k_old] == 0:
                    # Neal's algorithm 8: a singleton's own h is one of the m auxiliaries
                    aux[0] = self.h[k_old]
                    self._drop(k_old)
                logp = crp_log_prior(self.counts, self.alpha, self.n_aux)
                logp += np.concatenate([L[i, self.h], L[i, aux]])
                k = sample_log(rng, logp)
                if k >= len(self.h):
                    self.h = np.append(self.h, aux[k - len(self.h)])
                    self.counts = np.append(self.counts, 0)
                    k = len(self.h) - 1
            self.z[i] = k
            self.counts[k] += 1

    def _drop(self, k):
        self.h = np.delete(self.h, k)
        self.counts = np.delete(self.counts, k)
        self.z[self.z > k] -= 1

    def sample_h(self, L, rng):
        """Eq. 4.7: h_k over all of B_h's support, given its objects."""
        for k in range(len(self.h)):
            members = np.flatnonzero(self.z == k)
            if members.size == 0:
                self.h[k] = self.humans.sample_prior(rng, 1)[0]  # an empty fixed human
                continue
            self.h[k] = sample_log(rng, self.humans.log_prior + L[members].sum(axis=0))


class ILCRF:
    """Infinite latent CRF for arranging objects in rooms (Sec. 4.2, 5.2).

    Parameters
    ----------
    alpha_h : float
        Concentration of DP(alpha_h, B_h) over humans (Eq. 4.6).
    n_aux : int
        m, auxiliary humans (and topics) drawn per conditional (Eq. 4.6, 4.8).
    human_mode : {'dp', 'fixed', 'per_object', 'none'}
        'dp' ILCRF; 'fixed' FLCRF with ``n_humans``; 'per_object' ILCRF-NSH
        (z_i = i); 'none' no humans (CRF).
    n_humans : int
        K of FLCRF.
    use_object_edges : bool
        Include psi^oo in Eq. 4.10 (False: ILCRF-H).
    shared_affordance : bool
        One affordance shared by every class (ILCRF-Aff).
    affordance_topics : bool
        Also sample topics shared across types during learning (Eq. 4.8-4.9,
        footnote 3); the result is in ``topic_theta_`` / ``class_topic_``.
    alpha_psi : float
        Concentration of DP(alpha_psi, B_psi) over affordance topics.
    prior : AffordancePrior
        B_psi of Sec. 4.2.2.
    n_train_iter, n_test_iter, burn_in : int
        Gibbs sweeps for learning, for inference, and the inference sweeps discarded.
    neighbourhood : float, metres
        Radius of the neighbourhood of Alg. 2 Step 3.
    human_spacing, placement_spacing : float, metres
        Grid steps of B_h's locations and of the candidate placements.
    human_yaws, placement_yaws : int
        Orientation bins of humans and of objects.
    pose_library : PoseLibrary, optional
        Default: the shipped UTKinect pose types.
    relations : dict, optional
        Keyword arguments of :class:`ObjectRelations`.
    random_state : int or None
        Seed of learning; inference takes its own seed.

    Attributes
    ----------
    classes_ : tuple of str
    theta_ : (C, 8) float64
        Learned affordance of each class (Eq. 3.5 order).
    relations_ : ObjectRelations
    humans_per_scene_ : (S,) int
        Number of humans in the last learning sweep of each training scene.
    trace_ : dict
        Mean number of humans per scene after each learning sweep.
    """

    def __init__(self, alpha_h=1.0, n_aux=3, human_mode='dp', n_humans=5,
                 use_object_edges=True, shared_affordance=False, affordance_topics=False,
                 alpha_psi=1.0, prior=AffordancePrior(), n_train_iter=20, n_test_iter=40,
                 burn_in=10, neighbourhood=0.25, human_spacing=0.3, human_yaws=8,
                 placement_spacing=0.1, placement_yaws=16, pose_library=None, relations=None,
                 random_state=0):
        self.alpha_h = alpha_h
        self.n_aux = n_aux
        self.human_mode = human_mode
        self.n_humans = n_humans
        self.use_object_edges = use_object_edges
        self.shared_affordance = shared_affordance
        self.affordance_topics = affordance_topics
        self.alpha_psi = alpha_psi
        self.prior = prior
        self.n_train_iter = n_train_iter
        self.n_test_iter = n_test_iter
        self.burn_in = burn_in
        self.neighbourhood = neighbourhood
        self.human_spacing = human_spacing
        self.human_yaws = human_yaws
        self.placement_spacing = placement_spacing
        self.placement_yaws = placement_yaws
        self.pose_library = pose_library
        self.relations = relations
        self.random_state = random_state

    # ------------------------------------------------------------------ checks and geometry
    def _check_params(self):
        if self.human_mode not in HUMAN_MODES:
            raise ValueError(f'human_mode: expected one of {HUMAN_MODES}, got {self.human_mode!r}')
        if not self.alpha_h > 0 or not self.alpha_psi > 0:
            raise ValueError(f'alpha_h, alpha_psi: expected positive concentrations, '
                             f'got {self.alpha_h!r}, {self.alpha_psi!r}')
        for name in ('n_aux', 'n_humans', 'n_train_iter', 'n_test_iter', 'human_yaws',
                     'placement_yaws'):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f'{name}: expected an int >= 1, got {value!r}')
        if not isinstance(self.burn_in, (int, np.integer)) or not 0 <= self.burn_in < self.n_test_iter:
            raise ValueError(f'burn_in: expected an int in [0, n_test_iter), got {self.burn_in!r}')
        if self.human_mode == 'none' and not self.use_object_edges:
            raise ValueError('use_object_edges: a model without humans needs object edges')

    @property
    def uses_humans(self):
        return self.human_mode != 'none'

    def _library(self):
        return PoseLibrary.default() if self.pose_library is None else self.pose_library

    def prepare(self, room):
        """B_h's support and the candidate placements of a room (cached by callers).

        Raises
        ------
        ArrangementError
            If the room has no parts, no valid human pose or no free surface.
        """
        if not isinstance(room, Room):
            raise TypeError(f'room: expected Room, got {type(room).__name__}')
        if len(room.parts) == 0:
            raise ArrangementError(f'room {room.name!r}: empty room (no labelled scene parts)')
        grid = OccupancyGrid(room)
        humans = human_candidates(room, self._library(), spacing=self.human_spacing,
                                  n_yaw=self.human_yaws, grid=grid)
        places = placement_candidates(room, spacing=self.placement_spacing,
                                      n_yaw=self.placement_yaws, grid=grid)
        return RoomGeometry(room, humans, places)

    def _class_index(self, classes, what):
        index = {c: i for i, c in enumerate(self.classes_)}
        unknown = sorted({c for c in classes if c not in index})
        if unknown:
            raise ArrangementError(f'{what}: unknown object type(s) {unknown}; the model knows '
                                   f'{list(self.classes_)}')
        return np.array([index[c] for c in classes], dtype=np.int64)

    def _theta_rows(self, cls):
        return self.theta_[np.zeros_like(cls) if self.shared_affordance else cls]

    # ------------------------------------------------------------------ learning
    def fit(self, rooms, geometries=None):
        """Learn affordances (Gibbs over z, h, psi; Table 4.1) and object relations.

        Parameters
        ----------
        rooms : sequence of LabelledRoom
            Training rooms, each with one or more labelled arrangements (scenes).
        geometries : sequence of RoomGeometry, optional
            Precomputed :meth:`prepare` of each room.

        Returns
        -------
        self
        """
        self._check_params()
        rooms = list(rooms)
        if not rooms or not all(isinstance(r, LabelledRoom) for r in rooms):
            raise TypeError('rooms: expected a non-empty sequence of LabelledRoom')
        rng = np.random.default_rng(self.random_state)
        scenes = [(i, arr) for i, r in enumerate(rooms) for arr in r.arrangements if len(arr)]
        if not scenes:
            raise ValueError('rooms: expected at least one non-empty arrangement')
        self.classes_ = tuple(sorted({c for _, arr in scenes for c in arr.classes}))
        n_cls = len(self.classes_)
        self.relations_ = ObjectRelations(**(self.relations or {})).fit(
            [arr for _, arr in scenes], self.classes_)
        self.theta_ = np.tile(self.prior.broad_theta(), (1 if self.shared_affordance else n_cls, 1))
        self.trace_ = {'humans_per_scene': [], 'n_topics': []}
        self.humans_per_scene_ = np.zeros(len(scenes), dtype=np.int64)
        if not self.uses_humans:
            return self
        if geometries is None:
            geometries = [self.prepare(r.room) for r in rooms]
        cls = [self._class_index(arr.classes, 'rooms') for _, arr in scenes]
        states = [_HumanState(self.human_mode, len(arr), geometries[i].humans, self.alpha_h,
                              self.n_aux, self.n_humans, rng) for i, arr in scenes]
        topics = _TopicState(n_cls, rng) if self.affordance_topics else None
        for _ in range(self.n_train_iter):
            for s, (i, arr) in enumerate(scenes):
                humans = geometries[i].humans
                rows = topics.rows(cls[s]) if topics else self._theta_rows(cls[s])
                L = log_psi_matrix(rows, arr.positions, arr.yaws, humans)
                states[s].sample_z(L, rng)
                states[s].sample_h(L, rng)
            feats = self._edge_features(scenes, geometries, states)
            all_cls = np.concatenate(cls)
            if topics:
                topics.sample(feats, all_cls, self, rng)
                self.trace_['n_topics'].append(topics.n_topics)
            else:
                self._update_affordances(feats, all_cls)
            self.trace_['humans_per_scene'].append(float(np.mean([len(st.h) for st in states])))
        self.humans_per_scene_ = np.array([len(st.h) for st in states])
        if topics:
            self.topic_theta_ = topics.theta
            self.class_topic_ = topics.omega.copy()
            self._update_affordances(feats, np.concatenate(cls))
        self._train_state_ = (scenes, states)
        return self

    @staticmethod
    def _edge_features(scenes, geometries, states):
        d, r, o, v = [], [], [], []
        for s, (i, arr) in enumerate(scenes):
            humans = geometries[i].humans.subset(states[s].h[states[s].z])
            f = relative_features(arr.positions, arr.yaws, humans.reference, humans.yaw)
            for acc, x in zip((d, r, o, v), f):
                acc.append(x)
        return tuple(np.concatenate(x) for x in (d, r, o, v))

    def _update_affordances(self, feats, all_cls):
        """Eq. 4.9 by MAP (Sec. 4.2.2): one affordance per class, or one for all."""
        if self.shared_affordance:
            self.theta_ = fit_affordance(*feats, prior=self.prior)[None, :]
            return
        theta = np.empty((len(self.classes_), N_PARAMS))
        for c in range(len(self.classes_)):
            sel = all_cls == c
            theta[c] = fit_affordance(*(x[sel] for x in feats), prior=self.prior)
        self.theta_ = theta

    # ------------------------------------------------------------------ inference (Alg. 2)
    def arrange(self, room, classes, existing=None, random_state=0, geometry=None,
                callback=None, n_iter=None):
        """Place objects of the given classes in a room (Alg. 2).

        Parameters
        ----------
        room : Room
        classes : sequence of str
            One entry per object instance to place.
        existing : Arrangement, optional
            Objects already in the room (partially filled scenes); they take
            part in z, h and the object edges but do not move.  Objects of
            classes the model does not know are ignored.
        random_state : int or numpy.random.Generator
        geometry : RoomGeometry, optional
            Reused :meth:`prepare` of ``room``.
        callback : callable, optional
            Called as ``callback(sweep, n_sweeps, n_humans)`` after every Gibbs sweep.
        n_iter : int, optional
            Overrides ``n_test_iter``.

        Returns
        -------
        ArrangementResult

        Raises
        ------
        ArrangementError
            Unknown classes, nothing to place, an empty room or no valid human pose.
        """
        if not hasattr(self, 'theta_'):
            raise RuntimeError('arrange: the model is not fitted; call fit() or load() first')
        self._check_params()
        classes = tuple(classes)
        if not classes:
            raise ArrangementError('classes: nothing to place (expected at least one object type)')
        new_cls = self._class_index(classes, 'classes')
        geo = self.prepare(room) if geometry is None else geometry
        existing = Arrangement.empty() if existing is None else existing
        known = np.array([c in self.classes_ for c in existing.classes], dtype=bool)
        existing = existing.subset(known)
        fixed_cls = self._class_index(existing.classes, 'existing')
        rng = np.random.default_rng(random_state)
        sweeps = self.n_test_iter if n_iter is None else int(n_iter)
        burn = min(self.burn_in, sweeps - 1)
        places = geo.placements
        n_fix, n_new = len(fixed_cls), len(new_cls)
        cls = np.concatenate([fixed_cls, new_cls])
        pos = np.concatenate([existing.positions, np.zeros((n_new, 3))])
        yaw = np.concatenate([existing.yaws, np.zeros(n_new)])
        p_idx = rng.integers(len(places), size=n_new)
        y_idx = rng.integers(len(places.yaws), size=n_new)
        pos[n_fix:] = places.positions[p_idx]
        yaw[n_fix:] = places.yaws[y_idx]
        rows = self._theta_rows(cls)
        humans = geo.humans
        if self.uses_humans:
            L = log_psi_matrix(rows, pos, yaw, humans)
            state = _HumanState(self.human_mode, len(cls), humans, self.alpha_h,
                                self.n_aux, self.n_humans, rng)
            L_marginal = L.copy()
            L_marginal[n_fix:] = marginal_log_psi(rows[n_fix:], places, humans, rng)
        counts = np.zeros((n_new, len(places)), dtype=np.int64)
        prob = np.zeros((n_new, len(places)))
        yaw_counts = np.zeros((n_new, len(places.yaws)), dtype=np.int64)
        human_hist = {}
        for sweep in range(sweeps):
            if self.uses_humans:
                # burn-in sweeps integrate the free placements out of Eq. 4.6-4.7
                # (see marginal_log_psi); later sweeps are the plain Gibbs of Alg. 2
                L_now = L_marginal if sweep < burn else L
                state.sample_z(L_now, rng)
                state.sample_h(L_now, rng)
            for q in range(n_new):
                i = n_fix + q
                loc = np.zeros(len(places))
                ori = np.zeros(len(places.yaws))
                if self.uses_humans:
                    h = state.h[state.z[i]]
                    d, r, _, v = relative_features(places.positions, 0.0,
                                                   humans.reference[h], humans.yaw[h])
                    loc += log_location_terms(rows[i], d, r, v)
                    ori += log_orientation_term(rows[i], places.yaws - humans.yaw[h])
                # with humans, the burn-in sweeps place objects by their humans only, so that
                # the object-object terms start from a human-consistent state rather than from
                # the random placements of Alg. 2 Step 1 (which they would lock in place)
                use_oo = self.use_object_edges and (sweep >= burn or not self.uses_humans)
                if use_oo:
                    others = np.arange(len(cls)) != i
                    oo, best = self.relations_.log_location(cls[i], places.positions, cls[others],
                                                            pos[others], yaw[others])
                    loc += oo
                k = sample_log(rng, loc)
                if use_oo:
                    ref = best[k]
                    ori += self.relations_.log_orientation(
                        cls[i], places.yaws, cls[others][ref], yaw[others][ref]).sum(axis=1)
                b = sample_log(rng, ori)
                p_idx[q], y_idx[q] = k, b
                pos[i], yaw[i] = places.positions[k], places.yaws[b]
                if self.uses_humans:
                    L[i] = log_psi_matrix(rows[i:i + 1], pos[i:i + 1], yaw[i:i + 1], humans)[0]
                if sweep >= burn:
                    counts[q, k] += 1
                    yaw_counts[q, b] += 1
                    prob[q] += normalise_log(loc)
            if self.uses_humans and sweep >= burn:
                for h in state.h:
                    human_hist[int(h)] = human_hist.get(int(h), 0) + 1
            if callback is not None:
                callback(sweep, sweeps, len(state.h) if self.uses_humans else 0)
        return self._result(classes, places, counts, prob, yaw_counts, humans, human_hist)

    def _result(self, classes, places, counts, prob, yaw_counts, humans, human_hist):
        positions, scores = neighbourhood_mode(places.positions, counts, self.neighbourhood)
        yaws = places.yaws[np.argmax(yaw_counts, axis=1)]
        prob /= prob.sum(axis=1, keepdims=True)
        if human_hist:
            keys = np.array(sorted(human_hist, key=lambda k: -human_hist[k]))
            weights = np.array([human_hist[k] for k in keys], dtype=np.float64)
            sampled, weights = humans.subset(keys), weights / weights.sum()
        else:
            sampled, weights = humans.subset(np.zeros(0, dtype=np.int64)), np.zeros(0)
        return ArrangementResult(classes, positions, yaws, scores, places.positions.copy(), prob,
                                 sampled, weights)

    # ------------------------------------------------------------------ persistence
    def get_params(self):
        params = {k: getattr(self, k) for k in (
            'alpha_h', 'n_aux', 'human_mode', 'n_humans', 'use_object_edges',
            'shared_affordance', 'affordance_topics', 'alpha_psi', 'n_train_iter',
            'n_test_iter', 'burn_in', 'neighbourhood', 'human_spacing', 'human_yaws',
            'placement_spacing', 'placement_yaws', 'random_state')}
        params['prior'] = dict(self.prior.__dict__)
        params['relations'] = self.relations
        return params

    def save(self, path):
        """Write the fitted model (pickle-free ``.npz``; hyperparameters as JSON)."""
        if not hasattr(self, 'theta_'):
            raise RuntimeError('save: the model is not fitted')
        arrays = dict(self.relations_.to_arrays())
        arrays['classes'] = np.array(self.classes_, dtype=str)
        arrays['theta'] = self.theta_
        arrays['params_json'] = np.array(json.dumps(self.get_params()))
        if self.pose_library is not None:
            arrays.update(pose_joints=self.pose_library.joints, pose_kind=self.pose_library.kind,
                          pose_seat=self.pose_library.seat_height,
                          pose_counts=self.pose_library.counts)
        np.savez(path, **arrays)

    @classmethod
    def load(cls, path):
        """Read a model written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            params = json.loads(str(data['params_json']))
            params['prior'] = AffordancePrior(**params['prior'])
            if 'pose_joints' in data:
                params['pose_library'] = PoseLibrary(data['pose_joints'], data['pose_kind'],
                                                     data['pose_seat'], data['pose_counts'])
            model = cls(**params)
            model.classes_ = tuple(str(c) for c in data['classes'])
            model.theta_ = np.array(data['theta'])
            model.relations_ = ObjectRelations.from_arrays(model.classes_, data)
        return model


def neighbourhood_mode(positions, counts, radius):
    """Alg. 2 Step 3: argmax_y sum_s 1{y^(s) in neighbourhood(y)} for every object.

    Parameters
    ----------
    positions : (c, 3) float64, metres
    counts : (n, c) int
        How often each candidate was sampled for each object.
    radius : float, metres

    Returns
    -------
    best : (n, 3) float64, metres
    score : (n,) float64
        Fraction of the samples inside the chosen neighbourhood.
    """
    best = np.zeros((counts.shape[0], 3))
    score = np.zeros(counts.shape[0])
    for q in range(counts.shape[0]):
        hit = np.flatnonzero(counts[q])
        if hit.size == 0:
            continue
        pts = positions[hit]
        near = np.linalg.norm(pts[:, None] - pts[None], axis=-1) <= radius
        mass = near @ counts[q, hit]
        j = int(np.argmax(mass))
        best[q] = pts[j]
        score[q] = mass[j] / counts[q].sum()
    return best, score


class _TopicState:
    """Affordance topics shared across object types (Eq. 4.8-4.9, footnote 3).

    Each object type y has one topic omega_y; a type joins topic t with weight
    n_{-y,t} prod_{i: y_i = y} psi_t(x_i, y_i, h_{z_i}), or a new topic with
    weight alpha_psi times the likelihood of a fresh topic.  A fresh topic's
    parameters would be drawn from B_psi; because B_psi is broad almost every
    such draw explains nothing, so the auxiliary topic is integrated instead by
    the Laplace (BIC) approximation: the likelihood at the type's own MAP
    parameters times n_y^(-8/2).  Topic parameters are the MAP of Eq. 4.9 over
    all objects of the types assigned to them.
    """

    def __init__(self, n_cls, rng):
        self.omega = np.arange(n_cls)  # start with one topic per type
        self.theta = None
        self.n_cls = n_cls

    @property
    def n_topics(self):
        return int(np.unique(self.omega).size)

    def rows(self, cls):
        if self.theta is None:
            return np.tile(AffordancePrior().broad_theta(), (len(cls), 1))
        return self.theta[self.omega[cls]]

    def sample(self, feats, all_cls, model, rng):
        d, r, o, v = feats
        if self.theta is None:
            self.theta = np.stack([fit_affordance(*(x[all_cls == c] for x in feats),
                                                  prior=model.prior) for c in range(self.n_cls)])
        for y in rng.permutation(self.n_cls):
            sel = all_cls == y
            n_y = int(sel.sum())
            if n_y == 0:
                continue
            others = np.delete(self.omega, y)
            topics, counts = np.unique(others, return_counts=True)
            ll = log_affordance(self.theta[topics][:, None, :], d[sel], r[sel], o[sel],
                                v[sel]).sum(axis=1)
            own = fit_affordance(d[sel], r[sel], o[sel], v[sel], prior=model.prior)
            ll_new = log_affordance(own, d[sel], r[sel], o[sel], v[sel]).sum() \
                - 0.5 * N_PARAMS * np.log(max(n_y, 1))
            logp = np.concatenate([np.log(counts) + ll, [np.log(model.alpha_psi) + ll_new]])
            k = sample_log(rng, logp)
            if k < topics.size:
                self.omega[y] = topics[k]
            else:
                free = np.setdiff1d(np.arange(self.n_cls), others)
                self.omega[y] = free[0]
                self.theta[free[0]] = own
        for t in np.unique(self.omega):
            members = np.isin(all_cls, np.flatnonzero(self.omega == t))
            self.theta[t] = fit_affordance(*(x[members] for x in feats), prior=model.prior)
